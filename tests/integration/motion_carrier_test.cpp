// Rigs whose joint 0 stays still while a child carries the motion (Bandai's `joint_Root` above
// `Hips`; tests/clip_variants.h WithStaticRoot for any clip): motion/motion_carrier.h names the
// carrier, and every job that moves root motion (transition, synthesis and fit-steps, loop
// sampling, the quality's root step) acts on it. Judged from the output frames as a viewer
// would: the body never teleports, no joint's rotation steps more than the sources' largest
// step plus 5 degrees, the static root stays static, and on synthetic gaits the body moves
// exactly as it does on the same motion with an ordinary root.

#include "motion/motion_carrier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/bvh_reader.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "query/locomotion_blend.h"
#include "query/motion_quality.h"
#include "query/pose.h"
#include "query/step_control.h"
#include "query/transition.h"
#include "tests/support/clip_variants.h"
#include "tests/support/query_checks.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb::testing {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::vector<JointTransform> World(const Skeleton& skeleton, const Clip& clip) {
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * clip.joint_count);
  EXPECT_TRUE(ComputeWorldPoses(skeleton, clip, world).ok());
  return world;
}

double Angle(const glm::quat& a, const glm::quat& b) {
  const double d = std::min(1.0, std::abs(static_cast<double>(glm::dot(a, b))));
  return 2.0 * std::acos(d);
}

// Largest per-frame step of `joint`'s local rotation (radians); every joint's when joint < 0.
double LargestRotationStep(const Clip& clip, int joint = -1) {
  double largest = 0.0;
  const int joints = clip.joint_count;
  for (int f = 1; f < clip.frame_count(); ++f) {
    for (int j = 0; j < joints; ++j) {
      if (joint >= 0 && j != joint) continue;
      largest = std::max(largest, Angle(clip.rotations[static_cast<size_t>(f - 1) * joints + j],
                                        clip.rotations[static_cast<size_t>(f) * joints + j]));
    }
  }
  return largest;
}

// Largest per-frame floor-plane step of `joint`'s world position (metres).
double LargestFloorStep(const Skeleton& skeleton, const Clip& clip, int joint) {
  const auto world = World(skeleton, clip);
  const int joints = clip.joint_count;
  double largest = 0.0;
  for (int f = 1; f < clip.frame_count(); ++f) {
    const glm::vec3 d = world[static_cast<size_t>(f) * joints + joint].position -
                        world[static_cast<size_t>(f - 1) * joints + joint].position;
    largest = std::max(largest, std::hypot(static_cast<double>(d.x), static_cast<double>(d.z)));
  }
  return largest;
}

// Joint 0 holds the same local values in every frame.
void ExpectStaticRoot(const Clip& clip, const glm::vec3& position, const glm::quat& rotation,
                      const std::string& label) {
  for (int f = 0; f < clip.frame_count(); ++f) {
    ASSERT_LT(glm::length(clip.root_positions[f] - position), 1e-5f) << label << " frame " << f;
    ASSERT_LT(Angle(clip.rotations[static_cast<size_t>(f) * clip.joint_count], rotation), 1e-4)
        << label << " frame " << f;
  }
}

// Every joint of `plain` moves in the world as joint + 1 of `rigged` (its static-root variant).
void ExpectSameBody(const Skeleton& plain_skeleton, const Clip& plain,
                    const Skeleton& rigged_skeleton, const Clip& rigged, float tolerance,
                    const std::string& label) {
  ASSERT_EQ(plain.frame_count(), rigged.frame_count()) << label;
  const auto a = World(plain_skeleton, plain);
  const auto b = World(rigged_skeleton, rigged);
  const int n = plain.joint_count;
  float worst = 0.0f;
  for (int f = 0; f < plain.frame_count(); ++f) {
    for (int j = 0; j < n; ++j) {
      worst = std::max(worst, glm::length(a[static_cast<size_t>(f) * n + j].position -
                                          b[static_cast<size_t>(f) * (n + 1) + j + 1].position));
    }
  }
  EXPECT_LT(worst, tolerance) << label;
}

