// Transitions (query/transition.h): re-alignment of B onto A's position and heading, continuity
// at the switch, inertialization's offset decay, bad input, foot planting; on synthetic gaits
// (the planting bound on Bandai takes: tests/integration/bandai_query_test.cpp).

#include "query/transition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "tests/support/query_checks.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::ExpectPerContactSkateBound;
using testing::GaitSpec;
using testing::LeftOnsetAfter;
using testing::MakeGait;

std::vector<JointTransform> World(const Skeleton& skeleton, const Clip& clip) {
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * clip.joint_count);
  EXPECT_TRUE(ComputeWorldPoses(skeleton, clip, world).ok());
  return world;
}

// Facing heading from the hips, as docs/analysis.md defines it (computed here independently).
double Facing(const Skeleton& skeleton, const std::vector<JointTransform>& world, int frame) {
  const SkeletonFeet feet = DetectFeet(skeleton);
  const size_t base = static_cast<size_t>(frame) * skeleton.joint_count();
  const glm::vec3 d = world[base + feet.left.hip].position - world[base + feet.right.hip].position;
  const glm::vec3 forward = glm::cross(d, glm::vec3(0, 1, 0));
  return std::atan2(forward.x, forward.z);
}

double Wrap(double angle) { return std::remainder(angle, 2.0 * std::numbers::pi); }

class TransitionTest : public ::testing::TestWithParam<TransitionMethod> {
 protected:
  void SetUp() override {
    GaitSpec walk;
    walk.seconds = 5.0;
    a_ = MakeGait(walk);
    a_.clip.name = "walk";
    GaitSpec other = walk;
    other.speed = 1.6;
    other.cadence = 120;
    other.initial_heading = 1.9;  // facing elsewhere, and curving
    other.turn_rate = 0.2;
    b_ = MakeGait(other);
    b_.clip.name = "walk2";
    // Move B elsewhere on the floor and up a little (its height must be kept).
    for (glm::vec3& p : b_.clip.root_positions) p += glm::vec3(3.0f, 0.02f, -2.0f);
  }
  TransitionOptions Options() const {
    TransitionOptions options;
    options.method = GetParam();
    options.duration = 0.4;
    options.phase_align = false;
    return options;
  }
  testing::SyntheticGait a_, b_;
};

TEST_P(TransitionTest, RealignsBOntoAsFloorPositionAndFacing) {
  const Skeleton& skeleton = a_.skeleton;
  const int i = 60, j = 35;
  TransitionInfo info;
  auto out = Transition(a_.clip, i, b_.clip, j, skeleton, Options(), &info);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const auto wa = World(skeleton, a_.clip), wb = World(skeleton, b_.clip);
  const auto wo = World(skeleton, *out);
  const int joints = skeleton.joint_count();
  const double turn = Wrap(Facing(skeleton, wa, i) - Facing(skeleton, wb, j));
  EXPECT_NEAR(info.heading_change, turn, 1e-4);
  const glm::quat r = glm::angleAxis(static_cast<float>(turn), glm::vec3(0, 1, 0));
  const glm::vec3 pa = wa[static_cast<size_t>(i) * joints].position;
  const glm::vec3 pb = wb[static_cast<size_t>(j) * joints].position;
  glm::vec3 d = pa - r * pb;
  d.y = 0.0f;
  EXPECT_NEAR(info.offset_x, d.x, 1e-4);
  EXPECT_NEAR(info.offset_z, d.z, 1e-4);
  // The crossfade's tail moves on by the fade's drift (none for inertialization).
  if (GetParam() == TransitionMethod::kInertialize) {
    EXPECT_EQ(info.drift_x, 0.0);
    EXPECT_EQ(info.drift_z, 0.0);
  }
  EXPECT_LT(std::hypot(info.drift_x, info.drift_z), 0.2);
  d += glm::vec3(static_cast<float>(info.drift_x), 0.0f, static_cast<float>(info.drift_z));
  // A's frames up to i are A's.
  EXPECT_EQ(info.switch_frame, i);
  for (int f = 0; f <= i; ++f) EXPECT_EQ(out->root_positions[f], a_.clip.root_positions[f]);
  // Long after the switch the output is B moved by (r, d): B's height kept, B's facing at j
  // became A's at i.
  const int late = info.switch_frame + info.transition_frames + 45;
  ASSERT_LT(late, out->frame_count());
  const int fb = j + (late - info.switch_frame);
  double worst = 0.0;
  for (int k = 0; k < joints; ++k) {
    const glm::vec3 expected = r * wb[static_cast<size_t>(fb) * joints + k].position + d;
    worst = std::max(worst, static_cast<double>(glm::distance(
                                wo[static_cast<size_t>(late) * joints + k].position, expected)));
  }
  EXPECT_LT(worst, GetParam() == TransitionMethod::kCrossfade ? 1e-4 : 2e-3) << late;
  EXPECT_NEAR(Wrap(Facing(skeleton, wo, late) - Facing(skeleton, wb, fb)), turn, 2e-3);
  // Output length: A's head, then B's remaining frames.
  EXPECT_EQ(out->frame_count(), i + 1 + (b_.clip.frame_count() - 1 - j));
}

