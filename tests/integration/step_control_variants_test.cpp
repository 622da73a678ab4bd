// Step control (query/step_control.h) judged as a viewer would, from the frames it writes:
// long distances go straight whatever the source cycle's own turn, the step count is exact,
// the stride stays in the step range (or the request is refused naming it), a target time is
// met within a frame, the reported stride and cadence are the result's, and a take turned
// 180 degrees and moved gives the same motion up to that rigid motion. On synthetic walks
// with known truth and on the Bandai walks (a static joint_Root above the moving Hips).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "importers/bvh_reader.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "query/step_control.h"
#include "tests/support/clip_variants.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

constexpr double kPi = std::numbers::pi;

// A take ready for step control: its own copy of skeleton and clip (the cycle points into
// them), its feet, analysis and middle gait cycle, as `motionkb fit-steps` picks it.
struct Take {
  Skeleton skeleton;
  Clip clip;
  SkeletonFeet feet;
  ClipAnalysis analysis;
  PreparedCycle cycle;
};

std::unique_ptr<Take> Prepare(Skeleton skeleton, Clip clip) {
  auto t = std::make_unique<Take>();
  t->skeleton = std::move(skeleton);
  t->clip = std::move(clip);
  t->feet = DetectFeet(t->skeleton);
  EXPECT_TRUE(t->feet.found()) << t->feet.note;
  EXPECT_TRUE(AnalyzeClip(t->skeleton, t->clip, t->feet, {}, &t->analysis).ok());
  EXPECT_FALSE(t->analysis.cycles.empty()) << t->clip.name << ": " << ContactsText(t->analysis);
  if (t->analysis.cycles.empty()) return nullptr;
  auto p = PrepareCycle(CycleSource{&t->clip, &t->skeleton, &t->analysis,
                                    static_cast<int>(t->analysis.cycles.size()) / 2, t->feet});
  EXPECT_TRUE(p.ok()) << p.status().message();
  if (!p.ok()) return nullptr;
  t->cycle = std::move(p).value();
  return t;
}

std::unique_ptr<Take> Synthetic(double turn_rate) {
  testing::GaitSpec spec;
  spec.turn_rate = turn_rate;
  spec.seconds = 5.0;
  testing::SyntheticGait gait = testing::MakeGait(spec);
  return Prepare(std::move(gait.skeleton), std::move(gait.clip));
}

std::unique_ptr<Take> Bandai(const std::filesystem::path& dir, const std::string& stem) {
  BvhReader reader;
  auto motion = reader.ReadFile((dir / (stem + ".bvh")).string());
  EXPECT_TRUE(motion.ok()) << motion.status().ToString();
  if (!motion.ok()) return nullptr;
  return Prepare(std::move(motion->skeleton), std::move(motion->clip));
}

// What a viewer sees of a result, from its frames: the pelvis's floor path over the moving
// frames (the hold after arrival excluded) and the analysis of the whole clip.
struct Seen {
  double travelled = 0.0;  // m, start to end
  double lateral = 0.0;    // m, largest distance from the start-to-end line
  ClipAnalysis analysis;
};

Seen Look(const Take& t, const StepResult& r) {
  Seen seen;
  const int joints = r.clip.joint_count;
  std::vector<JointTransform> world(static_cast<size_t>(r.clip.frame_count()) * joints);
  EXPECT_TRUE(ComputeWorldPoses(t.skeleton, r.clip, world).ok());
  auto at = [&](int f) {
    const glm::vec3& p = world[static_cast<size_t>(f) * joints + t.feet.pelvis].position;
    return glm::dvec2(p.x, p.z);
  };
  const int last = r.info.moving_frames - 1;
  const glm::dvec2 chord = at(last) - at(0);
  seen.travelled = glm::length(chord);
  const glm::dvec2 along = chord / seen.travelled;
  for (int f = 0; f <= last; ++f) {
    const glm::dvec2 d = at(f) - at(0);
    seen.lateral = std::max(seen.lateral, std::abs(d.x * along.y - d.y * along.x));
  }
  EXPECT_TRUE(AnalyzeClip(t.skeleton, r.clip, t.feet, {}, &seen.analysis).ok());
  return seen;
}

