// Phase-aligned blending of gait cycles (query/locomotion_blend.h): what BlendCycles and its
// job promise about weights, output length and frame rate, phase alignment, the start at the
// origin, the options' scales, a static root above the motion carrier, and bad inputs. The
// sources are synthetic walks and runs (tests/synthetic_gait.h) with known contacts.

#include "query/locomotion_blend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "tests/support/clip_variants.h"
#include "tests/support/query_checks.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::GaitSpec;
using testing::PreparedSource;
using testing::PrepareSource;

std::unique_ptr<PreparedSource> PrepareGait(const GaitSpec& spec) {
  const testing::SyntheticGait gait = testing::MakeGait(spec);
  return PrepareSource(gait.skeleton, gait.clip);
}

GaitSpec Walk(double speed, double cadence, double fps = 30.0) {
  GaitSpec spec;
  spec.speed = speed;
  spec.cadence = cadence;
  spec.fps = fps;
  spec.seconds = 5.0;
  return spec;
}

void ExpectSameFrames(const Clip& a, const Clip& b, const std::string& label) {
  ASSERT_EQ(a.frame_count(), b.frame_count()) << label;
  ASSERT_EQ(a.rotations.size(), b.rotations.size()) << label;
  for (size_t k = 0; k < a.root_positions.size(); ++k) {
    ASSERT_EQ(a.root_positions[k], b.root_positions[k]) << label << " frame " << k;
  }
  for (size_t k = 0; k < a.rotations.size(); ++k) {
    ASSERT_EQ(a.rotations[k], b.rotations[k]) << label << " entry " << k;
  }
}

class LocomotionBlendTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    slow_ = PrepareGait(Walk(0.9, 95.0)).release();
    fast_ = PrepareGait(Walk(1.6, 130.0)).release();
  }
  static void TearDownTestSuite() {
    delete slow_;
    delete fast_;
  }
  static std::vector<PreparedCycle> Both() { return {slow_->cycle, fast_->cycle}; }
  static PreparedSource* slow_;
  static PreparedSource* fast_;
};
PreparedSource* LocomotionBlendTest::slow_ = nullptr;
PreparedSource* LocomotionBlendTest::fast_ = nullptr;

// Weights are normalised: any positive multiple gives the same clip, bit for bit, and the
// blended cycle's duration is the normalised weighted mean of the sources'.
TEST_F(LocomotionBlendTest, WeightsAreNormalised) {
  const std::vector<PreparedCycle> sources = Both();
  BlendOptions options;
  options.duration = 2.0;
  BlendInfo unit_info, scaled_info;
  auto unit = BlendCycles(sources, std::vector<float>{0.75f, 0.25f}, options, &unit_info);
  auto scaled = BlendCycles(sources, std::vector<float>{3.0f, 1.0f}, options, &scaled_info);
  ASSERT_TRUE(unit.ok()) << unit.status().ToString();
  ASSERT_TRUE(scaled.ok()) << scaled.status().ToString();
  ExpectSameFrames(*unit, *scaled, "0.75/0.25 against 3/1");
  const double expected = 0.75 * slow_->cycle.duration + 0.25 * fast_->cycle.duration;
  EXPECT_NEAR(unit_info.cycle_duration, expected, 1e-6);
  EXPECT_DOUBLE_EQ(unit_info.cycle_duration, scaled_info.cycle_duration);
  // A zero weight leaves that source out: the same clip as the other alone (the pose blend
  // of one pose with weight 1 is that pose).
  auto alone = BlendCycles(std::span(&sources[1], 1), std::vector<float>{1.0f}, options);
  auto zero = BlendCycles(sources, std::vector<float>{0.0f, 2.0f}, options);
  ASSERT_TRUE(alone.ok() && zero.ok());
  ExpectSameFrames(*alone, *zero, "weight 0 against the other alone");
}