TEST_P(TransitionTest, NoJumpAtTheSwitch) {
  const Skeleton& skeleton = a_.skeleton;
  const int i = 70, j = 20;
  TransitionInfo info;
  // The switch itself (alignment, blending); foot planting's IK is checked separately
  // (PlantingKeepsJointStepsWithinAFewDegreesPerFrame).
  TransitionOptions options = Options();
  options.plant_feet = false;
  auto out = Transition(a_.clip, i, b_.clip, j, skeleton, options, &info);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const auto wa = World(skeleton, a_.clip), wb = World(skeleton, b_.clip);
  const auto wo = World(skeleton, *out);
  const int joints = skeleton.joint_count();
  // Largest per-frame pelvis move and facing change in the sources.
  auto max_steps = [&](const std::vector<JointTransform>& w, int frames, double* move,
                       double* turn) {
    *move = *turn = 0.0;
    for (int f = 1; f < frames; ++f) {
      glm::vec3 step = w[static_cast<size_t>(f) * joints].position -
                       w[static_cast<size_t>(f - 1) * joints].position;
      *move = std::max(*move, static_cast<double>(glm::length(step)));
      *turn = std::max(*turn, std::abs(Wrap(Facing(skeleton, w, f) - Facing(skeleton, w, f - 1))));
    }
  };
  double move_a, turn_a, move_b, turn_b, move_o, turn_o;
  max_steps(wa, a_.clip.frame_count(), &move_a, &turn_a);
  max_steps(wb, b_.clip.frame_count(), &move_b, &turn_b);
  max_steps(wo, out->frame_count(), &move_o, &turn_o);
  EXPECT_LE(move_o, 1.1 * std::max(move_a, move_b) + 1e-3);
  EXPECT_LE(turn_o, 1.5 * std::max(turn_a, turn_b) + 0.01);
  // Joint rotations change between frames no faster than a bit beyond the sources' pace
  // (a jump to an unaligned B would be tens of degrees in one frame).
  auto max_rotation_step = [&](const Clip& clip) {
    double worst = 0.0;
    for (int f = 1; f < clip.frame_count(); ++f) {
      for (int k = 0; k < joints; ++k) {
        const glm::quat p = clip.rotations[static_cast<size_t>(f - 1) * joints + k];
        const glm::quat q = clip.rotations[static_cast<size_t>(f) * joints + k];
        worst = std::max(worst, 2.0 * std::acos(std::min(1.0f, std::abs(glm::dot(p, q)))));
      }
    }
    return worst;
  };
  const double source_step = std::max(max_rotation_step(a_.clip), max_rotation_step(b_.clip));
  EXPECT_LE(max_rotation_step(*out), source_step + 0.05) << source_step;
}

