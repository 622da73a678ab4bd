// The sample library (data/*.json, authored by data/authoring/make_samples.py): every clip
// reads through the JSON reader, bakes through the B-spline bake and is what it says it is
// by the gait analysis (docs/analysis.md): a human walk and a faster run with flight, a still
// idle, a left turn on the spot, a jump, a right-handed wave; inside the skeleton's joint
// limits, feet planted without skating, loops that close. And `motionkb import` builds the
// library from the files the way `./run demo` does.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "db/clip_index.h"
#include "importers/json_clip.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/joint_limits.h"
#include "motion/keyframe_clip.h"
#include "query/foot_planting.h"
#include "query/motion_quality.h"
#include "query/scene_timing.h"
#include "query/synthesis.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = std::numbers::pi / 180.0;

fs::path DataDir() { return testing::SourceDir() / "data"; }

// One sample document, read, baked and analysed.
struct Sample {
  std::string file;
  Skeleton skeleton;
  KeyframeClip keys;
  Clip clip;
  SkeletonFeet feet;
  ClipAnalysis analysis;
  std::vector<JointTransform> world;  // [frame * joints + joint]

  const JointTransform& At(int frame, int joint) const {
    return world[static_cast<size_t>(frame) * skeleton.joints.size() + joint];
  }
  int Joint(const std::string& name) const { return skeleton.FindJoint(name); }
};

// The clip documents in data/ (skeleton documents are not clips).
std::vector<fs::path> ClipFiles() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(DataDir())) {
    const fs::path& p = entry.path();
    if (p.extension() != ".json" || p.filename().string().ends_with(".skeleton.json")) continue;
    files.push_back(p);
  }
  std::sort(files.begin(), files.end());
  return files;
}

Result<Sample> LoadSample(const fs::path& path) {
  const fs::path dir = path.parent_path();
  auto document = ReadJsonClipFile(path.string(), [&](const std::string& reference) {
    return ReadJsonSkeletonFile((dir / reference).string());
  });
  if (!document.ok()) return document.status();
  if (!document->keys) return Status::InvalidArgument(path.string() + ": not a keyframe clip");
  Sample s;
  s.file = path.filename().string();
  s.skeleton = document->skeleton;
  s.keys = *document->keys;
  auto baked = BakeKeyframeClip(s.keys, s.skeleton);
  if (!baked.ok()) return baked.status();
  s.clip = std::move(baked).value();
  s.feet = DetectFeet(s.skeleton);
  Status analysed = AnalyzeClip(s.skeleton, s.clip, s.feet, AnalysisOptions{}, &s.analysis);
  if (!analysed.ok()) return analysed;
  s.world.resize(static_cast<size_t>(s.clip.frame_count()) * s.skeleton.joints.size());
  Status posed = ComputeWorldPoses(s.skeleton, s.clip, s.world);
  if (!posed.ok()) return posed;
  return s;
}

// Every sample, loaded once for the whole suite.
class SampleLibraryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    samples_ = new std::map<std::string, Sample>;
    errors_ = new std::vector<std::string>;
    for (const fs::path& file : ClipFiles()) {
      auto sample = LoadSample(file);
      if (!sample.ok()) {
        errors_->push_back(sample.status().message());
        continue;
      }
      std::string name = sample->clip.name;
      samples_->emplace(std::move(name), std::move(sample).value());
    }
  }
  static void TearDownTestSuite() {
    delete samples_;
    delete errors_;
    samples_ = nullptr;
    errors_ = nullptr;
  }

  // The named sample; fails the test when it is missing.
  static const Sample* Get(const std::string& name) {
    auto it = samples_->find(name);
    if (it == samples_->end()) {
      ADD_FAILURE() << "no sample clip named '" << name << "' in " << DataDir();
      return nullptr;
    }
    return &it->second;
  }

  static std::map<std::string, Sample>* samples_;
  static std::vector<std::string>* errors_;
};

std::map<std::string, Sample>* SampleLibraryTest::samples_ = nullptr;
std::vector<std::string>* SampleLibraryTest::errors_ = nullptr;

// Horizontal distance between two points, metres.
float Horizontal(const glm::vec3& a, const glm::vec3& b) {
  return std::hypot(a.x - b.x, a.z - b.z);
}

// Foot skate of one contact: the horizontal travel, summed frame to frame, of the foot's
// pivot (the slower of ankle and toe between two frames: the ankle while the heel is down,
// the ball while the heel rolls up). Metres.
float ContactSkate(const Sample& s, const FootContact& contact) {
  const LegJoints& leg = contact.foot == Side::kLeft ? s.feet.left : s.feet.right;
  float travel = 0.0f;
  for (int f = contact.first + 1; f <= contact.last; ++f) {
    const float ankle = Horizontal(s.At(f, leg.foot).position, s.At(f - 1, leg.foot).position);
    const float toe = Horizontal(s.At(f, leg.toe).position, s.At(f - 1, leg.toe).position);
    travel += std::min(ankle, toe);
  }
  return travel;
}