// The checks every fit must pass, measured on its frames.
void ExpectStraightWholeSteps(const Take& t, const StepResult& r, double distance,
                              const std::string& label) {
  SCOPED_TRACE(label);
  const Seen seen = Look(t, r);
  EXPECT_NEAR(seen.travelled, distance, 0.02);
  EXPECT_LE(seen.lateral, 0.01 * distance) << "the path bends away from the straight line";
  EXPECT_NEAR(r.lateral, seen.lateral, 1e-3) << "the reported distance from the line";
  EXPECT_EQ(seen.analysis.step_count, r.steps) << ContactsText(seen.analysis);
  // The real step, stride and cadence are the ones reported, and lie in the ranges.
  EXPECT_GE(r.step, r.min_step * 0.99);
  EXPECT_LE(r.step, r.max_step * 1.01);
  EXPECT_NEAR(r.stride, 2.0 * r.step, 1e-12);
  EXPECT_NEAR(r.step, r.cycle_step * r.travel_scale, 1e-9);
  EXPECT_NEAR(r.step, seen.travelled / r.steps, 0.02 * r.step);
  EXPECT_NEAR(seen.analysis.facts.stride, r.stride, 0.03 * r.stride);
  EXPECT_NEAR(seen.analysis.facts.cadence, r.cadence, 0.03 * r.cadence);
  // Straight: the body does not turn either.
  EXPECT_LE(std::abs(seen.analysis.facts.turn_rate), 0.5 * kPi / 180.0)
      << "turn " << seen.analysis.facts.turn_rate * 180.0 / kPi << " deg/s";
  EXPECT_GE(MinConsecutiveDot(r.clip), 0.0f);
}

TEST(StepControlVariants, FiftyMetresGoStraightFromATurningSyntheticWalk) {
  // 2.8 deg/s as in the issue, and a tight curve of 17 deg/s.
  for (const double turn_deg : {2.8, -17.0}) {
    const auto t = Synthetic(turn_deg * kPi / 180.0);
    ASSERT_NE(t, nullptr);
    ASSERT_GT(std::abs(t->cycle.twist_turn),
              0.5 * std::abs(turn_deg) * kPi / 180.0 * t->cycle.duration);
    StepRequest request;
    request.distance = 50.0;
    auto r = FitSteps(t->cycle, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_NEAR(r->removed_turn * 180.0 / kPi, turn_deg, 0.35 * std::abs(turn_deg));
    EXPECT_NEAR(r->travel_scale, 1.0, 0.02) << "no stretching to make the chord";
    ExpectStraightWholeSteps(*t, *r, 50.0, "turn " + std::to_string(turn_deg) + " deg/s");
  }
}

TEST(StepControlVariants, FiftyMetresGoStraightOnBandaiWalks) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  // Before straightening, the middle cycles of these drew arcs of 40 to 176 degrees over 50 m
  // and needed travel x1.03 to x4.8 to make the chord.
  for (const char* stem :
       {"dataset-1_walk_normal_001", "dataset-1_walk_tired_001", "dataset-1_walk_happy_002",
        "dataset-1_walk_not-confident_001", "dataset-1_walk_active_001"}) {
    const auto t = Bandai(dir, stem);
    ASSERT_NE(t, nullptr) << stem;
    StepRequest request;
    request.distance = 50.0;
    auto r = FitSteps(t->cycle, request);
    ASSERT_TRUE(r.ok()) << stem << ": " << r.status().message();
    EXPECT_NEAR(r->travel_scale, 1.0, 0.05) << stem;
    ExpectStraightWholeSteps(*t, *r, 50.0, stem);
  }
}

std::string Fixed3(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value);
  return text;
}