// Frame counts: one cycle snapped to whole frames by default; `duration` seconds plus the
// hold otherwise; the frame rate is the heaviest source's unless set.
TEST_F(LocomotionBlendTest, OutputLengthAndFrameRate) {
  const std::vector<PreparedCycle> sources = Both();
  const std::vector<float> weights = {0.5f, 0.5f};
  BlendInfo info;
  auto one_cycle = BlendCycles(sources, weights, BlendOptions{}, &info);
  ASSERT_TRUE(one_cycle.ok()) << one_cycle.status().ToString();
  const double period = 0.5 * slow_->cycle.duration + 0.5 * fast_->cycle.duration;
  const int steps = static_cast<int>(std::lround(period * 30.0));
  EXPECT_EQ(one_cycle->frame_count(), steps + 1);
  EXPECT_EQ(info.moving_frames, steps + 1);
  EXPECT_DOUBLE_EQ(info.cycle_duration, steps / 30.0);  // snapped
  EXPECT_NEAR(info.end_phase, 1.0, 1e-9);               // exactly one cycle
  EXPECT_DOUBLE_EQ(one_cycle->fps, 30.0);

  BlendOptions options;
  options.duration = 2.0;
  options.hold_seconds = 0.5;
  options.fps = 60.0;
  auto held = BlendCycles(sources, weights, options, &info);
  ASSERT_TRUE(held.ok()) << held.status().ToString();
  EXPECT_DOUBLE_EQ(held->fps, 60.0);
  EXPECT_EQ(info.moving_frames, 121);
  ASSERT_EQ(held->frame_count(), 121 + 30);
  EXPECT_TRUE(held->Validate(slow_->skeleton).ok());
  // The hold repeats the last moving frame.
  const int joints = held->joint_count;
  for (int f = info.moving_frames; f < held->frame_count(); ++f) {
    EXPECT_EQ(held->root_positions[f], held->root_positions[info.moving_frames - 1]);
    for (int j = 0; j < joints; ++j) {
      EXPECT_EQ(held->rotations[static_cast<size_t>(f) * joints + j],
                held->rotations[static_cast<size_t>(info.moving_frames - 1) * joints + j]);
    }
  }
  // A short duration still gives two frames.
  options = BlendOptions{};
  options.duration = 0.001;
  auto tiny = BlendCycles(sources, weights, options);
  ASSERT_TRUE(tiny.ok());
  EXPECT_EQ(tiny->frame_count(), 2);
  // The heaviest source gives the frame rate and the skeleton id.
  auto fast60 = PrepareGait(Walk(1.6, 130.0, 60.0));
  fast60->skeleton.id = 7;
  fast60->cycle.skeleton = &fast60->skeleton;
  const std::vector<PreparedCycle> mixed_rates = {slow_->cycle, fast60->cycle};
  auto heavy60 = BlendCycles(mixed_rates, std::vector<float>{0.3f, 0.7f}, BlendOptions{});
  ASSERT_TRUE(heavy60.ok()) << heavy60.status().ToString();
  EXPECT_DOUBLE_EQ(heavy60->fps, 60.0);
  EXPECT_EQ(heavy60->skeleton_id, 7);
  auto heavy30 = BlendCycles(mixed_rates, std::vector<float>{0.7f, 0.3f}, BlendOptions{});
  ASSERT_TRUE(heavy30.ok());
  EXPECT_DOUBLE_EQ(heavy30->fps, 30.0);
}

// Phase alignment: frame 0 is at start_phase, a left onset at whole phases and a right one
// at halves, so the result's steps alternate and land where the blended cycle puts them.
TEST_F(LocomotionBlendTest, StepsLandAtTheBlendedPhases) {
  const std::vector<PreparedCycle> sources = Both();
  for (double start : {0.0, 0.5}) {
    BlendOptions options;
    options.duration = 4.0;
    options.start_phase = start;
    BlendInfo info;
    auto clip = BlendCycles(sources, std::vector<float>{0.4f, 0.6f}, options, &info);
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    EXPECT_NEAR(info.end_phase, start + 4.0 / info.cycle_duration, 1e-9);
    ClipAnalysis result;
    ASSERT_TRUE(AnalyzeClip(slow_->skeleton, *clip, slow_->feet, {}, &result).ok());
    const double frames_per_cycle = info.cycle_duration * clip->fps;
    int checked = 0;
    for (const FootContact& c : result.contacts) {
      if (!c.step) continue;
      // The phase of this onset, from the blend: left onsets are whole, right ones halves.
      const double phase = start + c.first / frames_per_cycle;
      const double expected_fraction = c.foot == Side::kLeft ? 0.0 : 0.5;
      const double off = std::remainder(phase - expected_fraction, 1.0);
      EXPECT_LE(std::abs(off) * frames_per_cycle, 2.0)
          << "start " << start << ": " << (c.foot == Side::kLeft ? "left" : "right")
          << " onset at frame " << c.first;
      ++checked;
    }
    EXPECT_GE(checked, 5) << "start " << start;
  }
}