TEST_F(SampleLibraryTest, EveryDocumentReadsAndBakes) {
  for (const std::string& error : *errors_) ADD_FAILURE() << error;
  EXPECT_GE(samples_->size(), 8u) << "data/ holds the eight sample motions";
  for (const auto& [name, s] : *samples_) {
    SCOPED_TRACE(s.file);
    EXPECT_EQ(s.file, name + ".json") << "a sample's file is named after its clip";
    EXPECT_TRUE(s.clip.group.starts_with("samples/")) << s.clip.group;
    EXPECT_EQ(s.skeleton.joint_count(), 22);
    EXPECT_EQ(s.clip.fps, 30.0);
    EXPECT_EQ(s.clip.frame_count(), s.keys.frame_count());
    EXPECT_TRUE(s.feet.found()) << s.feet.note;
    EXPECT_EQ(s.skeleton.joints[s.feet.left.foot].name, "LeftFoot");
    EXPECT_EQ(s.skeleton.joints[s.feet.right.toe].name, "RightToeBase");
    EXPECT_EQ(s.skeleton.joints[s.feet.pelvis].name, "Hips");
    // Sparse keys, not dense frames: at most about 20 keys per second on any track.
    for (size_t j = 0; j < s.keys.rotation_keys.size(); ++j) {
      EXPECT_LE(s.keys.rotation_keys[j].size(), s.keys.duration * 20.0 + 2.0)
          << s.skeleton.joints[j].name;
    }
    EXPECT_FALSE(s.clip.description.empty());
    const ClipAnalysis& a = s.analysis;
    std::printf(
        "[ facts    ] %-16s %-10s %5.2f m/s  cadence %5.1f  stride %.2f m  turn %6.1f deg  "
        "flight %.2f s  %d steps  %zu cycles  %zu keys\n",
        name.c_str(), GaitClassName(a.gait), a.facts.speed, a.facts.cadence, a.facts.stride,
        a.turn_angle / kDeg, a.max_flight_seconds, a.step_count, a.cycles.size(),
        s.keys.root_keys.size());
  }
}

TEST_F(SampleLibraryTest, SkeletonHasHumanProportionsAndLimits) {
  auto skeleton = ReadJsonSkeletonFile((DataDir() / "humanoid.skeleton.json").string());
  ASSERT_TRUE(skeleton.ok()) << skeleton.status().message();
  ASSERT_TRUE(skeleton->Validate().ok());
  // Rest pose heights from the offsets (the rest pose has identity rotations).
  std::vector<glm::vec3> rest(skeleton->joints.size());
  for (size_t j = 0; j < rest.size(); ++j) {
    const Joint& joint = skeleton->joints[j];
    rest[j] = joint.parent < 0 ? joint.offset : rest[joint.parent] + joint.offset;
  }
  const int head = skeleton->FindJoint("Head");
  float top = 0.0f;
  for (const EndSite& site : skeleton->end_sites) {
    if (site.parent == head) top = rest[head].y + site.offset.y;
  }
  EXPECT_NEAR(top, 1.75f, 0.05f) << "standing height";
  EXPECT_NEAR(rest[0].y, 0.95f, 0.03f) << "hips";
  const glm::vec3 hip = rest[skeleton->FindJoint("LeftUpLeg")];
  const glm::vec3 ankle = rest[skeleton->FindJoint("LeftFoot")];
  EXPECT_NEAR(hip.y - ankle.y, 0.88f, 0.03f) << "leg length, hip to ankle";
  EXPECT_GT(rest[skeleton->FindJoint("LeftHand")].x, 0.5f) << "left is +X";
  EXPECT_GT(rest[skeleton->FindJoint("LeftToeBase")].z, ankle.z) << "the feet point +Z";
  for (const Joint& joint : skeleton->joints) {
    EXPECT_EQ(joint.limits.has_value(), joint.parent >= 0) << joint.name;
  }
  // A knee and an elbow bend one way only.
  const JointLimits knee = *skeleton->joints[skeleton->FindJoint("LeftLeg")].limits;
  EXPECT_EQ(EulerAxis(knee.order, 0), 0);
  EXPECT_GE(knee.min.x, -10.0f * kDeg);
  EXPECT_GE(knee.max.x, 120.0f * kDeg);
  const JointLimits elbow = *skeleton->joints[skeleton->FindJoint("RightForeArm")].limits;
  EXPECT_EQ(EulerAxis(elbow.order, 0), 1);
  EXPECT_GE(elbow.min.x, -10.0f * kDeg);
  EXPECT_GE(elbow.max.x, 120.0f * kDeg);
}

TEST_F(SampleLibraryTest, WalkIsAHumanWalk) {
  const Sample* walk = Get("walk_neutral");
  ASSERT_NE(walk, nullptr);
  const ClipAnalysis& a = walk->analysis;
  EXPECT_EQ(a.gait, GaitClass::kWalk) << ContactsText(a);
  EXPECT_GE(a.facts.speed, 1.0f);
  EXPECT_LE(a.facts.speed, 1.6f);
  EXPECT_GE(a.facts.cadence, 90.0f);
  EXPECT_LE(a.facts.cadence, 125.0f);
  EXPECT_GE(a.step_count, 3);
  ASSERT_FALSE(a.cycles.empty()) << ContactsText(a);
  for (const GaitCycle& cycle : a.cycles) EXPECT_EQ(cycle.gait, GaitClass::kWalk);
  EXPECT_NEAR(a.facts.travel_direction, 0.0f, 10.0f * kDeg) << "walks forward";
  EXPECT_NEAR(a.facts.turn_rate, 0.0f, 5.0f * kDeg) << "walks straight";
  EXPECT_GT(a.facts.vertical_range, 0.02f) << "the pelvis rises and falls";
  EXPECT_LT(a.facts.vertical_range, 0.08f);
}

