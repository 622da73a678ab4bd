// Speed-parametric synthesis (query/synthesis.h): sweeps of speed and turn-rate targets over
// a synthetic walk library and over the Bandai set, each result measured with AnalyzeClip.

#include "query/synthesis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "app/library_import.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "motion/clip_analysis.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "query/step_control.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Checks one result independently of the synthesis: NaN-free, no quaternion flips, measured
// with the clip analysis, foot skate bounded by the worst source's plus 1 cm.
void CheckResult(const SynthesisResult& r, double speed, double turn_rate, double* speed_error,
                 double* turn_error) {
  ASSERT_TRUE(r.clip.Validate(r.skeleton).ok()) << r.clip.Validate(r.skeleton).message();
  EXPECT_GE(MinConsecutiveDot(r.clip), 0.0f);
  ClipAnalysis a;
  ASSERT_TRUE(AnalyzeClip(r.skeleton, r.clip, DetectFeet(r.skeleton), {}, &a).ok());
  *speed_error = std::abs(a.facts.speed - speed) / speed;
  *turn_error = std::abs(a.facts.turn_rate - turn_rate);
  EXPECT_LE(*speed_error, 0.05) << "speed " << speed << " measured " << a.facts.speed;
  EXPECT_LE(*turn_error, 5.0 * kDeg)
      << "turn " << turn_rate / kDeg << " deg/s, measured " << a.facts.turn_rate / kDeg;
  // The cycles' own speeds (chords: net travel, without the pelvis's sway that the clip's
  // path length includes; at 0.4 m/s the two differ by about 7%) agree within 10%.
  std::vector<double> cycle_speeds;
  for (const GaitCycle& c : a.cycles) cycle_speeds.push_back(c.facts.speed);
  if (!cycle_speeds.empty()) {
    EXPECT_NEAR(Median(cycle_speeds), speed, 0.10 * speed);
  }
  auto skate = MeasureFootSkate(r.skeleton, r.clip, DetectFeet(r.skeleton), a);
  ASSERT_TRUE(skate.ok());
  EXPECT_LE(skate->mean_cm, r.worst_source_skate_cm + 1.0);
  double weights = 0.0;
  for (const WeightedSegment& s : r.sources) weights += s.weight;
  EXPECT_NEAR(weights, 1.0, 1e-9);
}

class SyntheticSynthesisTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    temp_ = new testing::TempDir;
    auto library = Library::Open(temp_->File("walks.mkb"));
    ASSERT_TRUE(library.ok());
    library_ = library->release();
    testing::GaitSpec spec;
    auto skeleton_id = library_->PutSkeleton(testing::SyntheticHumanoid(spec));
    ASSERT_TRUE(skeleton_id.ok());
    int n = 0;
    for (double speed : {0.8, 1.1, 1.4, 1.7}) {
      for (double turn : {-0.35, 0.0, 0.35}) {
        spec.speed = speed;
        spec.cadence = 80.0 + 30.0 * speed;  // faster walks step faster and longer
        spec.turn_rate = turn;
        testing::SyntheticGait gait = testing::MakeGait(spec);
        gait.clip.name = "walk-" + std::to_string(n++);
        gait.clip.group = "locomotion/walk";
        gait.clip.tags["style"] = "test";
        gait.clip.skeleton_id = *skeleton_id;
        ASSERT_TRUE(library_->PutClip(gait.clip).ok());
      }
    }
    auto index = ClipIndex::Load(*library_);
    ASSERT_TRUE(index.ok());
    index_ = new ClipIndex(std::move(index).value());
  }
  static void TearDownTestSuite() {
    delete index_;
    delete library_;
    delete temp_;
  }
  static SynthesisRequest Request(double speed, double turn) {
    SynthesisRequest r;
    r.types = {"walk"};
    r.tags = {{"style", std::string("test")}};
    r.speed = speed;
    r.turn_rate = turn;
    r.duration = 4.0;
    return r;
  }
  static testing::TempDir* temp_;
  static Library* library_;
  static ClipIndex* index_;
};
testing::TempDir* SyntheticSynthesisTest::temp_ = nullptr;
Library* SyntheticSynthesisTest::library_ = nullptr;
ClipIndex* SyntheticSynthesisTest::index_ = nullptr;