// Planting changes hip and knee angles gradually: per frame no more than a few degrees beyond
// the sources' own pace. The synthetic legs are straight at landing, where reaching a few
// millimetres further straightens the knee by degrees (the IK's singular point), so the bound
// is 0.1 rad above the sources' largest step (measured: 0.088 rad against 0.021 for a knee).
TEST_P(TransitionTest, PlantingKeepsJointStepsWithinAFewDegreesPerFrame) {
  const Skeleton& skeleton = a_.skeleton;
  TransitionOptions options = Options();
  TransitionInfo info;
  auto out = Transition(a_.clip, 70, b_.clip, 20, skeleton, options, &info);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_GE(info.planted_contacts, 1);
  const int joints = skeleton.joint_count();
  auto max_rotation_step = [&](const Clip& clip) {
    double worst = 0.0;
    for (int f = 1; f < clip.frame_count(); ++f) {
      for (int k = 0; k < joints; ++k) {
        const glm::quat p = clip.rotations[static_cast<size_t>(f - 1) * joints + k];
        const glm::quat q = clip.rotations[static_cast<size_t>(f) * joints + k];
        worst = std::max(worst, 2.0 * std::acos(std::min(1.0f, std::abs(glm::dot(p, q)))));
      }
    }
    return worst;
  };
  const double source_step = std::max(max_rotation_step(a_.clip), max_rotation_step(b_.clip));
  EXPECT_LE(max_rotation_step(*out), source_step + 0.1) << source_step;
  EXPECT_EQ(MeasureContinuity(skeleton, *out).sign_flips, 0);
}

TEST_P(TransitionTest, TailAndHeadLengths) {
  TransitionOptions options = Options();
  options.head_frames = 10;
  options.tail_frames = 5;
  TransitionInfo info;
  auto out = Transition(a_.clip, 40, b_.clip, 30, a_.skeleton, options, &info);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(info.switch_frame, 10);
  EXPECT_EQ(out->root_positions[0], a_.clip.root_positions[30]);
  const int n = static_cast<int>(std::lround(options.duration * a_.clip.fps));
  EXPECT_EQ(out->frame_count(), 11 + n + 5) << TransitionMethodName(options.method);
}

TEST_P(TransitionTest, RunsPastTheEndOfB) {
  // B ends inside the transition: its last pose holds and it keeps moving.
  const int j = b_.clip.frame_count() - 3;
  auto out = Transition(a_.clip, 50, b_.clip, j, a_.skeleton, Options());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const int n = static_cast<int>(std::lround(0.4 * a_.clip.fps));
  EXPECT_GE(out->frame_count(), 51 + n - 1);
  EXPECT_TRUE(out->Validate(a_.skeleton).ok());
}

INSTANTIATE_TEST_SUITE_P(Methods, TransitionTest,
                         ::testing::Values(TransitionMethod::kCrossfade,
                                           TransitionMethod::kInertialize),
                         [](const auto& info) { return TransitionMethodName(info.param); });

class InertializeTest : public TransitionTest {};

TEST_F(InertializeTest, OffsetDecaysBelowOnePercentAfterSeveralHalfLives) {
  const Skeleton& skeleton = a_.skeleton;
  TransitionOptions options;
  options.method = TransitionMethod::kInertialize;
  options.half_life = 0.1;  // 3 frames
  // The decay itself: planting would hold the feet of contacts that reach past the duration
  // (TransitionPlantingTest covers it).
  options.plant_feet = false;
  const int i = 62, j = 25;
  TransitionInfo info;
  auto out = Transition(a_.clip, i, b_.clip, j, skeleton, options, &info);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const auto wb = World(skeleton, b_.clip), wo = World(skeleton, *out);
  const int joints = skeleton.joint_count();
  const glm::quat r = glm::angleAxis(static_cast<float>(info.heading_change), glm::vec3(0, 1, 0));
  const glm::vec3 d(static_cast<float>(info.offset_x), 0.0f, static_cast<float>(info.offset_z));
  // Largest joint distance between the output and aligned B, k frames after the switch.
  auto offset = [&](int k) {
    double worst = 0.0;
    for (int q = 0; q < joints; ++q) {
      const glm::vec3 expected = r * wb[static_cast<size_t>(j + k) * joints + q].position + d;
      const glm::vec3 got = wo[static_cast<size_t>(info.switch_frame + k) * joints + q].position;
      worst = std::max(worst, static_cast<double>(glm::distance(got, expected)));
    }
    return worst;
  };
  const double first = offset(1);
  ASSERT_GT(first, 0.02) << "the poses at the switch should differ";
  EXPECT_LT(offset(3 * 6), 0.01 * first);    // six half-lives
  EXPECT_LT(offset(3 * 10), 0.001 * first);  // ten
  // The first frame after the switch continues A's motion: near A extrapolated one frame.
  const auto wa = World(skeleton, a_.clip);
  const glm::vec3 pelvis_a = wa[static_cast<size_t>(i) * joints].position;
  const glm::vec3 pelvis_prev = wa[static_cast<size_t>(i - 1) * joints].position;
  const glm::vec3 pelvis_out = wo[static_cast<size_t>(info.switch_frame + 1) * joints].position;
  EXPECT_LT(glm::distance(pelvis_out, 2.0f * pelvis_a - pelvis_prev), 0.01f);
}