// The curving walks (issue 12: the library's turning cycles, both ways): the neutral walk bent
// onto a 4 m circle, so 1.30 m/s turns 1.30 / 4 rad/s (18.6 deg/s), left and right.
TEST_F(SampleLibraryTest, TheCurvingWalksTurnLeftAndRightAtTheirCircle) {
  for (const auto& [name, sign] :
       {std::pair{"walk_curve_left", 1.0f}, {"walk_curve_right", -1.0f}}) {
    SCOPED_TRACE(name);
    const Sample* walk = Get(name);
    ASSERT_NE(walk, nullptr);
    const ClipAnalysis& a = walk->analysis;
    EXPECT_EQ(a.gait, GaitClass::kWalk) << ContactsText(a);
    EXPECT_NEAR(a.facts.speed, 1.30f, 0.05f);
    EXPECT_NEAR(a.facts.turn_rate, sign * 1.30f / 4.0f, 1.0f * kDeg);
    EXPECT_NEAR(a.facts.travel_direction, 0.0f, 10.0f * kDeg) << "walks forward";
    ASSERT_GE(a.cycles.size(), 2u) << ContactsText(a);
    for (const GaitCycle& cycle : a.cycles) {
      EXPECT_EQ(cycle.gait, GaitClass::kWalk);
      EXPECT_NEAR(cycle.facts.turn_rate, sign * 1.30f / 4.0f, 2.0f * kDeg);
    }
    EXPECT_FALSE(walk->keys.loop) << "it ends turned";
  }
}

TEST_F(SampleLibraryTest, RunIsARunWithFlightFasterThanTheWalk) {
  const Sample* run = Get("run_neutral");
  const Sample* walk = Get("walk_neutral");
  ASSERT_NE(run, nullptr);
  ASSERT_NE(walk, nullptr);
  const ClipAnalysis& a = run->analysis;
  EXPECT_EQ(a.gait, GaitClass::kRun) << ContactsText(a);
  EXPECT_GT(a.facts.speed, walk->analysis.facts.speed * 1.5f);
  EXPECT_GE(a.facts.speed, 2.5f);
  EXPECT_LE(a.facts.speed, 3.5f);
  EXPECT_GE(a.facts.cadence, 150.0f);
  EXPECT_LE(a.facts.cadence, 180.0f);
  EXPECT_GE(a.max_flight_seconds, 0.05f) << "both feet off the ground between steps";
  EXPECT_LT(a.max_flight_seconds, 0.25f) << "a running stride, not a jump";
  ASSERT_FALSE(a.cycles.empty()) << ContactsText(a);
  for (const GaitCycle& cycle : a.cycles) EXPECT_EQ(cycle.gait, GaitClass::kRun);
  EXPECT_NEAR(a.facts.travel_direction, 0.0f, 10.0f * kDeg);
}

TEST_F(SampleLibraryTest, IdleStandsStillButBreathes) {
  const Sample* idle = Get("idle_breathing");
  ASSERT_NE(idle, nullptr);
  const ClipAnalysis& a = idle->analysis;
  EXPECT_EQ(a.gait, GaitClass::kStationary) << ContactsText(a);
  EXPECT_EQ(a.step_count, 0);
  EXPECT_LT(a.facts.speed, 0.05f);
  EXPECT_LT(a.facts.vertical_range, 0.02f);
  // Small motion, not a frozen pose: the pelvis sways and the chest turns.
  float sway = 0.0f;
  double chest = 0.0;
  const int spine2 = idle->Joint("Spine2");
  for (int f = 1; f < idle->clip.frame_count(); ++f) {
    sway = std::max(sway, Horizontal(idle->clip.root_positions[f], idle->clip.root_positions[0]));
    const glm::quat q0 = idle->At(0, spine2).rotation;
    const glm::quat q = idle->At(f, spine2).rotation;
    chest = std::max(chest, 2.0 * std::acos(std::min(1.0, std::abs(double(glm::dot(q0, q))))));
  }
  EXPECT_GT(sway, 0.01f);
  EXPECT_LT(sway, 0.08f);
  EXPECT_GT(chest, 1.0 * kDeg);
  EXPECT_LT(chest, 10.0 * kDeg);
}

TEST_F(SampleLibraryTest, TurnTurnsLeftOnTheSpot) {
  const Sample* turn = Get("turn_left_90");
  ASSERT_NE(turn, nullptr);
  ASSERT_TRUE(turn->clip.tags.contains("turn_deg"));
  const float authored = std::stof(turn->clip.tags.at("turn_deg")) * static_cast<float>(kDeg);
  const ClipAnalysis& a = turn->analysis;
  EXPECT_GT(a.turn_angle, 0.0f) << "positive = left";
  EXPECT_NEAR(a.turn_angle, authored, 10.0f * kDeg);
  EXPECT_GT(a.facts.turn_rate, 0.0f);
  const float travel =
      Horizontal(turn->clip.root_positions.back(), turn->clip.root_positions.front());
  EXPECT_LT(travel, 0.15f) << "on the spot";
  // The feet step: each foot is lifted at least once, so it has more than one contact.
  int left = 0, right = 0;
  for (const FootContact& c : a.contacts) (c.foot == Side::kLeft ? left : right)++;
  EXPECT_GE(left, 2) << ContactsText(a);
  EXPECT_GE(right, 2) << ContactsText(a);
}