// The output starts at the world origin facing +Z, whatever place and heading the sources
// were recorded in; travel_scale, time_scale and extra_turn scale what info reports.
TEST_F(LocomotionBlendTest, StartsAtTheOriginAndScales) {
  GaitSpec turned = Walk(1.2, 110.0);
  turned.initial_heading = 2.0;
  auto source = PrepareGait(turned);
  const PreparedCycle& cycle = source->cycle;
  const float one = 1.0f;
  BlendOptions options;
  options.duration = 1.0;
  options.plant_feet = false;  // the root as blended, not moved by the legs' IK
  BlendInfo base;
  auto clip = BlendCycles(std::span(&cycle, 1), std::span(&one, 1), options, &base);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  // The character frame starts at the origin; the pelvis sways about it (2.5 cm here).
  EXPECT_NEAR(clip->root_positions[0].x, 0.0f, 0.04f);
  EXPECT_NEAR(clip->root_positions[0].z, 0.0f, 0.04f);
  // Facing +Z from the hips at frame 0: (left hip - right hip) points along +X.
  ClipAnalysis analysis;
  ASSERT_TRUE(AnalyzeClip(source->skeleton, *clip, source->feet, {}, &analysis).ok());
  EXPECT_NEAR(analysis.facing_start, 0.0, 0.05);
  EXPECT_GT(clip->root_positions.back().z, 0.8f);  // it walks forward, along +Z

  BlendOptions scaled = options;
  scaled.travel_scale = 2.0;
  scaled.time_scale = 1.5;
  scaled.extra_turn = 0.25;
  BlendInfo info;
  ASSERT_TRUE(BlendCycles(std::span(&cycle, 1), std::span(&one, 1), scaled, &info).ok());
  EXPECT_NEAR(info.cycle_duration, 1.5 * base.cycle_duration, 1e-12);
  EXPECT_NEAR(info.turn, base.turn + 0.25, 1e-12);
  EXPECT_NEAR(info.speed, info.stride / info.cycle_duration, 1e-12);
  // Without turn the chord is linear in the travel: twice as far per cycle.
  BlendOptions straight = options;
  straight.extra_turn = -base.turn;
  BlendInfo straight_info, doubled_info;
  ASSERT_TRUE(BlendCycles(std::span(&cycle, 1), std::span(&one, 1), straight, &straight_info).ok());
  straight.travel_scale = 2.0;
  ASSERT_TRUE(BlendCycles(std::span(&cycle, 1), std::span(&one, 1), straight, &doubled_info).ok());
  EXPECT_NEAR(doubled_info.stride, 2.0 * straight_info.stride, 1e-9);
}

// A static root above the motion carrier, recorded elsewhere and turned: the output's joint 0
// holds still at the origin without its turn, and the carrier below it does the walking.
TEST_F(LocomotionBlendTest, StaticRootIsPlacedAtTheOriginAndHeldStill) {
  const testing::SyntheticGait walk = testing::MakeGait(Walk(1.3, 110.0));
  testing::ClipVariant rigged = testing::WithStaticRoot(walk.skeleton, walk.clip);
  // Put the static root 3 m away, turned 1 rad about the vertical (the body turns with it).
  const glm::quat yaw = glm::angleAxis(1.0f, glm::vec3(0.0f, 1.0f, 0.0f));
  const int joints = rigged.clip.joint_count;
  for (int f = 0; f < rigged.clip.frame_count(); ++f) {
    rigged.clip.root_positions[f] = glm::vec3(3.0f, 0.0f, -2.0f);
    rigged.clip.rotations[static_cast<size_t>(f) * joints] = yaw;
  }
  auto source = PrepareSource(rigged.skeleton, rigged.clip);
  ASSERT_EQ(source->cycle.carrier, 1);
  const float one = 1.0f;
  BlendOptions options;
  options.duration = 2.0;
  auto clip = BlendCycles(std::span(&source->cycle, 1), std::span(&one, 1), options);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  ASSERT_TRUE(clip->Validate(rigged.skeleton).ok());
  ASSERT_TRUE(clip->has_translations());
  for (int f = 0; f < clip->frame_count(); ++f) {
    ASSERT_LT(glm::length(clip->root_positions[f]), 1e-5f) << "frame " << f;
    const glm::quat q = clip->rotations[static_cast<size_t>(f) * joints];
    ASSERT_GT(std::abs(q.w), 1.0f - 1e-6f) << "frame " << f;  // identity: the turn taken off
  }
  const glm::vec3 first = clip->translations[1];
  const glm::vec3 last =
      clip->translations[static_cast<size_t>(clip->frame_count() - 1) * joints + 1];
  EXPECT_GT(glm::length(last - first), 2.0f);  // the carrier walks about 2.6 m
  EXPECT_GE(MinConsecutiveDot(*clip), 0.0f);
}