TEST(DecayOffsetTest, HalvesAfterOneHalfLifeAndStartsWithTheGivenVelocity) {
  EXPECT_NEAR(DecayOffset(1.0, 0.0, 0.2, 0.2), 0.5, 1e-9);
  EXPECT_NEAR(DecayOffset(-3.0, 0.0, 0.2, 0.2), -1.5, 1e-9);
  EXPECT_LT(DecayOffset(1.0, 0.0, 0.2, 0.8), 0.01);
  EXPECT_EQ(DecayOffset(0.7, 5.0, 0.2, 0.0), 0.7);
  const double eps = 1e-7;
  EXPECT_NEAR((DecayOffset(0.7, 5.0, 0.2, eps) - 0.7) / eps, 5.0, 1e-4);
  // Monotone decay towards 0 without overshoot when still.
  double previous = 1.0;
  for (int step = 1; step < 200; ++step) {
    const double t = 0.01 * step;
    const double x = DecayOffset(1.0, 0.0, 0.2, t);
    EXPECT_LT(x, previous);
    EXPECT_GT(x, 0.0);
    previous = x;
  }
}

TEST_F(InertializeTest, RejectsBadInputNamingIt) {
  const Skeleton& skeleton = a_.skeleton;
  TransitionOptions options;
  auto message = [&](const Clip& a, int i, const Clip& b, int j, const TransitionOptions& o) {
    auto out = Transition(a, i, b, j, skeleton, o);
    EXPECT_FALSE(out.ok());
    EXPECT_EQ(out.status().code(), StatusCode::kInvalidArgument);
    return out.status().message();
  };
  const std::string frames = std::to_string(a_.clip.frame_count());
  EXPECT_NE(message(a_.clip, a_.clip.frame_count(), b_.clip, 0, options)
                .find("clip 'walk' (" + frames + " frames"),
            std::string::npos);
  EXPECT_NE(message(a_.clip, 0, b_.clip, -1, options).find("'walk2'"), std::string::npos);
  TransitionOptions bad = options;
  bad.duration = 0.0;
  EXPECT_NE(message(a_.clip, 0, b_.clip, 0, bad).find("duration"), std::string::npos);
  bad = options;
  bad.half_life = -1.0;
  EXPECT_NE(message(a_.clip, 0, b_.clip, 0, bad).find("half-life"), std::string::npos);
  Clip other = b_.clip;
  other.skeleton_id = 7;
  Clip mine = a_.clip;
  mine.skeleton_id = 3;
  EXPECT_NE(message(mine, 0, other, 0, options).find("different skeletons"), std::string::npos);
  Clip fewer = b_.clip;
  fewer.joint_count = 3;
  EXPECT_NE(message(a_.clip, 0, fewer, 0, options).find("joints"), std::string::npos);
  EXPECT_FALSE(ParseTransitionMethod("blend").ok());
  EXPECT_NE(ParseTransitionMethod("blend").status().message().find("'blend'"), std::string::npos);
  EXPECT_EQ(*ParseTransitionMethod("inertialize"), TransitionMethod::kInertialize);
}

TEST_F(InertializeTest, CrossfadeUsesPhasesWhenBothClipsHaveThem) {
  TransitionOptions options;
  options.method = TransitionMethod::kCrossfade;
  options.phase_align = true;
  TransitionInfo info;
  auto out = Transition(a_.clip, 60, b_.clip, 35, a_.skeleton, options, &info);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_TRUE(info.phase_aligned);
  EXPECT_TRUE(out->Validate(a_.skeleton).ok());
  options.phase_align = false;
  ASSERT_TRUE(Transition(a_.clip, 60, b_.clip, 35, a_.skeleton, options, &info).ok());
  EXPECT_FALSE(info.phase_aligned);
}