TEST_F(SampleLibraryTest, JumpIsAJump) {
  const Sample* jump = Get("jump_vertical");
  ASSERT_NE(jump, nullptr);
  const ClipAnalysis& a = jump->analysis;
  const AnalysisOptions options;
  EXPECT_EQ(a.gait, GaitClass::kJump) << ContactsText(a);
  EXPECT_GE(a.max_flight_seconds, options.min_jump_seconds);
  float lowest = 1e9f, highest = -1e9f;
  for (const glm::vec3& p : jump->clip.root_positions) {
    lowest = std::min(lowest, p.y);
    highest = std::max(highest, p.y);
  }
  const float start = jump->clip.root_positions.front().y;
  EXPECT_GT(highest - start, options.min_jump_rise * a.leg_length) << "the pelvis rises";
  EXPECT_GT(start - lowest, 0.1f) << "a countermovement crouch";
  EXPECT_LT(Horizontal(jump->clip.root_positions.back(), jump->clip.root_positions.front()), 0.1f)
      << "a vertical jump lands where it took off";
}

TEST_F(SampleLibraryTest, WaveRaisesTheRightHandAboveTheShoulder) {
  const Sample* wave = Get("wave_right");
  ASSERT_NE(wave, nullptr);
  EXPECT_EQ(wave->analysis.gait, GaitClass::kStationary) << ContactsText(wave->analysis);
  EXPECT_LT(wave->analysis.facts.speed, 0.05f);
  const int hand = wave->Joint("RightHand"), shoulder = wave->Joint("RightArm");
  const int left_hand = wave->Joint("LeftHand"), left_shoulder = wave->Joint("LeftArm");
  const int frames = wave->clip.frame_count();
  int raised = 0;
  float min_x = 1e9f, max_x = -1e9f;
  for (int f = 0; f < frames; ++f) {
    EXPECT_LT(wave->At(f, left_hand).position.y, wave->At(f, left_shoulder).position.y);
    if (wave->At(f, hand).position.y <= wave->At(f, shoulder).position.y + 0.1f) continue;
    ++raised;
    // Side to side, relative to the shoulder (the character's X is the world's here).
    const float x = wave->At(f, hand).position.x - wave->At(f, shoulder).position.x;
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
  }
  EXPECT_GT(raised, frames / 3) << "the hand is 10 cm above the shoulder for a third of it";
  EXPECT_LT(raised, frames) << "and starts and ends lowered";
  EXPECT_GT(max_x - min_x, 0.1f) << "the raised hand waves side to side";
  EXPECT_LT(wave->At(0, hand).position.y, wave->At(0, shoulder).position.y);
}

TEST_F(SampleLibraryTest, EveryClipStaysInsideItsJointLimits) {
  for (const auto& [name, s] : *samples_) {
    const LimitReport report = CheckJointLimits(s.skeleton, s.clip);
    EXPECT_TRUE(report.ok()) << name << ": " << report.violations << " violations, first "
                             << (report.listed.empty()
                                     ? std::string("-")
                                     : DescribeViolation(s.skeleton, report.listed.front()));
  }
}

TEST_F(SampleLibraryTest, ALimitBrokenOnPurposeIsCaughtNamingTheJoint) {
  const Sample* walk = Get("walk_neutral");
  ASSERT_NE(walk, nullptr);
  KeyframeClip keys = walk->keys;
  const int knee = walk->Joint("LeftLeg");
  ASSERT_FALSE(keys.rotation_keys[knee].empty());
  // Bend the knee the wrong way (hyperextension) at one key.
  keys.rotation_keys[knee][3].rotation = QuatFromEuler(EulerOrder::kXYZ, {-30.0f * kDeg, 0, 0});
  auto baked = BakeKeyframeClip(keys, walk->skeleton);
  ASSERT_TRUE(baked.ok()) << baked.status().message();
  const LimitReport report = CheckJointLimits(walk->skeleton, *baked);
  ASSERT_FALSE(report.ok());
  ASSERT_FALSE(report.listed.empty());
  EXPECT_EQ(report.listed.front().joint, knee);
  EXPECT_NE(DescribeViolation(walk->skeleton, report.listed.front()).find("LeftLeg"),
            std::string::npos);
}

TEST_F(SampleLibraryTest, PlantedFeetDoNotSkate) {
  for (const auto& [name, s] : *samples_) {
    SCOPED_TRACE(name);
    float total = 0.0f, worst = 0.0f;
    int contacts = 0;
    for (const FootContact& c : s.analysis.contacts) {
      const float skate = ContactSkate(s, c);
      total += skate;
      worst = std::max(worst, skate);
      ++contacts;
    }
    ASSERT_GT(contacts, 0) << "every sample has its feet on the ground somewhere";
    const float mean = total / static_cast<float>(contacts);
    EXPECT_LT(mean, 0.02f) << "mean skate " << mean * 100.0f << " cm per contact";
    EXPECT_LT(worst, 0.04f) << "worst skate " << worst * 100.0f << " cm";
    std::printf("[ skate    ] %-16s %2d contacts: mean %.2f cm, max %.2f cm per contact\n",
                name.c_str(), contacts, mean * 100.0f, worst * 100.0f);
  }
}