TEST_F(SyntheticSynthesisTest, SpeedSweepWithinFivePercent) {
  Coverage cover;
  ASSERT_TRUE(ChooseSources(*index_, Request(1.2, 0.0), &cover).ok());
  EXPECT_LT(cover.speed_min, 0.85);
  EXPECT_GT(cover.speed_max, 1.65);
  std::vector<double> errors;
  for (int k = 0; k < 10; ++k) {
    const double v = cover.speed_min + (k + 0.5) / 10.0 * (cover.speed_max - cover.speed_min);
    auto r = Synthesize(*library_, *index_, Request(v, 0.0));
    ASSERT_TRUE(r.ok()) << r.status().message();
    double speed_error = 0.0, turn_error = 0.0;
    CheckResult(*r, v, 0.0, &speed_error, &turn_error);
    errors.push_back(speed_error);
  }
  std::printf("synthetic speed sweep: max %.2f%%, median %.2f%%\n",
              100.0 * *std::max_element(errors.begin(), errors.end()), 100.0 * Median(errors));
}

TEST_F(SyntheticSynthesisTest, TurnRateSweepWithinFiveDegreesPerSecond) {
  std::vector<double> errors;
  for (double deg : {-18.0, -10.0, -4.0, 0.0, 6.0, 12.0, 18.0}) {
    auto r = Synthesize(*library_, *index_, Request(1.25, deg * kDeg));
    ASSERT_TRUE(r.ok()) << r.status().message();
    double speed_error = 0.0, turn_error = 0.0;
    CheckResult(*r, 1.25, deg * kDeg, &speed_error, &turn_error);
    errors.push_back(turn_error / kDeg);
  }
  std::printf("synthetic turn sweep: max %.2f deg/s, median %.2f deg/s\n",
              *std::max_element(errors.begin(), errors.end()), Median(errors));
}

TEST_F(SyntheticSynthesisTest, WeightsBracketTheTarget) {
  auto chosen = ChooseSources(*index_, Request(1.25, 0.1));
  ASSERT_TRUE(chosen.ok());
  ASSERT_GE(chosen->size(), 2u);
  double v = 0.0, w = 0.0;
  for (const WeightedSegment& s : *chosen) {
    EXPECT_GT(s.weight, 0.0);
    v += s.weight * s.speed;
    w += s.weight * s.turn_rate;
  }
  EXPECT_NEAR(v, 1.25, 1e-3);  // the target is inside: the barycentric mix hits it
  EXPECT_NEAR(w, 0.1, 1e-3);
}