// ------------------------------------------------------------------ foot planting

TEST(TransitionPlantingTest, SyntheticGaitsStayWithinTheirSkatePerContact) {
  GaitSpec walk;
  walk.seconds = 5.0;
  const auto a = MakeGait(walk);
  GaitSpec faster = walk;
  faster.speed = 1.7;
  faster.cadence = 125;
  faster.initial_heading = 0.8;
  const auto b = MakeGait(faster);
  GaitSpec run;
  run.run = true;
  run.speed = 3.0;
  run.cadence = 165;
  run.initial_heading = -0.5;
  const auto c = MakeGait(run);
  ExpectPerContactSkateBound(a.skeleton, a.clip, b.clip, "synthetic walk->walk");
  ExpectPerContactSkateBound(a.skeleton, a.clip, c.clip, "synthetic walk->run");
  ExpectPerContactSkateBound(a.skeleton, c.clip, a.clip, "synthetic run->walk");
}

// Planting touches only the contacts around the transition: A's head before them and B's tail
// after them are what the unplanted transition has; and a phase-aligned crossfade's tail plays
// B's own frames (no fractional resampling).
TEST(TransitionPlantingTest, HeadAndTailAwayFromThePlantedContactsAreUntouched) {
  GaitSpec walk;
  walk.seconds = 5.0;
  const auto a = MakeGait(walk);
  GaitSpec faster = walk;
  faster.speed = 1.7;
  faster.cadence = 125;
  const auto b = MakeGait(faster);
  const int i = LeftOnsetAfter(a.skeleton, a.clip, 1.5),
            j = LeftOnsetAfter(a.skeleton, b.clip, 1.0);
  const int joints = a.skeleton.joint_count();
  for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
    TransitionOptions options;
    options.method = method;
    TransitionInfo info;
    auto out = Transition(a.clip, i, b.clip, j, a.skeleton, options, &info);
    options.plant_feet = false;
    auto raw = Transition(a.clip, i, b.clip, j, a.skeleton, options);
    ASSERT_TRUE(out.ok() && raw.ok());
    ASSERT_GE(info.planted_contacts, 1);
    // The frames that differ lie within a second of the transition's frames.
    int first_changed = -1, last_changed = -1;
    for (int f = 0; f < out->frame_count(); ++f) {
      for (int q = 0; q < joints; ++q) {
        const size_t k = static_cast<size_t>(f) * joints + q;
        if (out->rotations[k] != raw->rotations[k]) {
          if (first_changed < 0) first_changed = f;
          last_changed = f;
        }
      }
    }
    ASSERT_GE(first_changed, 0);
    EXPECT_GT(first_changed, info.switch_frame - 30) << TransitionMethodName(method);
    EXPECT_LT(last_changed, info.switch_frame + info.transition_frames + 30)
        << TransitionMethodName(method);
    EXPECT_LT(last_changed, out->frame_count() - 10);
    if (method != TransitionMethod::kCrossfade) continue;
    // The crossfade's last frame is one of B's frames (same fps): its left thigh's local
    // rotation (moving throughout a walk; untouched there by planting) is exactly one of B's.
    const int thigh = a.skeleton.FindJoint("LeftUpLeg");
    ASSERT_GT(thigh, 0);
    const glm::quat last =
        out->rotations[static_cast<size_t>(out->frame_count() - 1) * joints + thigh];
    bool found = false;
    for (int f = 0; f < b.clip.frame_count() && !found; ++f) {
      const glm::quat q = b.clip.rotations[static_cast<size_t>(f) * joints + thigh];
      found = std::abs(std::abs(glm::dot(q, last)) - 1.0f) < 1e-7f &&
              glm::length(glm::vec3(q.x, q.y, q.z) - glm::vec3(last.x, last.y, last.z)) < 1e-6f;
    }
    EXPECT_TRUE(found) << "the crossfade's tail should play B's own frames";
  }
}

}  // namespace
}  // namespace motionkb