TEST_F(SampleLibraryTest, SkateMeasureSeesASlidingFoot) {
  // The same walk with the pelvis running 20% ahead of its feet: planted feet slide.
  const Sample* walk = Get("walk_neutral");
  ASSERT_NE(walk, nullptr);
  KeyframeClip keys = walk->keys;
  for (PositionKey& key : keys.root_keys) key.position.z *= 1.2f;
  auto baked = BakeKeyframeClip(keys, walk->skeleton);
  ASSERT_TRUE(baked.ok()) << baked.status().message();
  Sample sliding = *walk;
  sliding.clip = std::move(baked).value();
  ASSERT_TRUE(ComputeWorldPoses(sliding.skeleton, sliding.clip, sliding.world).ok());
  ASSERT_TRUE(
      AnalyzeClip(sliding.skeleton, sliding.clip, sliding.feet, {}, &sliding.analysis).ok());
  float worst = 0.0f;
  for (const FootContact& c : sliding.analysis.contacts) {
    worst = std::max(worst, ContactSkate(sliding, c));
  }
  EXPECT_GT(worst, 0.04f);
}

TEST_F(SampleLibraryTest, LoopsCloseAndAdvanceWholeStrides) {
  int loops = 0;
  for (const auto& [name, s] : *samples_) {
    if (!s.keys.loop) continue;
    SCOPED_TRACE(name);
    ++loops;
    const int last = s.clip.frame_count() - 1;
    EXPECT_NEAR(s.clip.duration_seconds(), s.keys.duration, 1e-9)
        << "the last frame falls on the loop's end";
    const int joints = s.clip.joint_count;
    for (int j = 0; j < joints; ++j) {
      const glm::quat a = s.clip.rotations[j];
      const glm::quat b = s.clip.rotations[static_cast<size_t>(last) * joints + j];
      EXPECT_GT(std::abs(glm::dot(a, b)), std::cos(0.5 * 0.5 * kDeg))
          << s.skeleton.joints[j].name << ": first and last frame differ";
    }
    const glm::vec3 first = s.clip.root_positions.front();
    const glm::vec3 end = s.clip.root_positions.back();
    EXPECT_NEAR(end.y, first.y, 1e-3f);
    const float advance = Horizontal(end, first);
    if (!s.clip.tags.contains("cycles")) {
      EXPECT_LT(advance, 0.01f) << "a loop in place ends where it starts";
      continue;
    }
    // A gait loop advances by whole strides: its cycles times the measured stride.
    const int cycles = std::stoi(s.clip.tags.at("cycles"));
    EXPECT_NEAR(advance, cycles * s.analysis.facts.stride, 0.03f * advance)
        << "stride " << s.analysis.facts.stride;
    EXPECT_NEAR(advance / s.clip.duration_seconds(), s.analysis.facts.speed,
                0.03f * s.analysis.facts.speed);
  }
  EXPECT_GE(loops, 3) << "walk, run and idle loop";
}

// Synthesis from the sample gaits (what `motionkb synth` does on the demo library): no contact
// of 4 s synthesised at the source cycle's speed skates more than the source's worst contact
// plus 1 cm, nor the mean more than the source's mean plus 1 cm. The authored walk rolls from
// heel to toe, so this needs the planted point to move from the ankle to the toe.
TEST_F(SampleLibraryTest, SynthesisSkatesNoMoreThanItsSourcePlusOneCentimetre) {
  for (const char* name : {"walk_neutral", "run_neutral"}) {
    SCOPED_TRACE(name);
    const Sample* s = Get(name);
    ASSERT_NE(s, nullptr);
    ASSERT_FALSE(s->analysis.cycles.empty());
    const int cycle = static_cast<int>(s->analysis.cycles.size()) / 2;
    auto prepared = PrepareCycle(CycleSource{&s->clip, &s->skeleton, &s->analysis, cycle, s->feet});
    ASSERT_TRUE(prepared.ok()) << prepared.status().message();
    auto source = MeasureFootSkate(s->skeleton, s->clip, s->feet, s->analysis);
    ASSERT_TRUE(source.ok());
    const std::vector<PreparedCycle> cycles = {*prepared};
    const double speed = s->analysis.cycles[cycle].facts.speed;
    auto r = SynthesizeFromCycles(cycles, std::vector<float>{1.0f}, speed, 0.0, 4.0, true);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ASSERT_GT(r->skate.contacts, 6);
    EXPECT_LE(r->skate.max_cm, source->max_cm + 1.0);
    EXPECT_LE(r->skate.mean_cm, source->mean_cm + 1.0);
    std::printf(
        "[ synth    ] %-16s skate per contact mean %.2f max %.2f cm over %d contacts; "
        "source mean %.2f max %.2f\n",
        name, r->skate.mean_cm, r->skate.max_cm, r->skate.contacts, source->mean_cm,
        source->max_cm);
  }
}