GaitSpec WalkSpec() {
  GaitSpec spec;
  spec.seconds = 4.0;
  return spec;
}

GaitSpec RunSpec() {
  GaitSpec spec;
  spec.run = true;
  spec.speed = 3.0;
  spec.cadence = 165;
  spec.seconds = 3.0;
  return spec;
}

int LeftOnsetAfter(const Skeleton& skeleton, const Clip& clip, double seconds) {
  ClipAnalysis analysis;
  EXPECT_TRUE(AnalyzeClip(skeleton, clip, DetectFeet(skeleton), {}, &analysis).ok());
  for (const FootContact& c : analysis.contacts) {
    if (c.foot == Side::kLeft && c.step && c.first >= seconds * clip.fps) return c.first;
  }
  return -1;
}

TEST(MotionCarrierTest, NamesTheMovingChildBelowAStaticRoot) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  const SkeletonFeet feet = DetectFeet(walk.skeleton);
  EXPECT_EQ(FindMotionCarrier(walk.skeleton, walk.clip, feet.pelvis), 0);
  const ClipVariant rigged = WithStaticRoot(walk.skeleton, walk.clip);
  const SkeletonFeet rigged_feet = DetectFeet(rigged.skeleton);
  ASSERT_EQ(rigged_feet.pelvis, 1);
  EXPECT_EQ(FindMotionCarrier(rigged.skeleton, rigged.clip, rigged_feet.pelvis), 1);
  // Without feet: down the single-child chain from the static root.
  EXPECT_EQ(FindMotionCarrier(rigged.skeleton, rigged.clip, -1), 1);
  // A root that moves keeps the motion, even with the pelvis below it.
  ClipVariant moved = rigged;
  moved.clip.root_positions[5].x += 0.01f;
  EXPECT_EQ(FindMotionCarrier(moved.skeleton, moved.clip, rigged_feet.pelvis), 0);
  const Clip* both[] = {&rigged.clip, &moved.clip};
  EXPECT_EQ(CommonMotionCarrier(rigged.skeleton, both, rigged_feet.pelvis), 0);
  // Nothing moves (one frame): the pelvis carries it.
  Clip still = rigged.clip;
  still.root_positions.resize(1);
  still.rotations.resize(still.joint_count);
  still.translations.resize(still.joint_count);
  EXPECT_EQ(FindMotionCarrier(rigged.skeleton, still, rigged_feet.pelvis), 1);
}

TEST(MotionCarrierTest, LiftAndLowerKeepEveryJointWhereItWas) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  const ClipVariant rigged = RotatedAboutVertical(WithStaticRoot(walk.skeleton, walk.clip).skeleton,
                                                  WithStaticRoot(walk.skeleton, walk.clip).clip,
                                                  0.7, glm::vec3(1.0f, 0.0f, -2.0f));
  const Clip lifted = LiftCarrier(rigged.skeleton, rigged.clip, 1);
  ASSERT_TRUE(lifted.Validate(rigged.skeleton).ok());
  const auto before = World(rigged.skeleton, rigged.clip);
  const auto after = World(rigged.skeleton, lifted);
  const int n = rigged.clip.joint_count;
  for (int f = 0; f < lifted.frame_count(); ++f) {
    ASSERT_LT(
        glm::length(lifted.root_positions[f] - before[static_cast<size_t>(f) * n + 1].position),
        1e-5f);
    for (int j = 1; j < n; ++j) {
      const size_t k = static_cast<size_t>(f) * n + j;
      ASSERT_LT(glm::length(after[k].position - before[k].position), 1e-4f) << f << " " << j;
    }
  }
  Clip lowered = lifted;
  ASSERT_TRUE(LowerCarrier(rigged.skeleton, rigged.clip, 1, &lowered).ok());
  ExpectStaticRoot(lowered, rigged.clip.root_positions[0], rigged.clip.rotations[0], "lowered");
  const auto back = World(rigged.skeleton, lowered);
  for (size_t k = 0; k < back.size(); ++k) {
    ASSERT_LT(glm::length(back[k].position - before[k].position), 1e-4f) << "entry " << k;
  }
  // Carried by joint 0: nothing to do.
  Clip same = walk.clip;
  ASSERT_TRUE(LowerCarrier(walk.skeleton, walk.clip, 0, &same).ok());
  EXPECT_EQ(same.rotations, walk.clip.rotations);
  // A reference of another shape is refused.
  Clip wrong = lifted;
  EXPECT_FALSE(LowerCarrier(rigged.skeleton, walk.clip, 1, &wrong).ok());
}

