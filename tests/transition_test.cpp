// Transitions (query/transition.h): re-alignment of B onto A's position and heading, continuity
// at the switch, inertialization's offset decay, bad input; on synthetic gaits.

#include "query/transition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "db/feet.h"
#include "db/forward_kinematics.h"
#include "tests/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::GaitSpec;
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
  auto out = Transition(a_.clip, i, b_.clip, j, skeleton, Options(), &info);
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

}  // namespace
}  // namespace motionkb