// Planting a sliding copy of the walk on its contacts keeps the heel-to-toe roll: once the heel
// lifts, the toe stays where it is while the ankle rolls forward over it as authored (planting
// the ankle instead would keep the ankle still and slide the toe).
TEST_F(SampleLibraryTest, PlantingRollsTheFootOverTheToe) {
  const Sample* walk = Get("walk_neutral");
  ASSERT_NE(walk, nullptr);
  Clip sliding = walk->clip;
  for (int f = 0; f < sliding.frame_count(); ++f) {
    sliding.root_positions[f] += glm::vec3(0.0f, 0.0f, 0.0005f * f);  // 1.5 cm/s
  }
  std::vector<PlantContact> contacts;
  for (const FootContact& c : walk->analysis.contacts) {
    PlantContact p;
    p.foot = c.foot;
    p.first = c.first;
    p.last = c.last;
    contacts.push_back(p);
  }
  Clip planted = sliding;
  ASSERT_TRUE(PlantFeet(walk->skeleton, walk->feet, contacts, {}, &planted).ok());
  const size_t joints = walk->skeleton.joints.size();
  std::vector<JointTransform> world(static_cast<size_t>(planted.frame_count()) * joints);
  ASSERT_TRUE(ComputeWorldPoses(walk->skeleton, planted, world).ok());
  auto at = [&](int f, int joint) { return world[f * joints + joint].position; };
  auto skate = MeasureFootSkate(walk->skeleton, planted, walk->feet, walk->analysis);
  ASSERT_TRUE(skate.ok());
  // (At heel strike the authored leg is straight: there the reach limits the correction.)
  EXPECT_LT(skate->max_cm, 0.25);
  int rolls = 0;
  for (const FootContact& c : walk->analysis.contacts) {
    const LegJoints& leg = c.foot == Side::kLeft ? walk->feet.left : walk->feet.right;
    // The heel has surely lifted where the authored ankle has risen 2 cm above its lowest in
    // the contact.
    int lowest = c.first;
    for (int f = c.first; f <= c.last; ++f) {
      if (walk->At(f, leg.foot).position.y < walk->At(lowest, leg.foot).position.y) lowest = f;
    }
    int lift = -1;
    for (int f = lowest; f <= c.last && lift < 0; ++f) {
      if (walk->At(f, leg.foot).position.y > walk->At(lowest, leg.foot).position.y + 0.02f) {
        lift = f;
      }
    }
    if (lift < 0 || c.last - lift < 4) continue;
    ++rolls;
    float toe = 0.0f, ankle = 0.0f, authored_ankle = 0.0f;
    for (int f = lift + 1; f <= c.last; ++f) {
      toe += Horizontal(at(f, leg.toe), at(f - 1, leg.toe));
      ankle += Horizontal(at(f, leg.foot), at(f - 1, leg.foot));
      authored_ankle +=
          Horizontal(walk->At(f, leg.foot).position, walk->At(f - 1, leg.foot).position);
    }
    EXPECT_LT(toe, 0.002f) << "contact at frame " << c.first;  // (the reach again, at toe-off)
    EXPECT_GT(authored_ankle, 0.03f);
    EXPECT_NEAR(ankle, authored_ankle, 0.25f * authored_ankle) << "contact at frame " << c.first;
  }
  EXPECT_GE(rolls, 2);
}

// `./run demo`'s path: `motionkb import` of the clip documents (no --group: each keeps its
// own), then `ls --json`.
using testing::Process;

TEST(SampleLibraryImportTest, TheCommandLineImportsEverySampleIntoItsGroup) {
  testing::TempDir temp;
  const std::string lib = temp.File("samples.mkb");
  ASSERT_EQ(testing::RunMotionkb({"init", "--library", lib}, temp).exit_code, 0);
  std::vector<std::string> import_args{"import", "--library", lib};
  const std::vector<fs::path> clips = ClipFiles();
  for (const fs::path& p : clips) import_args.push_back(p.string());
  const Process import = testing::RunMotionkb(import_args, temp);
  ASSERT_EQ(import.exit_code, 0) << import.err;
  const Process ls = testing::RunMotionkb({"ls", "--json", "--library", lib}, temp);
  ASSERT_EQ(ls.exit_code, 0) << ls.err;
  const auto tree = nlohmann::json::parse(ls.out, nullptr, false);
  ASSERT_FALSE(tree.is_discarded()) << ls.out;
  EXPECT_EQ(tree["clips"], clips.size());
  // Everything under samples/, in the groups the documents name.
  std::vector<std::string> groups;
  std::function<void(const nlohmann::json&)> walk = [&](const nlohmann::json& node) {
    if (node.contains("path")) groups.push_back(node["path"].get<std::string>());
    if (node.contains("children")) {
      for (const auto& child : node["children"]) walk(child);
    }
  };
  walk(tree);
  for (const char* group :
       {"samples", "samples/locomotion", "samples/idle", "samples/jump", "samples/gesture"}) {
    EXPECT_NE(std::find(groups.begin(), groups.end(), group), groups.end()) << group;
  }
  // The stored analysis agrees: `show` reports the walk as a walk.
  const Process show =
      testing::RunMotionkb({"show", "walk_neutral", "--json", "--library", lib}, temp);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("\"walk\""), std::string::npos) << show.out;
}

// --- The walks at three speeds (walk_slow, walk_neutral, walk_fast): speed-parametric
// synthesis over the sample library covers 1.0..1.6 m/s instead of a single point.

// The number written before `unit` in a description ("1.6 m/s" -> 1.6); NaN when absent.
double StatedFigure(const std::string& description, const std::string& unit) {
  const size_t at = description.find(" " + unit);
  if (at == std::string::npos) return std::nan("");
  size_t begin = at;
  while (begin > 0 && (std::isdigit(static_cast<unsigned char>(description[begin - 1])) != 0 ||
                       description[begin - 1] == '.')) {
    --begin;
  }
  if (begin == at) return std::nan("");
  return std::stod(description.substr(begin, at - begin));
}

// Mean and worst skate per contact of a sample, metres (ContactSkate over its contacts).
std::pair<float, float> SampleSkate(const Sample& s) {
  float total = 0.0f, worst = 0.0f;
  for (const FootContact& c : s.analysis.contacts) {
    const float skate = ContactSkate(s, c);
    total += skate;
    worst = std::max(worst, skate);
  }
  const float mean =
      s.analysis.contacts.empty() ? 0.0f : total / static_cast<float>(s.analysis.contacts.size());
  return {mean, worst};
}