// Walk -> run turned 150 degrees and moved (a take crossing the room the other way), both on a
// static root: the body moves as on the ordinary rig, joint 0 stays where A has it, nothing
// jumps.
TEST(MotionCarrierTest, TransitionMovesTheBodyNotTheStaticRoot) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  const SyntheticGait run = MakeGait(RunSpec());
  const ClipVariant turned =
      RotatedAboutVertical(run.skeleton, run.clip, 150.0 * kDeg, glm::vec3(3.0f, 0.0f, 1.0f));
  const ClipVariant a = WithStaticRoot(walk.skeleton, walk.clip);
  const ClipVariant b = WithStaticRoot(turned.skeleton, turned.clip);
  const int i = LeftOnsetAfter(walk.skeleton, walk.clip, 1.5);
  const int j = LeftOnsetAfter(run.skeleton, run.clip, 1.0);
  ASSERT_GE(i, 0);
  ASSERT_GE(j, 0);
  const double source_step =
      std::max(LargestRotationStep(a.clip, 1), LargestRotationStep(b.clip, 1));
  const double source_floor =
      std::max(LargestFloorStep(a.skeleton, a.clip, 1), LargestFloorStep(b.skeleton, b.clip, 1));
  for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
    const std::string label = TransitionMethodName(method);
    TransitionOptions options;
    options.method = method;
    auto plain = Transition(walk.clip, i, turned.clip, j, walk.skeleton, options);
    auto rigged = Transition(a.clip, i, b.clip, j, a.skeleton, options);
    ASSERT_TRUE(plain.ok()) << plain.status().ToString();
    ASSERT_TRUE(rigged.ok()) << rigged.status().ToString();
    ASSERT_TRUE(rigged->Validate(a.skeleton).ok());
    ExpectStaticRoot(*rigged, glm::vec3(0.0f), glm::quat(1, 0, 0, 0), label);
    ExpectSameBody(walk.skeleton, *plain, a.skeleton, *rigged, 2e-3f, label);
    // The synthetic legs move by translations, so the sources' leg rotations never step and the
    // planting IK's do: judged against the ordinary rig's result, joint by joint, instead.
    for (int q = 1; q < rigged->joint_count; ++q) {
      EXPECT_NEAR(LargestRotationStep(*rigged, q), LargestRotationStep(*plain, q - 1), 1e-3)
          << label << " " << a.skeleton.joints[q].name;
    }
    EXPECT_LE(LargestRotationStep(*rigged, 1), source_step + 5.0 * kDeg) << label;
    EXPECT_LE(LargestFloorStep(a.skeleton, *rigged, 1), source_floor + 0.02) << label;
  }
}