TEST(StepControlVariants, GivenStepsAreExactAndStayInTheStepRange) {
  const auto t = Synthetic(0.05);
  ASSERT_NE(t, nullptr);
  StepRequest request;
  request.distance = 6.0;
  auto chosen = FitSteps(t->cycle, request);
  ASSERT_TRUE(chosen.ok()) << chosen.status().message();
  const double lo = chosen->min_step, hi = chosen->max_step;
  const int fewest = static_cast<int>(std::ceil(6.0 / hi)), most = static_cast<int>(6.0 / lo);
  ASSERT_LT(fewest, most);
  for (const int n : {fewest, most}) {
    request.steps = n;
    auto r = FitSteps(t->cycle, request);
    ASSERT_TRUE(r.ok()) << n << " steps: " << r.status().message();
    EXPECT_EQ(r->steps, n);
    ExpectStraightWholeSteps(*t, *r, 6.0, std::to_string(n) + " steps");
  }
  // One step fewer or more than fit: refused, naming the step range and the counts that fit.
  const std::string range = Fixed3(lo) + ".." + Fixed3(hi) + " m";
  for (const int n : {fewest - 1, most + 1, 1}) {
    request.steps = n;
    auto r = FitSteps(t->cycle, request);
    ASSERT_FALSE(r.ok()) << n << " steps were accepted: step " << 6.0 / n;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("outside the step range " + range), std::string::npos)
        << r.status().message();
    EXPECT_NE(r.status().message().find(std::to_string(fewest) + ".." + std::to_string(most) +
                                        " steps fit"),
              std::string::npos)
        << r.status().message();
  }
}

TEST(StepControlVariants, TargetTimeWithinAFrameWithStrideAndCadenceTogether) {
  const auto t = Synthetic(0.0);
  ASSERT_NE(t, nullptr);
  const double fps = t->clip.fps;
  // 10 m in 10 s: 1.0 m/s from a 1.3 m/s cycle. Both the stride and the cadence come down
  // (retiming alone would keep the stride and walk in slow motion).
  for (const double time : {10.0, 9.37}) {
    StepRequest request;
    request.distance = 10.0;
    request.time = time;
    auto r = FitSteps(t->cycle, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ExpectStraightWholeSteps(*t, *r, 10.0, "in " + std::to_string(time) + " s");
    EXPECT_LE(std::abs(r->time - time), 0.5 / fps);
    EXPECT_LT(r->step, 0.97 * r->cycle_step);
    EXPECT_LT(r->cadence, 0.97 * r->cycle_cadence);
    EXPECT_GE(r->cadence, r->min_cadence);
    EXPECT_LE(r->cadence, r->max_cadence);
    // Arrival seen on the frames: the last step lands within a frame of the time asked.
    const Seen seen = Look(*t, *r);
    int landing = -1;
    for (const FootContact& c : seen.analysis.contacts) {
      if (c.step) landing = std::max(landing, c.first);
    }
    EXPECT_LE(std::abs(landing / fps - time), 1.0 / fps + 1e-9) << ContactsText(seen.analysis);
  }
  // 10 m in 3 s asks 3.3 m/s of a walk: no step count fits both ranges; the message names them.
  StepRequest fast;
  fast.distance = 10.0;
  fast.time = 3.0;
  auto refused = FitSteps(t->cycle, fast);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("10.00 m in 3.00 s (3.33 m/s) cannot be covered"),
            std::string::npos)
      << refused.status().message();
  EXPECT_NE(refused.status().message().find("steps/min"), std::string::npos);
  // A step count whose cadence leaves the range at that time.
  StepRequest counted;
  counted.distance = 10.0;
  counted.time = 10.0;
  counted.steps = 12;  // 72 steps/min from a 109 steps/min cycle (range 87..131)
  auto slow = FitSteps(t->cycle, counted);
  ASSERT_FALSE(slow.ok());
  EXPECT_NE(slow.status().message().find("outside the cadence range"), std::string::npos)
      << slow.status().message();
  counted.time = -1.0;
  EXPECT_FALSE(FitSteps(t->cycle, counted).ok());
}

