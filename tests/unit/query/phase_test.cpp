// Gait phase, time warp and phase-aligned blending (query/phase.h, query/locomotion_blend.h)
// on synthetic gaits with known contacts.

#include "query/phase.h"

#include <gtest/gtest.h>

#include <cmath>

#include "motion/clip_analysis.h"
#include "query/locomotion_blend.h"
#include "query/motion_quality.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::GaitSpec;
using testing::MakeGait;
using testing::SyntheticGait;

struct Analysed {
  SyntheticGait gait;
  SkeletonFeet feet;
  ClipAnalysis analysis;
};

Analysed Analyse(const GaitSpec& spec) {
  Analysed a{MakeGait(spec), {}, {}};
  a.feet = DetectFeet(a.gait.skeleton);
  EXPECT_TRUE(AnalyzeClip(a.gait.skeleton, a.gait.clip, a.feet, {}, &a.analysis).ok());
  return a;
}

ClipAnalysis AnalyseClip(const Skeleton& skeleton, const Clip& clip) {
  ClipAnalysis out;
  EXPECT_TRUE(AnalyzeClip(skeleton, clip, DetectFeet(skeleton), {}, &out).ok());
  return out;
}

// The middle gait cycle of a clip (away from the clip's ends).
int MiddleCycle(const ClipAnalysis& a) { return static_cast<int>(a.cycles.size()) / 2; }

Result<PreparedCycle> Prepare(const Analysed& a, int cycle) {
  return PrepareCycle(CycleSource{&a.gait.clip, &a.gait.skeleton, &a.analysis, cycle, a.feet});
}

// Step onsets of a clip's analysis in frame order: true for left.
std::vector<bool> StepFeet(const ClipAnalysis& a) {
  std::vector<bool> out;
  for (const FootContact& c : a.contacts) {
    if (c.step && c.first > 0) out.push_back(c.foot == Side::kLeft);
  }
  return out;
}

TEST(PhaseTimeline, OnsetsAreWholeAndHalfPhases) {
  const Analysed a = Analyse(GaitSpec{});
  auto timeline = PhaseTimeline::FromContacts(a.analysis.contacts);
  ASSERT_TRUE(timeline.ok()) << timeline.status().message();
  for (int onset : a.gait.left_onsets) {
    const double phase = timeline->PhaseAt(onset);
    EXPECT_NEAR(phase - std::round(phase), 0.0, 0.05) << "left onset frame " << onset;
  }
  for (int onset : a.gait.right_onsets) {
    const double phase = timeline->PhaseAt(onset) - 0.5;
    EXPECT_NEAR(phase - std::round(phase), 0.0, 0.05) << "right onset frame " << onset;
  }
  // Monotone, and FrameAt inverts PhaseAt (also outside the onsets: extrapolated).
  double previous = -1e9;
  for (int quarter = -20; quarter < 4 * (a.gait.clip.frame_count() + 5); ++quarter) {
    const double f = quarter / 4.0;
    const double phase = timeline->PhaseAt(f);
    EXPECT_GT(phase, previous);
    EXPECT_NEAR(timeline->FrameAt(phase), f, 1e-6);
    previous = phase;
  }
  // One cycle is one unit: the rate is cadence / 120 cycles per second.
  const double rate = (timeline->events().back().phase - timeline->events().front().phase) /
                      (timeline->events().back().frame - timeline->events().front().frame) *
                      a.gait.clip.fps;
  EXPECT_NEAR(rate, a.gait.cadence / 120.0, 0.03 * a.gait.cadence / 120.0);
}

TEST(PhaseTimeline, GaitCyclesSpanOneUnit) {
  const Analysed a = Analyse(GaitSpec{});
  auto timeline = PhaseTimeline::FromContacts(a.analysis.contacts);
  ASSERT_TRUE(timeline.ok());
  ASSERT_FALSE(a.analysis.cycles.empty());
  for (const GaitCycle& cycle : a.analysis.cycles) {
    auto start = CyclePhaseStart(*timeline, cycle);
    ASSERT_TRUE(start.ok()) << start.status().message();
    // The time warp reads u = 0 at a left onset and u = 0.5 at a right onset.
    const double left = CycleFrameAt(*timeline, *start, 0.0);
    const double right = CycleFrameAt(*timeline, *start, 0.5);
    bool left_is_onset = false, right_is_onset = false;
    for (const FootContact& c : a.analysis.contacts) {
      left_is_onset |= c.foot == Side::kLeft && std::abs(c.first - left) < 1e-6;
      right_is_onset |= c.foot == Side::kRight && std::abs(c.first - right) < 1e-6;
    }
    EXPECT_TRUE(left_is_onset) << "cycle " << cycle.first << "-" << cycle.last;
    EXPECT_TRUE(right_is_onset) << "cycle " << cycle.first << "-" << cycle.last;
  }
}