// The job validates before it writes, and Run gives what BlendCycles gives.
TEST_F(LocomotionBlendTest, JobValidatesAndRuns) {
  const std::vector<PreparedCycle> sources = Both();
  const std::vector<float> weights = {0.5f, 0.5f};
  Clip out;
  out.name = "untouched";
  BlendCyclesJob job{sources, weights, BlendOptions{}, &out, nullptr};
  ASSERT_TRUE(job.Validate().ok());
  EXPECT_EQ(out.name, "untouched");
  EXPECT_EQ(out.frame_count(), 0);
  ASSERT_TRUE(job.Run().ok());
  auto wrapped = BlendCycles(sources, weights, BlendOptions{});
  ASSERT_TRUE(wrapped.ok());
  ExpectSameFrames(out, *wrapped, "job against BlendCycles");
  job.output = nullptr;
  EXPECT_FALSE(job.Validate().ok());
  EXPECT_FALSE(job.Run().ok());
}

// Bad inputs are refused, naming what is wrong, and write nothing.
TEST_F(LocomotionBlendTest, RefusesBadInputs) {
  const std::vector<PreparedCycle> sources = Both();
  const std::vector<float> weights = {0.5f, 0.5f};
  const auto refused = [](const Result<Clip>& r, const std::string& words) {
    if (r.ok()) return ::testing::AssertionFailure() << "accepted; expected '" << words << "'";
    if (r.status().message().find(words) == std::string::npos) {
      return ::testing::AssertionFailure() << r.status().message() << " lacks '" << words << "'";
    }
    return ::testing::AssertionSuccess();
  };
  EXPECT_TRUE(refused(BlendCycles({}, {}, {}), "at least one source"));
  EXPECT_TRUE(refused(BlendCycles(sources, std::vector<float>{1.0f}, {}), "got 1 weights"));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(refused(BlendCycles(sources, std::vector<float>{0.5f, nan}, {}), "weight 1"));
  EXPECT_TRUE(refused(BlendCycles(sources, std::vector<float>{0.0f, 0.0f}, {}), "sum to 0"));
  const auto with = [&](auto set) {
    BlendOptions o;
    set(o);
    return BlendCycles(sources, weights, o);
  };
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.travel_scale = -1.0; }), "travel_scale"));
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.time_scale = INFINITY; }), "time_scale"));
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.extra_turn = NAN; }), "finite"));
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.start_phase = INFINITY; }), "finite"));
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.duration = -1.0; }), "duration"));
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.fps = -30.0; }), "fps"));
  EXPECT_TRUE(refused(with([](BlendOptions& o) { o.hold_seconds = -0.5; }), "hold_seconds"));
  // A source that was never prepared, or prepared for another skeleton.
  const std::vector<PreparedCycle> unprepared = {sources[0], PreparedCycle{}};
  EXPECT_TRUE(refused(BlendCycles(unprepared, weights, {}), "not prepared"));
  PreparedCycle short_loop = sources[1];
  short_loop.loop_rotations.pop_back();
  EXPECT_TRUE(refused(BlendCycles(std::vector<PreparedCycle>{sources[0], short_loop}, weights, {}),
                      "not prepared (PrepareCycle) for its skeleton"));
  const testing::ClipVariant renamed = testing::RenamedJoints(
      fast_->skeleton, fast_->clip, [](const std::string& name) { return "rig:" + name; });
  PreparedCycle other_joints = sources[1];
  other_joints.skeleton = &renamed.skeleton;
  EXPECT_TRUE(
      refused(BlendCycles(std::vector<PreparedCycle>{sources[0], other_joints}, weights, {}),
              "other joints"));
  // Walks and runs do not blend.
  GaitSpec run = Walk(3.0, 160.0);
  run.run = true;
  auto runner = PrepareGait(run);
  EXPECT_TRUE(
      refused(BlendCycles(std::vector<PreparedCycle>{sources[0], runner->cycle}, weights, {}),
              "one gait class"));
}

}  // namespace
}  // namespace motionkb