// Synthesis and fit-steps from two walks crossing the room in different directions, on a
// static root: the body is the ordinary rig's, joint 0 stays put.
TEST(MotionCarrierTest, BlendAndFitStepsMoveTheBodyNotTheStaticRoot) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  GaitSpec faster = WalkSpec();
  faster.speed = 1.6;
  faster.cadence = 120;
  const SyntheticGait other = MakeGait(faster);
  const ClipVariant other_turned =
      RotatedAboutVertical(other.skeleton, other.clip, 2.5, glm::vec3(-2.0f, 0.0f, 4.0f));
  const ClipVariant a = WithStaticRoot(walk.skeleton, walk.clip);
  const ClipVariant b = WithStaticRoot(other_turned.skeleton, other_turned.clip);
  const auto plain_a = PrepareSource(walk.skeleton, walk.clip);
  const auto plain_b = PrepareSource(other_turned.skeleton, other_turned.clip);
  const auto rigged_a = PrepareSource(a.skeleton, a.clip);
  const auto rigged_b = PrepareSource(b.skeleton, b.clip);
  EXPECT_EQ(rigged_a->cycle.carrier, 1);
  const PreparedCycle plain_cycles[] = {plain_a->cycle, plain_b->cycle};
  const PreparedCycle rigged_cycles[] = {rigged_a->cycle, rigged_b->cycle};
  const float weights[] = {0.6f, 0.4f};
  BlendOptions options;
  options.duration = 3.0;
  auto plain = BlendCycles(plain_cycles, weights, options);
  auto rigged = BlendCycles(rigged_cycles, weights, options);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  ASSERT_TRUE(rigged.ok()) << rigged.status().ToString();
  ASSERT_TRUE(rigged->Validate(a.skeleton).ok());
  ExpectStaticRoot(*rigged, glm::vec3(0.0f), glm::quat(1, 0, 0, 0), "blend");
  ExpectSameBody(walk.skeleton, *plain, a.skeleton, *rigged, 2e-3f, "blend");
  const double source_floor =
      std::max(LargestFloorStep(a.skeleton, a.clip, 1), LargestFloorStep(b.skeleton, b.clip, 1));
  EXPECT_LE(LargestFloorStep(a.skeleton, *rigged, 1), source_floor + 0.01);

  StepRequest request;
  request.distance = 5.0;
  auto steps = FitSteps(rigged_b->cycle, request);
  ASSERT_TRUE(steps.ok()) << steps.status().ToString();
  ExpectStaticRoot(steps->clip, glm::vec3(0.0f), glm::quat(1, 0, 0, 0), "fit-steps");
  EXPECT_LE(steps->end_error, 0.02);
  auto plain_steps = FitSteps(plain_b->cycle, request);
  ASSERT_TRUE(plain_steps.ok());
  ExpectSameBody(other.skeleton, plain_steps->clip, b.skeleton, steps->clip, 2e-3f, "fit-steps");
}

// A loop continues the carrier's travel: frames sampled across the loop's seam step no more
// than the clip's own frames, and match the ordinary rig's loop.
TEST(MotionCarrierTest, LoopSamplingCarriesTheChildsTravelOn) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  const ClipVariant rigged = WithStaticRoot(walk.skeleton, walk.clip);
  const int n = rigged.clip.joint_count;
  std::vector<glm::quat> rotations(n), plain_rotations(n - 1);
  std::vector<glm::vec3> translations(n), plain_translations(n - 1);
  std::vector<JointTransform> world(n), plain_world(n - 1);
  std::vector<int> parents, plain_parents;
  for (const Joint& j : rigged.skeleton.joints) parents.push_back(j.parent);
  for (const Joint& j : walk.skeleton.joints) plain_parents.push_back(j.parent);
  const double duration = rigged.clip.duration_seconds();
  const double dt = 1.0 / rigged.clip.fps;
  const double own_step = LargestFloorStep(rigged.skeleton, rigged.clip, 1);
  glm::vec3 previous(0.0f);
  double largest = 0.0;
  for (int k = -20; k <= 20; ++k) {
    const double t = 2.0 * duration + k * dt;
    glm::vec3 root(0.0f), plain_root(0.0f);
    ASSERT_TRUE(SamplePose(rigged.clip, rigged.skeleton, t, TimeWrap::kLoop,
                           {&root, rotations, translations})
                    .ok());
    ASSERT_TRUE(SamplePose(walk.clip, walk.skeleton, t, TimeWrap::kLoop,
                           {&plain_root, plain_rotations, plain_translations})
                    .ok());
    EXPECT_EQ(root, glm::vec3(0.0f));
    LocalToWorld(parents, rotations, translations, world);
    LocalToWorld(plain_parents, plain_rotations, plain_translations, plain_world);
    ASSERT_LT(glm::length(world[1].position - plain_world[0].position), 1e-4f) << "k " << k;
    const glm::vec3 p = world[1].position;
    if (k > -20)
      largest = std::max(largest, std::hypot(static_cast<double>(p.x - previous.x),
                                             static_cast<double>(p.z - previous.z)));
    previous = p;
  }
  EXPECT_LE(largest, own_step + 0.01);
  const float travel = walk.clip.root_positions.back().z - walk.clip.root_positions[0].z;
  EXPECT_GT(previous.z - walk.clip.root_positions[0].z, 2.0f * travel);
}