TEST_F(SampleLibraryTest, SlowAndFastWalksAreWalksAtTheirStatedSpeedAndCadence) {
  const Sample* neutral = Get("walk_neutral");
  ASSERT_NE(neutral, nullptr);
  const auto [neutral_mean, neutral_worst] = SampleSkate(*neutral);
  for (const char* name : {"walk_slow", "walk_fast"}) {
    SCOPED_TRACE(name);
    const Sample* s = Get(name);
    ASSERT_NE(s, nullptr);
    const ClipAnalysis& a = s->analysis;
    EXPECT_EQ(a.gait, GaitClass::kWalk) << ContactsText(a);
    ASSERT_FALSE(a.cycles.empty()) << ContactsText(a);
    for (const GaitCycle& cycle : a.cycles) EXPECT_EQ(cycle.gait, GaitClass::kWalk);
    EXPECT_EQ(s->clip.group, "samples/locomotion");
    EXPECT_EQ(s->clip.tags.at("gait"), "walk");
    EXPECT_EQ(s->clip.tags.at("cycles"), "2");
    EXPECT_EQ(s->clip.tags.at("style"), std::string(name).substr(5));
    const double speed = StatedFigure(s->clip.description, "m/s");
    const double cadence = StatedFigure(s->clip.description, "steps/min");
    ASSERT_FALSE(std::isnan(speed)) << s->clip.description;
    ASSERT_FALSE(std::isnan(cadence)) << s->clip.description;
    EXPECT_NEAR(a.facts.speed, speed, 0.05 * speed);
    EXPECT_NEAR(a.facts.cadence, cadence, 0.05 * cadence);
    EXPECT_NEAR(a.facts.travel_direction, 0.0f, 10.0f * kDeg) << "walks forward";
    EXPECT_NEAR(a.facts.turn_rate, 0.0f, 5.0f * kDeg) << "walks straight";
    EXPECT_GT(a.facts.vertical_range, 0.015f) << "the pelvis rises and falls";
    EXPECT_LT(a.facts.vertical_range, 0.08f);
    const LimitReport limits = CheckJointLimits(s->skeleton, s->clip);
    EXPECT_TRUE(limits.ok()) << limits.violations << " violations, first "
                             << (limits.listed.empty()
                                     ? std::string("-")
                                     : DescribeViolation(s->skeleton, limits.listed.front()));
    const auto [mean, worst] = SampleSkate(*s);
    EXPECT_LE(mean, neutral_mean + 0.01f) << "mean skate " << mean * 100.0f << " cm";
    EXPECT_LE(worst, neutral_worst + 0.01f) << "worst skate " << worst * 100.0f << " cm";
    std::printf(
        "[ walk     ] %-16s %.2f m/s (stated %.2f), %.1f steps/min (stated %.0f), "
        "stride %.2f m, skate mean %.2f max %.2f cm (neutral %.2f / %.2f)\n",
        name, a.facts.speed, speed, a.facts.cadence, cadence, a.facts.stride, mean * 100.0f,
        worst * 100.0f, neutral_mean * 100.0f, neutral_worst * 100.0f);
  }
}