TEST_F(SyntheticSynthesisTest, TheEndsOfTheRangeAsPrintedAreInside) {
  // The facts are float32; a target typed as the printed end of the range (or a hair past
  // it) is inside, 2% past it is not.
  Coverage cover;
  ASSERT_TRUE(ChooseSources(*index_, Request(1.2, 0.0), &cover).ok());
  for (double v :
       {static_cast<double>(static_cast<float>(cover.speed_max)) + 1e-7, cover.speed_min - 1e-7}) {
    auto r = Synthesize(*library_, *index_, Request(v, 0.0));
    ASSERT_TRUE(r.ok()) << v << ": " << r.status().message();
    double speed_error = 0.0, turn_error = 0.0;
    CheckResult(*r, v, 0.0, &speed_error, &turn_error);
  }
  EXPECT_EQ(Synthesize(*library_, *index_, Request(cover.speed_max * 1.02, 0.0)).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST_F(SyntheticSynthesisTest, OutsideTheRangeNamesTheRange) {
  auto fast = Synthesize(*library_, *index_, Request(2.4, 0.0));
  ASSERT_FALSE(fast.ok());
  EXPECT_EQ(fast.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(fast.status().message().find("walk with style=test covers 0."), std::string::npos)
      << fast.status().message();
  EXPECT_NE(fast.status().message().find("2.40 m/s asked"), std::string::npos);
  auto turn = Synthesize(*library_, *index_, Request(1.2, 60.0 * kDeg));
  ASSERT_FALSE(turn.ok());
  EXPECT_NE(turn.status().message().find("deg/s asked"), std::string::npos);
  SynthesisRequest none = Request(1.2, 0.0);
  none.tags = {{"style", std::string("missing")}};
  EXPECT_EQ(Synthesize(*library_, *index_, none).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(Synthesize(*library_, *index_, Request(-1.0, 0.0)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST_F(SyntheticSynthesisTest, OneCycleModeSnapsToFramesAndStillHitsTheSpeed) {
  SynthesisRequest r = Request(1.3, 0.0);
  r.duration = 0.0;
  auto result = Synthesize(*library_, *index_, r);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_NEAR((result->clip.frame_count() - 1) / result->clip.fps, result->info.cycle_duration,
              1e-9);
  EXPECT_NEAR(result->measured_speed, 1.3, 0.05 * 1.3);
}

// The Bandai set, imported once for the suite as `./run demo` does.
class BandaiSynthesisTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto dir = testing::BandaiDir();
    if (!dir) return;
    temp_ = new testing::TempDir;
    auto library = Library::Open(temp_->File("bandai.mkb"));
    ASSERT_TRUE(library.ok());
    ImportOptions options;
    options.group = "bandai";
    options.name_pattern = *NamePattern::Parse("dataset-1_{group}_{style}_{_}");
    const ImportReport report =
        ImportMotionFiles(**library, CollectMotionFiles({dir->string()}), options);
    ASSERT_EQ(report.clips, 174);
    library_ = library->release();
    auto index = ClipIndex::Load(*library_);
    ASSERT_TRUE(index.ok());
    index_ = new ClipIndex(std::move(index).value());
  }
  static void TearDownTestSuite() {
    delete index_;
    delete library_;
    delete temp_;
    index_ = nullptr;
    library_ = nullptr;
    temp_ = nullptr;
  }
  void SetUp() override {
    if (library_ == nullptr) GTEST_SKIP() << testing::MocapSkipMessage();
  }
  // A stored clip with its skeleton, analysis and feet.
  struct Loaded {
    Clip clip;
    Skeleton skeleton;
    ClipAnalysis analysis;
    SkeletonFeet feet;
  };
  static std::unique_ptr<Loaded> Load(const std::string& name) {
    auto out = std::make_unique<Loaded>();
    auto info = library_->FindClip(name);
    EXPECT_TRUE(info.ok()) << name;
    out->clip = *library_->ReadClip(info->id);
    out->skeleton = *library_->GetSkeleton(out->clip.skeleton_id);
    out->analysis = *library_->GetClipAnalysis(info->id);
    out->feet = *library_->FeetOf(out->skeleton);
    return out;
  }
  static testing::TempDir* temp_;
  static Library* library_;
  static ClipIndex* index_;
};
testing::TempDir* BandaiSynthesisTest::temp_ = nullptr;
Library* BandaiSynthesisTest::library_ = nullptr;
ClipIndex* BandaiSynthesisTest::index_ = nullptr;

// Every style's walks share one index; a sweep across the covered range.
TEST_F(BandaiSynthesisTest, WalkSpeedSweepWithinFivePercent) {
  SynthesisRequest request;
  request.types = {"walk"};
  request.duration = 4.0;
  request.speed = 1.0;
  Coverage cover;
  ASSERT_TRUE(ChooseSources(*index_, request, &cover).ok());
  std::vector<double> speed_errors, turn_errors;
  for (int k = 0; k < 10; ++k) {
    request.speed = cover.speed_min + (k + 0.5) / 10.0 * (cover.speed_max - cover.speed_min);
    auto r = Synthesize(*library_, *index_, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    double speed_error = 0.0, turn_error = 0.0;
    CheckResult(*r, request.speed, 0.0, &speed_error, &turn_error);
    speed_errors.push_back(speed_error);
    turn_errors.push_back(turn_error / kDeg);
  }
  std::printf(
      "Bandai walk sweep %.2f..%.2f m/s: speed error max %.2f%% median %.2f%%; turn "
      "error max %.2f median %.2f deg/s\n",
      cover.speed_min, cover.speed_max,
      100.0 * *std::max_element(speed_errors.begin(), speed_errors.end()),
      100.0 * Median(speed_errors), *std::max_element(turn_errors.begin(), turn_errors.end()),
      Median(turn_errors));
}

TEST_F(BandaiSynthesisTest, TurnRateTargetsWithinFiveDegreesPerSecond) {
  SynthesisRequest request;
  request.types = {"walk"};
  request.duration = 4.0;
  request.speed = 1.2;
  for (double deg : {-4.0, 0.0, 4.0, 8.0}) {
    request.turn_rate = deg * kDeg;
    auto r = Synthesize(*library_, *index_, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    double speed_error = 0.0, turn_error = 0.0;
    CheckResult(*r, request.speed, request.turn_rate, &speed_error, &turn_error);
  }
}

TEST_F(BandaiSynthesisTest, OutsideAStylesRangeNamesIt) {
  SynthesisRequest request;
  request.types = {"walk"};
  request.tags = {{"style", std::string("normal")}};
  request.speed = 2.4;
  auto outside = Synthesize(*library_, *index_, request);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.status().message().find("walk with style=normal covers"), std::string::npos)
      << outside.status().message();
  EXPECT_NE(outside.status().message().find("2.40 m/s asked"), std::string::npos);
}

// Two real walks of different cadence (normal about 110, happy about 133 steps/min) blend
// phase-aligned: alternating steps, the blended cadence's step count, bounded skate.
TEST_F(BandaiSynthesisTest, RealWalksOfDifferentCadenceBlendWithoutDoubleSteps) {
  const auto a = Load("dataset-1_walk_normal_001");
  const auto b = Load("dataset-1_walk_happy_002");
  ASSERT_FALSE(a->analysis.cycles.empty());
  ASSERT_FALSE(b->analysis.cycles.empty());
  auto pa = PrepareCycle(CycleSource{&a->clip, &a->skeleton, &a->analysis,
                                     static_cast<int>(a->analysis.cycles.size()) / 2, a->feet});
  auto pb = PrepareCycle(CycleSource{&b->clip, &b->skeleton, &b->analysis,
                                     static_cast<int>(b->analysis.cycles.size()) / 2, b->feet});
  ASSERT_TRUE(pa.ok() && pb.ok());
  ASSERT_GT(std::abs(pa->duration - pb->duration), 0.1);  // cadences really differ
  double worst = 0.0;
  for (const Loaded* s : {a.get(), b.get()}) {
    auto skate = MeasureFootSkate(s->skeleton, s->clip, s->feet, s->analysis);
    ASSERT_TRUE(skate.ok());
    worst = std::max(worst, skate->mean_cm);
  }
  const std::vector<PreparedCycle> sources = {*pa, *pb};
  BlendOptions options;
  options.duration = 6.0;
  BlendInfo info;
  auto clip = BlendCycles(sources, std::vector<float>{0.5f, 0.5f}, options, &info);
  ASSERT_TRUE(clip.ok()) << clip.status().message();
  ASSERT_TRUE(clip->Validate(a->skeleton).ok());
  EXPECT_EQ(MeasureContinuity(a->skeleton, *clip).sign_flips, 0);
  ClipAnalysis result;
  ASSERT_TRUE(AnalyzeClip(a->skeleton, *clip, a->feet, {}, &result).ok());
  EXPECT_EQ(result.gait, GaitClass::kWalk);
  const int expected = static_cast<int>(std::floor(options.duration / (info.cycle_duration / 2)));
  EXPECT_NEAR(result.step_count, expected, 1) << ContactsText(result);
  bool previous_left = false, first = true;
  for (const FootContact& c : result.contacts) {
    if (!c.step || c.first == 0) continue;
    const bool left = c.foot == Side::kLeft;
    if (!first) {
      EXPECT_NE(left, previous_left) << "double step at frame " << c.first;
    }
    previous_left = left;
    first = false;
  }
  auto skate = MeasureFootSkate(a->skeleton, *clip, a->feet, result);
  ASSERT_TRUE(skate.ok());
  EXPECT_LE(skate->mean_cm, worst + 1.0);
  std::printf(
      "Bandai normal+happy: cadence %.1f, %d steps (expected %d), skate %.2f cm "
      "(sources' worst %.2f)\n",
      result.facts.cadence, result.step_count, expected, skate->mean_cm, worst);
}

TEST_F(BandaiSynthesisTest, FitStepsOnARealWalk) {
  const auto a = Load("dataset-1_walk_normal_001");
  auto p = PrepareCycle(CycleSource{&a->clip, &a->skeleton, &a->analysis,
                                    static_cast<int>(a->analysis.cycles.size()) / 2, a->feet});
  ASSERT_TRUE(p.ok());
  for (double distance : {3.0, 5.5}) {
    StepRequest request;
    request.distance = distance;
    auto r = FitSteps(*p, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    std::vector<JointTransform> w0(a->clip.joint_count), w1(a->clip.joint_count);
    ASSERT_TRUE(ComputeWorldPose(a->skeleton, r->clip, 0, w0).ok());
    ASSERT_TRUE(ComputeWorldPose(a->skeleton, r->clip, r->clip.frame_count() - 1, w1).ok());
    const glm::vec3 d = w1[a->feet.pelvis].position - w0[a->feet.pelvis].position;
    EXPECT_LE(std::abs(std::hypot(d.x, d.z) - distance), 0.02) << distance;
    ClipAnalysis result;
    ASSERT_TRUE(AnalyzeClip(a->skeleton, r->clip, a->feet, {}, &result).ok());
    EXPECT_EQ(result.step_count, r->steps) << ContactsText(result);
  }
}

// The bound per contact on real walks: across speeds and turn rates, no contact of a
// 4 s synthesis skates more than the worst contact of its source clips plus 1 cm, nor the mean
// more than the worst source's mean plus 1 cm; and planting never leaves more skate than the
// same blend unplanted.
TEST_F(BandaiSynthesisTest, PerContactSkateWithinTheWorstSourcePlusOneCentimetre) {
  SynthesisRequest request;
  request.types = {"walk"};
  request.duration = 4.0;
  request.speed = 1.0;
  Coverage cover;
  ASSERT_TRUE(ChooseSources(*index_, request, &cover).ok());
  std::vector<std::pair<double, double>> targets;
  for (int k = 0; k < 5; ++k) {
    targets.push_back(
        {cover.speed_min + (k + 0.5) / 5.0 * (cover.speed_max - cover.speed_min), 0.0});
  }
  for (double deg : {-4.0, 8.0}) targets.push_back({1.2, deg * kDeg});
  for (const auto& [speed, turn] : targets) {
    request.speed = speed;
    request.turn_rate = turn;
    auto chosen = ChooseSources(*index_, request);
    ASSERT_TRUE(chosen.ok()) << chosen.status().message();
    auto loaded = LoadCycles(*library_, *chosen);
    ASSERT_TRUE(loaded.ok()) << loaded.status().message();
    double worst_max = 0.0, worst_mean = 0.0;
    for (const auto& source : loaded->sources) {
      const SkeletonFeet feet = *library_->FeetOf(source->skeleton);
      auto skate = MeasureFootSkate(source->skeleton, source->clip, feet, source->analysis);
      ASSERT_TRUE(skate.ok());
      worst_max = std::max(worst_max, skate->max_cm);
      worst_mean = std::max(worst_mean, skate->mean_cm);
    }
    auto r = SynthesizeFromCycles(loaded->cycles, loaded->weights, speed, turn, 4.0, true);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_LE(r->skate.max_cm, worst_max + 1.0) << speed << " m/s " << turn / kDeg << " deg/s";
    EXPECT_LE(r->skate.mean_cm, worst_mean + 1.0) << speed << " m/s";
    // The same blend (the correction's factors) without planting.
    BlendOptions options;
    options.duration = 4.0;
    options.time_scale = r->time_scale;
    options.travel_scale = r->travel_scale;
    options.extra_turn = r->extra_turn;
    options.plant_feet = false;
    auto raw = BlendCycles(loaded->cycles, loaded->weights, options);
    ASSERT_TRUE(raw.ok());
    ClipAnalysis analysis;
    const SkeletonFeet& feet = loaded->cycles.front().feet;
    ASSERT_TRUE(AnalyzeClip(r->skeleton, *raw, feet, {}, &analysis).ok());
    auto unplanted = MeasureFootSkate(r->skeleton, *raw, feet, analysis);
    ASSERT_TRUE(unplanted.ok());
    EXPECT_LE(r->skate.mean_cm, unplanted->mean_cm) << speed << " m/s";
    std::printf(
        "Bandai synthesis %.2f m/s %.1f deg/s: skate per contact mean %.2f max %.2f cm "
        "(unplanted %.2f / %.2f; worst source %.2f / %.2f)\n",
        speed, turn / kDeg, r->skate.mean_cm, r->skate.max_cm, unplanted->mean_cm,
        unplanted->max_cm, worst_mean, worst_max);
  }
}

}  // namespace
}  // namespace motionkb