// Every joint's world position over the moving frames of `b`, carried by the rigid motion
// (about the vertical) that takes b's first pelvis floor position and hips' facing onto a's;
// the largest distance from a's.
double RigidDifference(const Take& ta, const StepResult& a, const Take& tb, const StepResult& b) {
  const int joints = a.clip.joint_count;
  EXPECT_EQ(joints, b.clip.joint_count);
  EXPECT_EQ(a.clip.frame_count(), b.clip.frame_count());
  std::vector<JointTransform> wa(static_cast<size_t>(a.clip.frame_count()) * joints);
  std::vector<JointTransform> wb(wa.size());
  EXPECT_TRUE(ComputeWorldPoses(ta.skeleton, a.clip, wa).ok());
  EXPECT_TRUE(ComputeWorldPoses(tb.skeleton, b.clip, wb).ok());
  auto facing = [&](const std::vector<JointTransform>& w, const SkeletonFeet& feet) {
    const glm::vec3 across = w[feet.left.hip].position - w[feet.right.hip].position;
    return std::atan2(-static_cast<double>(across.z), static_cast<double>(across.x));
  };
  const float turn = static_cast<float>(facing(wa, ta.feet) - facing(wb, tb.feet));
  const glm::quat yaw = glm::angleAxis(turn, glm::vec3(0.0f, 1.0f, 0.0f));
  glm::vec3 pa = wa[ta.feet.pelvis].position, pb = wb[tb.feet.pelvis].position;
  pa.y = pb.y = 0.0f;
  double worst = 0.0;
  for (size_t i = 0; i < wa.size(); ++i) {
    const glm::vec3 moved = yaw * (wb[i].position - pb) + pa;
    worst = std::max(worst, static_cast<double>(glm::length(moved - wa[i].position)));
  }
  return worst;
}

TEST(StepControlVariants, ATakeTurnedAndMovedGivesTheSameMotion) {
  std::vector<std::pair<Skeleton, Clip>> originals;
  {
    testing::GaitSpec spec;
    spec.turn_rate = 0.05;
    spec.seconds = 5.0;
    testing::SyntheticGait gait = testing::MakeGait(spec);
    originals.emplace_back(gait.skeleton, gait.clip);
  }
  if (auto dir = testing::BandaiDir()) {
    BvhReader reader;
    auto motion = reader.ReadFile((*dir / "dataset-1_walk_normal_001.bvh").string());
    ASSERT_TRUE(motion.ok()) << motion.status().ToString();
    originals.emplace_back(motion->skeleton, motion->clip);
  } else {
    std::printf("Bandai part skipped: %s\n", testing::MocapSkipMessage().c_str());
  }
  for (const auto& [skeleton, clip] : originals) {
    for (const double angle : {kPi, 0.7}) {
      SCOPED_TRACE(clip.name + " turned " + std::to_string(angle) + " rad");
      const testing::ClipVariant turned =
          testing::RotatedAboutVertical(skeleton, clip, angle, glm::vec3(3.0f, 0.0f, -2.0f));
      const auto a = Prepare(skeleton, clip);
      const auto b = Prepare(turned.skeleton, turned.clip);
      ASSERT_NE(a, nullptr);
      ASSERT_NE(b, nullptr);
      StepRequest request;
      request.distance = 12.0;
      auto ra = FitSteps(a->cycle, request);
      auto rb = FitSteps(b->cycle, request);
      ASSERT_TRUE(ra.ok() && rb.ok());
      EXPECT_EQ(ra->steps, rb->steps);
      EXPECT_NEAR(ra->travel_scale, rb->travel_scale, 1e-4);
      EXPECT_NEAR(ra->removed_turn, rb->removed_turn, 1e-4);
      ExpectStraightWholeSteps(*b, *rb, 12.0, "turned");
      EXPECT_LE(RigidDifference(*a, *ra, *b, *rb), 0.01);
    }
  }
}

}  // namespace
}  // namespace motionkb