TEST_F(SampleLibraryTest, SlowWalkIsShorterAndCalmerThanTheFastWalk) {
  const Sample* slow = Get("walk_slow");
  const Sample* neutral = Get("walk_neutral");
  const Sample* fast = Get("walk_fast");
  ASSERT_NE(slow, nullptr);
  ASSERT_NE(neutral, nullptr);
  ASSERT_NE(fast, nullptr);
  EXPECT_LT(slow->analysis.facts.stride, neutral->analysis.facts.stride);
  EXPECT_LT(neutral->analysis.facts.stride, fast->analysis.facts.stride);
  EXPECT_LT(slow->analysis.facts.cadence, neutral->analysis.facts.cadence);
  EXPECT_LT(neutral->analysis.facts.cadence, fast->analysis.facts.cadence);
  // Arm swing: the range of the left hand's forward position relative to the pelvis.
  auto swing = [](const Sample& s) {
    const int hand = s.Joint("LeftHand");
    const int hips = s.Joint("Hips");
    float lo = 1e9f, hi = -1e9f;
    for (int f = 0; f < s.clip.frame_count(); ++f) {
      const float z = s.At(f, hand).position.z - s.At(f, hips).position.z;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
    return hi - lo;
  };
  EXPECT_LT(swing(*slow), swing(*neutral));
  EXPECT_LT(swing(*neutral), swing(*fast));
}

// Synthesis over the sample library's locomotion group (the index built from the samples'
// analyses, the sources chosen as `motionkb synth --type samples/locomotion` chooses them) at
// six speeds from the slowest walk's to the fastest's: each lands within 5% of its target,
// and no contact skates more than the worst chosen source's worst contact plus 1 cm (the mean
// no more than the worst source mean plus 1 cm).
// The index a library of the samples would have (their analyses), and the sample of each id
// (by_id[id - 1]).
ClipIndex SampleIndex(const std::map<std::string, Sample>& samples,
                      std::vector<const Sample*>* by_id) {
  std::vector<ClipIndex::ClipRecord> records;
  std::vector<ClipIndex::SegmentRecord> segments;
  for (const auto& [name, s] : samples) {
    ClipIndex::ClipRecord r;
    r.id = static_cast<int64_t>(by_id->size()) + 1;
    r.name = name;
    r.group = s.clip.group;
    r.tags = s.clip.tags;
    r.frame_count = s.clip.frame_count();
    r.duration = s.clip.duration_seconds();
    r.gait = s.analysis.gait;
    r.analysed = true;
    r.facts = s.analysis.facts;
    for (size_t c = 0; c < s.analysis.cycles.size(); ++c) {
      const GaitCycle& cycle = s.analysis.cycles[c];
      segments.push_back({r.id, static_cast<int>(c), cycle.first, cycle.last,
                          (cycle.last - cycle.first) / s.clip.fps, cycle.gait, cycle.facts});
    }
    records.push_back(std::move(r));
    by_id->push_back(&s);
  }
  return ClipIndex::Build(std::move(records), segments);
}

// What a scene's stretch of type samples/locomotion reaches (query/scene_timing.h): the walks
// (the run is the other gait class), turning both ways up to the curving walks' 18.6 deg/s.
TEST_F(SampleLibraryTest, TheLocomotionGroupsMotionRangeIsItsWalks) {
  std::vector<const Sample*> by_id;
  const ClipIndex index = SampleIndex(*samples_, &by_id);
  auto range = FindMotionRange(index, "samples/locomotion", {});
  ASSERT_TRUE(range.ok()) << range.status().ToString();
  EXPECT_NEAR(range->min_speed, 1.0, 0.05) << "walk_slow";
  EXPECT_NEAR(range->max_speed, 1.6, 0.05) << "walk_fast, not the run";
  EXPECT_NEAR(range->typical_speed, 1.3, 0.05);
  EXPECT_NEAR(range->max_turn_rate, 1.30 / 4.0, 2.0 * kDeg) << "the curving walks";
  EXPECT_GT(range->max_step, range->min_step);
  auto run = FindMotionRange(index, "samples/locomotion", {{"gait", std::string("run")}});
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_NEAR(run->typical_speed, 2.9, 0.1);
  EXPECT_EQ(FindMotionRange(index, "samples/walking", {}).status().code(), StatusCode::kNotFound);
}

TEST_F(SampleLibraryTest, SynthesisSweepsTheWalkSpeedsWithinFivePercent) {
  std::vector<const Sample*> by_id;
  const ClipIndex index = SampleIndex(*samples_, &by_id);
  const Sample* slow = Get("walk_slow");
  const Sample* fast = Get("walk_fast");
  ASSERT_NE(slow, nullptr);
  ASSERT_NE(fast, nullptr);
  ASSERT_FALSE(slow->analysis.cycles.empty());
  ASSERT_FALSE(fast->analysis.cycles.empty());
  auto cycle_speed = [](const Sample& s, bool lowest) {
    float v = s.analysis.cycles.front().facts.speed;
    for (const GaitCycle& c : s.analysis.cycles) {
      v = lowest ? std::min(v, c.facts.speed) : std::max(v, c.facts.speed);
    }
    return static_cast<double>(v);
  };
  const double lo = cycle_speed(*slow, true);
  const double hi = cycle_speed(*fast, false);
  ASSERT_LT(lo, hi);
  constexpr int kSpeeds = 6;
  for (int i = 0; i < kSpeeds; ++i) {
    const double target = lo + (hi - lo) * i / (kSpeeds - 1);
    SCOPED_TRACE(target);
    SynthesisRequest request;
    request.types = {"samples/locomotion"};
    request.speed = target;
    request.duration = 4.0;
    auto chosen = ChooseSources(index, request);
    ASSERT_TRUE(chosen.ok()) << chosen.status().message();
    std::vector<PreparedCycle> cycles;
    std::vector<float> weights;
    double source_mean = 0.0, source_max = 0.0;
    for (const WeightedSegment& w : *chosen) {
      ASSERT_GE(w.clip_id, 1);
      const Sample& s = *by_id[static_cast<size_t>(w.clip_id - 1)];
      EXPECT_EQ(s.analysis.gait, GaitClass::kWalk) << w.clip_name;
      auto prepared =
          PrepareCycle(CycleSource{&s.clip, &s.skeleton, &s.analysis, w.segment, s.feet});
      ASSERT_TRUE(prepared.ok()) << prepared.status().message();
      cycles.push_back(*prepared);
      weights.push_back(static_cast<float>(w.weight));
      auto skate = MeasureFootSkate(s.skeleton, s.clip, s.feet, s.analysis);
      ASSERT_TRUE(skate.ok());
      source_mean = std::max(source_mean, skate->mean_cm);
      source_max = std::max(source_max, skate->max_cm);
    }
    auto r = SynthesizeFromCycles(cycles, weights, target, 0.0, 4.0, true);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const double error = (r->measured_speed - target) / target;
    EXPECT_LE(std::abs(error), 0.05) << "measured " << r->measured_speed << " m/s";
    ASSERT_GT(r->skate.contacts, 4);
    EXPECT_LE(r->skate.max_cm, source_max + 1.0);
    EXPECT_LE(r->skate.mean_cm, source_mean + 1.0);
    std::string names;
    for (const WeightedSegment& w : *chosen) {
      names += " " + w.clip_name + "#" + std::to_string(w.segment) + "x" +
               std::to_string(w.weight).substr(0, 4);
    }
    std::printf(
        "[ sweep    ] %.3f m/s: measured %.3f (%+.2f%%), skate mean %.2f max %.2f cm "
        "(sources %.2f / %.2f) from%s\n",
        target, r->measured_speed, error * 100.0, r->skate.mean_cm, r->skate.max_cm, source_mean,
        source_max, names.c_str());
  }
}

}  // namespace
}  // namespace motionkb