TEST(MotionCarrierTest, QualityRootStepMeasuresTheCarrierAndSeesItsJumps) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  const ClipVariant rigged = WithStaticRoot(walk.skeleton, walk.clip);
  const ContinuityReport plain = MeasureContinuity(walk.skeleton, walk.clip);
  const ContinuityReport carried = MeasureContinuity(rigged.skeleton, rigged.clip);
  EXPECT_EQ(plain.root_step_joint, 0);
  EXPECT_EQ(carried.root_step_joint, 1);
  EXPECT_GT(carried.max_root_step_m, 0.03);  // 1.3 m/s at 30 fps
  EXPECT_NEAR(carried.max_root_step_m, plain.max_root_step_m, 1e-4);
  // The body jumps half a metre at frame 40 and back at 41.
  ClipVariant jumped = rigged;
  jumped.clip.translations[static_cast<size_t>(40) * jumped.clip.joint_count + 1].x += 0.5f;
  const ContinuityReport seen = MeasureContinuity(jumped.skeleton, jumped.clip);
  EXPECT_EQ(seen.root_step_joint, 1);
  EXPECT_GT(seen.max_root_step_m, 0.49);
}

// The Bandai rig: walk -> run with the run turned 150 degrees about the vertical (crossing the
// room the other way), both methods; a looped walk; the quality's root step.
TEST(MotionCarrierTest, BandaiStaticRootStaysAndTheBodyNeverJumps) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto load = [&](const std::string& name) {
    auto motion = reader.ReadFile((dir / ("dataset-1_" + name + ".bvh")).string());
    EXPECT_TRUE(motion.ok()) << motion.status().ToString();
    return std::move(motion).value();
  };
  const ImportedMotion walk = load("walk_active_001");
  const ImportedMotion run = load("run_active_001");
  const Skeleton& skeleton = walk.skeleton;
  const int hips = skeleton.FindJoint("Hips");
  ASSERT_EQ(hips, 1);
  ASSERT_TRUE(skeleton.SameStructure(run.skeleton, 1e-3f));
  EXPECT_EQ(FindMotionCarrier(skeleton, walk.clip, DetectFeet(skeleton).pelvis), hips);
  const ClipVariant turned =
      RotatedAboutVertical(run.skeleton, run.clip, 150.0 * kDeg, glm::vec3(2.0f, 0.0f, 1.0f));
  const int i = walk.clip.frame_count() / 2, j = 10;
  const double source_step =
      std::max(LargestRotationStep(walk.clip), LargestRotationStep(turned.clip));
  const double source_hips =
      std::max(LargestRotationStep(walk.clip, hips), LargestRotationStep(turned.clip, hips));
  const double source_floor = std::max(LargestFloorStep(skeleton, walk.clip, hips),
                                       LargestFloorStep(skeleton, turned.clip, hips));
  for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
    const std::string label = TransitionMethodName(method);
    TransitionOptions options;
    options.method = method;
    auto out = Transition(walk.clip, i, turned.clip, j, skeleton, options);
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    ExpectStaticRoot(*out, walk.clip.root_positions[0], walk.clip.rotations[0], label);
    EXPECT_LE(LargestRotationStep(*out), source_step + 5.0 * kDeg) << label;
    EXPECT_LE(LargestRotationStep(*out, hips), source_hips + 5.0 * kDeg) << label;
    EXPECT_LE(LargestFloorStep(skeleton, *out, hips), source_floor + 0.02) << label;
    const ContinuityReport c = MeasureContinuity(skeleton, *out);
    EXPECT_EQ(c.root_step_joint, hips);
    EXPECT_GT(c.max_root_step_m, 0.01) << label;
  }
  // Looping the walk: the body carries on from where the take ended.
  const int n = skeleton.joint_count();
  std::vector<glm::quat> rotations(n);
  std::vector<glm::vec3> translations(n);
  std::vector<JointTransform> world(n);
  std::vector<int> parents;
  for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
  const double dt = 1.0 / walk.clip.fps;
  const double duration = walk.clip.duration_seconds();
  glm::vec3 previous(0.0f);
  double largest = 0.0;
  for (int k = -5; k <= 5; ++k) {
    glm::vec3 root(0.0f);
    ASSERT_TRUE(SamplePose(walk.clip, skeleton, duration + k * dt, TimeWrap::kLoop,
                           {&root, rotations, translations})
                    .ok());
    LocalToWorld(parents, rotations, translations, world);
    const glm::vec3 p = world[hips].position;
    if (k > -5)
      largest = std::max(largest, std::hypot(static_cast<double>(p.x - previous.x),
                                             static_cast<double>(p.z - previous.z)));
    previous = p;
  }
  EXPECT_LE(largest, LargestFloorStep(skeleton, walk.clip, hips) + 0.02);
}