TEST(PhaseTimeline, RepeatedFootAdvancesAWholeUnitAndBadInputIsRefused) {
  std::vector<FootContact> contacts = {
      {Side::kLeft, 10, 20, true}, {Side::kLeft, 40, 50, true}, {Side::kRight, 55, 65, true}};
  auto timeline = PhaseTimeline::FromContacts(contacts);
  ASSERT_TRUE(timeline.ok());
  EXPECT_DOUBLE_EQ(timeline->PhaseAt(10), 0.0);
  EXPECT_DOUBLE_EQ(timeline->PhaseAt(40), 1.0);
  EXPECT_DOUBLE_EQ(timeline->PhaseAt(55), 1.5);
  // Weight shifts (not steps) and the stance at frame 0 are not onsets.
  std::vector<FootContact> few = {
      {Side::kLeft, 0, 20, true}, {Side::kRight, 30, 40, false}, {Side::kLeft, 45, 60, true}};
  auto none = PhaseTimeline::FromContacts(few);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("1 step onset"), std::string::npos)
      << none.status().message();
  const testing::SyntheticGait standing = testing::MakeStanding(4.0);
  const ClipAnalysis still = AnalyseClip(standing.skeleton, standing.clip);
  EXPECT_FALSE(PhaseTimeline::FromContacts(still.contacts).ok());
}

TEST(PrepareCycle, RefusesBadSources) {
  const Analysed a = Analyse(GaitSpec{});
  auto bad_index = Prepare(a, 99);
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.status().message().find("no gait cycle 99"), std::string::npos);
  SkeletonFeet no_feet;
  no_feet.note = "no joint named like a left foot";
  auto missing = PrepareCycle(CycleSource{&a.gait.clip, &a.gait.skeleton, &a.analysis, 0, no_feet});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("feet"), std::string::npos);
}

TEST(PrepareCycle, MeasuresStrideAndTurnOfTheCycle) {
  GaitSpec spec;
  spec.turn_rate = 0.4;
  const Analysed a = Analyse(spec);
  auto p = Prepare(a, MiddleCycle(a.analysis));
  ASSERT_TRUE(p.ok()) << p.status().message();
  const double cycle_seconds = 120.0 / spec.cadence;
  EXPECT_NEAR(p->duration, cycle_seconds, 1.5 / spec.fps);
  EXPECT_NEAR(p->twist_turn / p->duration, spec.turn_rate, 0.05 * spec.turn_rate);
  EXPECT_NEAR(p->stride / p->duration, spec.speed, 0.03 * spec.speed);
  EXPECT_NEAR(p->duty_left, 0.62, 0.07);
}

// Blending one source with weight 1 gives back its gait: speed, cadence, turn.
TEST(BlendCycles, OneSourceKeepsItsGait) {
  GaitSpec spec;
  spec.turn_rate = -0.3;
  const Analysed a = Analyse(spec);
  auto p = Prepare(a, MiddleCycle(a.analysis));
  ASSERT_TRUE(p.ok());
  const float weight = 1.0f;
  BlendOptions options;
  options.duration = 5.0;
  BlendInfo info;
  auto clip = BlendCycles(std::span(&*p, 1), std::span(&weight, 1), options, &info);
  ASSERT_TRUE(clip.ok()) << clip.status().message();
  ASSERT_TRUE(clip->Validate(a.gait.skeleton).ok());
  const ClipAnalysis result = AnalyseClip(a.gait.skeleton, *clip);
  EXPECT_EQ(result.gait, GaitClass::kWalk);
  EXPECT_NEAR(result.facts.speed, spec.speed, 0.03 * spec.speed);
  EXPECT_NEAR(result.facts.cadence, spec.cadence, 0.03 * spec.cadence);
  EXPECT_NEAR(result.facts.turn_rate, spec.turn_rate, 0.05 * std::abs(spec.turn_rate));
  EXPECT_GE(MinConsecutiveDot(*clip), 0.0f);
}

