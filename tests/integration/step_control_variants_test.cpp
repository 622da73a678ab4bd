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
#include "query/motion_quality.h"
#include "query/start_stop.h"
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

// Starting from standing and stopping to standing (query/start_stop.h), judged from the frames
// as a viewer would: at rest at both ends with both feet down, no joint stepping more per frame
// than in the source take + 5 deg, no pelvis jump or jerk, no more skate than the even-paced
// fit, the distance and the step count exact.
struct StartStopSeen {
  double start_speed = 0.0, end_speed = 0.0;  // m/s: pelvis floor speed, mean over 0.5 s
  double travelled = 0.0;                     // m, pelvis floor, first to last frame
  double step_excess = 0.0;                   // rad: the worst joint's step over the source's
  std::string worst_joint;
  double pelvis_step = 0.0;   // m, the largest pelvis floor move between two frames
  double pelvis_jerk = 0.0;   // m/s, the largest change of pelvis floor velocity in a frame
  double foot_rise = 0.0;     // m: at the two rests, each foot's lower point (ankle or toe)
                              // above its lowest over the clip, the larger
  double skate_max_cm = 0.0;  // worst contact
  int steps = 0;              // counted by the analysis of the frames
  ClipAnalysis analysis;
};

// The largest change of the pelvis's floor velocity between two frames, m/s.
double PelvisJerk(const Take& t, const Clip& clip) {
  const int joints = clip.joint_count, n = clip.frame_count();
  std::vector<JointTransform> world(static_cast<size_t>(n) * joints);
  EXPECT_TRUE(ComputeWorldPoses(t.skeleton, clip, world).ok());
  auto floor = [&](int f) {
    const glm::vec3 p = world[static_cast<size_t>(f) * joints + t.feet.pelvis].position;
    return glm::dvec2(p.x, p.z);
  };
  double jerk = 0.0;
  for (int f = 2; f < n; ++f) {
    jerk = std::max(jerk, glm::length(floor(f) - 2.0 * floor(f - 1) + floor(f - 2)) * clip.fps);
  }
  return jerk;
}