// Through the binary: `quality` names the carrier it measured and sees its steps (CLI JSON and
// text; HTTP serves the same MotionQualityJson), `sample --loop` walks the body on.
TEST(MotionCarrierTest, CommandLineQualityAndLoopUseTheCarrier) {
  const SyntheticGait walk = MakeGait(WalkSpec());
  const ClipVariant rigged = WithStaticRoot(walk.skeleton, walk.clip);
  TempDir temp;
  const std::string library = temp.File("lib.mkb");
  const std::string file =
      temp.Write("static_root_walk.bvh", BvhText(rigged.skeleton, rigged.clip, 0.01));
  Process import = RunMotionkb({"import", file, "--library", library}, temp);
  ASSERT_EQ(import.exit_code, 0) << import.err;
  Process quality =
      RunMotionkb({"quality", "static_root_walk", "--json", "--library", library}, temp);
  ASSERT_EQ(quality.exit_code, 0) << quality.err;
  const nlohmann::json q = nlohmann::json::parse(quality.out);
  const nlohmann::json& c = q["clips"][0]["continuity"];
  ASSERT_TRUE(c.contains("max_root_step_joint")) << quality.out;
  EXPECT_EQ(c["max_root_step_joint"], "Hips");
  EXPECT_GT(c["max_root_step_m"].get<double>(), 0.03);
  Process text = RunMotionkb({"quality", "static_root_walk", "--library", library}, temp);
  EXPECT_NE(text.out.find("m (Hips)"), std::string::npos) << text.out;

  // Half a second into the second pass of the loop against half a second into the first: the
  // hips are one pass's travel further on, not back at the start.
  const auto hips_at = [&](double t) {
    Process run = RunMotionkb({"sample", "static_root_walk", "--time", std::to_string(t), "--loop",
                               "--json", "--library", library},
                              temp);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    const nlohmann::json pose = nlohmann::json::parse(run.out);
    for (const auto& joint : pose["joints"]) {
      if (joint["name"] == "Hips") {
        return glm::vec3(joint["world_position"][0].get<float>(),
                         joint["world_position"][1].get<float>(),
                         joint["world_position"][2].get<float>());
      }
    }
    ADD_FAILURE() << "no Hips in " << run.out;
    return glm::vec3(0.0f);
  };
  const glm::vec3 travel = walk.clip.root_positions.back() - walk.clip.root_positions.front();
  const glm::vec3 moved = hips_at(rigged.clip.duration_seconds() + 0.5) - hips_at(0.5);
  EXPECT_LT(glm::length(moved - travel), 0.01f) << moved.x << " " << moved.z;
}

}  // namespace
}  // namespace motionkb::testing