// Two walks of different cadence and stride blend phase-aligned: steps alternate (no double
// steps), the step count is what the blended cadence gives, and the feet do not slide.
TEST(BlendCycles, DifferentCadencesBlendWithoutDoubleStepsOrSliding) {
  GaitSpec slow, fast;
  slow.speed = 0.9;
  slow.cadence = 95.0;
  fast.speed = 1.6;
  fast.cadence = 130.0;
  const Analysed a = Analyse(slow), b = Analyse(fast);
  auto pa = Prepare(a, MiddleCycle(a.analysis));
  auto pb = Prepare(b, MiddleCycle(b.analysis));
  ASSERT_TRUE(pa.ok() && pb.ok());
  const std::vector<PreparedCycle> sources = {*pa, *pb};
  double worst_source_skate = 0.0;
  for (const Analysed* s : {&a, &b}) {
    auto skate = MeasureFootSkate(s->gait.skeleton, s->gait.clip, s->feet, s->analysis);
    ASSERT_TRUE(skate.ok());
    worst_source_skate = std::max(worst_source_skate, skate->mean_cm);
  }
  for (float wb : {0.25f, 0.5f, 0.75f}) {
    const std::vector<float> weights = {1.0f - wb, wb};
    BlendOptions options;
    options.duration = 6.0;
    BlendInfo info;
    auto clip = BlendCycles(sources, weights, options, &info);
    ASSERT_TRUE(clip.ok()) << clip.status().message();
    ASSERT_TRUE(clip->Validate(a.gait.skeleton).ok());
    const ClipAnalysis result = AnalyseClip(a.gait.skeleton, *clip);
    EXPECT_EQ(result.gait, GaitClass::kWalk) << "weight " << wb;
    // Expected steps: two per blended cycle, onsets after frame 0 within the clip.
    const double cycle = (1.0f - wb) * pa->duration + wb * pb->duration;
    EXPECT_NEAR(info.cycle_duration, cycle, 1e-9);
    const int expected = static_cast<int>(std::floor(options.duration / (cycle / 2.0)));
    EXPECT_NEAR(result.step_count, expected, 1) << "weight " << wb;
    const std::vector<bool> feet = StepFeet(result);
    for (size_t k = 1; k < feet.size(); ++k) {
      EXPECT_NE(feet[k], feet[k - 1]) << "double step at step " << k << ", weight " << wb;
    }
    const double cadence = 120.0 / cycle;
    EXPECT_NEAR(result.facts.cadence, cadence, 0.04 * cadence) << "weight " << wb;
    auto skate = MeasureFootSkate(a.gait.skeleton, *clip, a.feet, result);
    ASSERT_TRUE(skate.ok());
    EXPECT_LE(skate->mean_cm, worst_source_skate + 1.0) << "weight " << wb;
    EXPECT_GE(MinConsecutiveDot(*clip), 0.0f);
    std::printf(
        "weight %.2f: speed %.3f (info %.3f) cadence %.1f steps %d skate %.2f cm "
        "(max %.2f; sources %.2f)\n",
        wb, result.facts.speed, info.speed, result.facts.cadence, result.step_count, skate->mean_cm,
        skate->max_cm, worst_source_skate);
  }
}

TEST(BlendCycles, RefusesBadWeightsAndMixedGaits) {
  const Analysed walk = Analyse(GaitSpec{});
  GaitSpec run_spec;
  run_spec.run = true;
  run_spec.speed = 3.0;
  run_spec.cadence = 160.0;
  const Analysed run = Analyse(run_spec);
  auto pw = Prepare(walk, MiddleCycle(walk.analysis));
  auto pr = Prepare(run, MiddleCycle(run.analysis));
  ASSERT_TRUE(pw.ok() && pr.ok()) << pr.status().message();
  const std::vector<PreparedCycle> both = {*pw, *pr};
  auto mixed = BlendCycles(both, std::vector<float>{0.5f, 0.5f}, {});
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.status().message().find("one gait class"), std::string::npos)
      << mixed.status().message();
  const std::vector<PreparedCycle> one = {*pw};
  EXPECT_FALSE(BlendCycles(one, std::vector<float>{0.0f}, {}).ok());
  EXPECT_FALSE(BlendCycles(one, std::vector<float>{-1.0f}, {}).ok());
  EXPECT_FALSE(BlendCycles(one, std::vector<float>{1.0f, 1.0f}, {}).ok());
  BlendOptions bad;
  bad.time_scale = 0.0;
  EXPECT_FALSE(BlendCycles(one, std::vector<float>{1.0f}, bad).ok());
}

}  // namespace
}  // namespace motionkb