StartStopSeen LookAtStartStop(const Take& t, const StartStopResult& r) {
  StartStopSeen seen;
  const Clip& clip = r.clip;
  const int joints = clip.joint_count, n = clip.frame_count();
  const double fps = clip.fps;
  std::vector<JointTransform> world(static_cast<size_t>(n) * joints);
  EXPECT_TRUE(ComputeWorldPoses(t.skeleton, clip, world).ok());
  auto at = [&](int f, int joint) {
    return world[static_cast<size_t>(f) * joints + joint].position;
  };
  auto floor = [&](int f) {
    const glm::vec3 p = at(f, t.feet.pelvis);
    return glm::dvec2(p.x, p.z);
  };
  const int window = static_cast<int>(std::lround(0.5 * fps));
  auto mean_speed = [&](int a) {
    double sum = 0.0;
    for (int f = a + 1; f <= a + window; ++f) sum += glm::length(floor(f) - floor(f - 1));
    return sum * fps / window;
  };
  seen.start_speed = mean_speed(0);
  seen.end_speed = mean_speed(n - 1 - window);
  seen.travelled = glm::length(floor(n - 1) - floor(0));
  for (int f = 1; f < n; ++f) {
    seen.pelvis_step = std::max(seen.pelvis_step, glm::length(floor(f) - floor(f - 1)));
  }
  seen.pelvis_jerk = PelvisJerk(t, clip);
  // A foot is down when its heel (the ankle) or its ball (the toe) is at its lowest.
  const int points[4] = {t.feet.left.foot, t.feet.left.toe, t.feet.right.foot, t.feet.right.toe};
  float lowest[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  for (int f = 0; f < n; ++f) {
    for (int k = 0; k < 4; ++k) lowest[k] = std::min(lowest[k], at(f, points[k]).y);
  }
  for (const int f : {0, n - 1}) {
    for (int k = 0; k < 4; k += 2) {
      const float rise =
          std::min(at(f, points[k]).y - lowest[k], at(f, points[k + 1]).y - lowest[k + 1]);
      seen.foot_rise = std::max(seen.foot_rise, static_cast<double>(rise));
    }
  }
  // Joint steps against the source take's own (its whole clip), at the result's rate, or the
  // even-paced fit's where its planting already steps more (the synthetic walks' knees are
  // straight in the take and bent by IK in the fit).
  auto out = MeasureBodyMotion(t.skeleton, clip, t.feet);
  auto source = MeasureBodyMotion(t.skeleton, t.clip, t.feet);
  const std::vector<double> fit_steps = MaxJointSteps(r.walk.clip);
  EXPECT_TRUE(out.ok() && source.ok());
  if (out.ok() && source.ok()) {
    seen.step_excess = -1e9;
    for (int j = 0; j < joints; ++j) {
      const double excess =
          out->joint_steps[j] - std::max(source->joint_steps[j] * t.clip.fps / fps, fit_steps[j]);
      if (excess > seen.step_excess) {
        seen.step_excess = excess;
        seen.worst_joint = t.skeleton.joints[j].name;
      }
    }
  }
  EXPECT_TRUE(AnalyzeClip(t.skeleton, clip, t.feet, {}, &seen.analysis).ok());
  seen.steps = seen.analysis.step_count;
  auto skate = MeasureFootSkate(t.skeleton, clip, t.feet, seen.analysis);
  EXPECT_TRUE(skate.ok());
  if (skate.ok()) seen.skate_max_cm = skate->max_cm;
  return seen;
}

// The worst skate of the even-paced fit's contacts, for comparison.
double FitSkateMaxCm(const Take& t, const StepResult& fit) {
  ClipAnalysis a;
  EXPECT_TRUE(AnalyzeClip(t.skeleton, fit.clip, t.feet, {}, &a).ok());
  auto skate = MeasureFootSkate(t.skeleton, fit.clip, t.feet, a);
  EXPECT_TRUE(skate.ok());
  return skate.ok() ? skate->max_cm : 0.0;
}

void ExpectStandingToStanding(const Take& t, const StartStopResult& r, double distance,
                              const std::string& label) {
  SCOPED_TRACE(label);
  const StartStopSeen seen = LookAtStartStop(t, r);
  const double fit_jerk = PelvisJerk(t, r.walk.clip);
  std::printf(
      "%s: %d steps over %.3f m (asked %.2f), %d frames; speed first/last 0.5 s %.3f/%.3f m/s, "
      "peak %.2f; worst joint %s %+.1f deg over the source's; pelvis step %.3f m, velocity "
      "change %.3f m/s per frame (the even fit %.3f); feet at rest %.3f m above their lowest; "
      "skate max %.2f cm (the even fit %.2f)\n",
      label.c_str(), seen.steps, seen.travelled, distance, r.clip.frame_count(), seen.start_speed,
      seen.end_speed, r.peak_speed, seen.worst_joint.c_str(), seen.step_excess * 180.0 / kPi,
      seen.pelvis_step, seen.pelvis_jerk, fit_jerk, seen.foot_rise, seen.skate_max_cm,
      FitSkateMaxCm(t, r.walk));
  EXPECT_LT(seen.start_speed, 0.1);
  EXPECT_LT(seen.end_speed, 0.1);
  EXPECT_NEAR(r.start_speed, seen.start_speed, 1e-3);
  EXPECT_NEAR(r.end_speed, seen.end_speed, 1e-3);
  EXPECT_NEAR(seen.travelled, distance, 0.1);
  EXPECT_NEAR(r.travelled, seen.travelled, 1e-4);
  EXPECT_EQ(seen.steps, r.walk.steps) << ContactsText(seen.analysis);
  EXPECT_LE(seen.step_excess, 5.0 * kPi / 180.0) << "joint " << seen.worst_joint;
  // No pop: the pelvis never moves more in a frame than an eighth of a step, and its velocity
  // changes per frame no more than in the even-paced walk (its own sway; a pop of 1 cm in one
  // frame at 30 fps would add 0.3 m/s).
  EXPECT_LE(seen.pelvis_step, r.walk.step / 8.0) << "pelvis jump";
  EXPECT_LE(seen.pelvis_jerk, fit_jerk + 0.02) << "pelvis velocity jump";
  EXPECT_GE(MinConsecutiveDot(r.clip), 0.0f);
  // Feet down at both rests, planted throughout: no contact skates more than the fit's worst.
  EXPECT_LE(seen.foot_rise, 0.04);  // a Bandai trailing foot stands on its ball, 3.5 cm up
  EXPECT_LE(seen.skate_max_cm, FitSkateMaxCm(t, r.walk) + 1.0);
}

TEST(StartStop, SyntheticWalkStartsAndStopsStanding) {
  const auto t = Synthetic(0.05);
  ASSERT_NE(t, nullptr);
  for (const double distance : {3.0, 8.0}) {
    {
      StartStopJob job;
      job.cycle = &t->cycle;
      job.steps.distance = distance;
      auto r = job.Run();
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      // The rests hold the fit's end poses; the walk between them is warped, not changed.
      EXPECT_EQ(r->rest_frames_before, std::lround(0.5 * t->clip.fps));
      EXPECT_EQ(r->rest_frames_after, std::lround(0.5 * t->clip.fps));
      EXPECT_NEAR(r->cruise_rate, 1.0, 0.02);
      EXPECT_GT(r->peak_speed, 0.8 * r->walk.stride / r->walk.info.cycle_duration);
      ExpectStandingToStanding(*t, *r, distance, "synthetic walk over " + std::to_string(distance));
    }
  }
}

TEST(StartStop, OneEndAtRestKeepsTheOtherAsTheFitHasIt) {
  const auto t = Synthetic(0.0);
  ASSERT_NE(t, nullptr);
  StartStopJob job;
  job.cycle = &t->cycle;
  job.steps.distance = 5.0;
  job.to_standing = false;
  job.rest_after = 0.0;
  auto r = job.Run();
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const StartStopSeen seen = LookAtStartStop(*t, *r);
  EXPECT_LT(seen.start_speed, 0.1);
  EXPECT_GT(seen.end_speed, 0.5) << "arrives walking";
  EXPECT_EQ(r->stop_seconds, 0.0);
  EXPECT_NEAR(seen.travelled, 5.0, 0.1);
}

TEST(StartStop, RotatedTakeAndBandaiWalksStartAndStopStanding) {
  std::vector<std::unique_ptr<Take>> takes;
  std::vector<std::string> labels;
  {
    testing::GaitSpec spec;
    spec.seconds = 5.0;
    testing::SyntheticGait gait = testing::MakeGait(spec);
    const testing::ClipVariant turned =
        testing::RotatedAboutVertical(gait.skeleton, gait.clip, 2.1, glm::vec3(-4.0f, 0.0f, 1.5f));
    takes.push_back(Prepare(turned.skeleton, turned.clip));
    labels.push_back("synthetic turned 2.1 rad");
    const testing::ClipVariant rooted = testing::WithStaticRoot(gait.skeleton, gait.clip);
    takes.push_back(Prepare(rooted.skeleton, rooted.clip));
    labels.push_back("synthetic with a static root");
  }
  if (auto dir = testing::BandaiDir()) {
    for (const char* stem : {"dataset-1_walk_normal_001", "dataset-1_walk_tired_001"}) {
      takes.push_back(Bandai(*dir, stem));
      labels.push_back(stem);
    }
  } else {
    std::printf("Bandai part skipped: %s\n", testing::MocapSkipMessage().c_str());
  }
  for (size_t i = 0; i < takes.size(); ++i) {
    ASSERT_NE(takes[i], nullptr) << labels[i];
    StartStopJob job;
    job.cycle = &takes[i]->cycle;
    job.steps.distance = 6.0;
    auto r = job.Run();
    ASSERT_TRUE(r.ok()) << labels[i] << ": " << r.status().ToString();
    ExpectStandingToStanding(*takes[i], *r, 6.0, labels[i]);
  }
}

TEST(StartStop, RefusesWhatCannotStartOrStop) {
  const auto t = Synthetic(0.0);
  ASSERT_NE(t, nullptr);
  StartStopJob job;
  job.cycle = &t->cycle;
  job.steps.distance = 1.4;
  job.steps.steps = 1;
  job.steps.min_step = 0.5;
  job.steps.max_step = 2.0;
  auto one = job.Run();
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(one.status().message().find("1 step is too few to start from standing and stop"),
            std::string::npos)
      << one.status().message();
  // Chosen by the fit: 0.7 m is one of the cycle's steps.
  job.steps.steps = 0;
  job.steps.distance = 0.7;
  auto chosen = job.Run();
  ASSERT_FALSE(chosen.ok());
  EXPECT_NE(chosen.status().message().find("0.70 m is 1 step, too few"), std::string::npos)
      << chosen.status().message();
  job.steps.distance = 3.0;
  job.rest_before = -1.0;
  EXPECT_FALSE(job.Validate().ok());
  job.rest_before = 0.5;
  job.from_standing = job.to_standing = false;
  EXPECT_FALSE(job.Validate().ok());
  StartStopJob none;
  EXPECT_FALSE(none.Validate().ok());
  // A run has no double-support pose to stand in.
  testing::GaitSpec spec;
  spec.run = true;
  spec.speed = 3.2;
  spec.cadence = 165.0;
  spec.seconds = 4.0;
  testing::SyntheticGait gait = testing::MakeGait(spec);
  const auto run = Prepare(std::move(gait.skeleton), std::move(gait.clip));
  ASSERT_NE(run, nullptr);
  StartStopJob from_run;
  from_run.cycle = &run->cycle;
  from_run.steps.distance = 6.0;
  auto refused = from_run.Run();
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("no double-support pose"), std::string::npos)
      << refused.status().message();
}

}  // namespace
}  // namespace motionkb
