// Gait and orientation analysis against synthetic clips whose contacts, speed, stride,
// cadence, turn rate and travel direction are known by construction (tests/synthetic_gait).

#include "motion/clip_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "db/clip_index.h"
#include "query/search.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::GaitSpec;
using testing::SyntheticGait;

constexpr double kDeg = std::numbers::pi / 180.0;

double AngleDiff(double a, double b) {
  double d = std::remainder(a - b, 2.0 * std::numbers::pi);
  return std::abs(d);
}

ClipAnalysis Analyze(const SyntheticGait& gait, const AnalysisOptions& options = {}) {
  EXPECT_TRUE(gait.skeleton.Validate().ok());
  EXPECT_TRUE(gait.clip.Validate(gait.skeleton).ok())
      << gait.clip.Validate(gait.skeleton).ToString();
  const SkeletonFeet feet = DetectFeet(gait.skeleton);
  EXPECT_TRUE(feet.found()) << feet.note;
  ClipAnalysis analysis;
  const Status status = AnalyzeClip(gait.skeleton, gait.clip, feet, options, &analysis);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return analysis;
}

std::vector<int> StepOnsets(const ClipAnalysis& analysis, Side side) {
  std::vector<int> onsets;
  for (const FootContact& c : analysis.contacts) {
    if (c.foot == side && c.step) onsets.push_back(c.first);
  }
  return onsets;
}

// Every true onset (away from the clip's last frames) is found within one frame, and every
// found onset is a true one.
void ExpectOnsets(const std::vector<int>& truth, const std::vector<int>& found, int frames,
                  const char* foot) {
  std::ostringstream context;
  context << foot << " truth:";
  for (int f : truth) context << ' ' << f;
  context << " found:";
  for (int f : found) context << ' ' << f;
  auto near = [](const std::vector<int>& list, int frame) {
    for (int f : list) {
      if (std::abs(f - frame) <= 1) return true;
    }
    return false;
  };
  for (int f : truth) {
    if (f > frames - 3) continue;  // too close to the end to be a whole contact
    EXPECT_TRUE(near(found, f)) << "missed onset " << f << "; " << context.str();
  }
  for (int f : found)
    EXPECT_TRUE(near(truth, f)) << "spurious onset " << f << "; " << context.str();
}

struct GaitCase {
  const char* name;
  GaitSpec spec;
};

GaitSpec Walk(double speed, double turn_deg_per_s = 0.0, double direction_deg = 0.0) {
  GaitSpec spec;
  spec.speed = speed;
  spec.turn_rate = turn_deg_per_s * kDeg;
  spec.travel_direction = direction_deg * kDeg;
  spec.initial_heading = 20.0 * kDeg;
  return spec;
}

GaitSpec Run(double speed, double turn_deg_per_s = 0.0) {
  GaitSpec spec = Walk(speed, turn_deg_per_s);
  spec.run = true;
  spec.cadence = 170.0;
  spec.seconds = 5.0;
  return spec;
}

GaitSpec With(GaitSpec spec, double fps, double scale = 1.0, double cadence = 0.0) {
  spec.fps = fps;
  spec.scale = scale;
  if (cadence > 0) spec.cadence = cadence;
  return spec;
}

class SyntheticGaitTest : public ::testing::TestWithParam<GaitCase> {};

TEST_P(SyntheticGaitTest, MeasuresWhatWasMade) {
  const GaitSpec& spec = GetParam().spec;
  const SyntheticGait gait = testing::MakeGait(spec);
  const ClipAnalysis a = Analyze(gait);
  const int frames = gait.clip.frame_count();
  SCOPED_TRACE(ContactsText(a));

  EXPECT_EQ(a.gait, spec.run ? GaitClass::kRun : GaitClass::kWalk) << GaitClassName(a.gait);
  EXPECT_EQ(a.feet, FeetSource::kNames);
  ExpectOnsets(gait.left_onsets, StepOnsets(a, Side::kLeft), frames, "left");
  ExpectOnsets(gait.right_onsets, StepOnsets(a, Side::kRight), frames, "right");
  EXPECT_NEAR(a.leg_length, gait.leg_length, 0.05 * gait.leg_length);

  // Clip facts.
  EXPECT_NEAR(a.facts.speed, gait.speed, 0.02 * gait.speed);
  EXPECT_NEAR(a.facts.stride, gait.stride, 0.03 * gait.stride);
  EXPECT_NEAR(a.facts.cadence, gait.cadence, 0.03 * gait.cadence);
  if (gait.turn_rate != 0.0) {
    EXPECT_NEAR(a.facts.turn_rate, gait.turn_rate, 0.05 * std::abs(gait.turn_rate));
    EXPECT_GT(a.facts.turn_rate * gait.turn_rate, 0.0) << "the turn goes the wrong way";
    // The turn between the first and the last window (one gait cycle long each).
    const double between = a.duration_seconds() - 120.0 / spec.cadence;
    EXPECT_NEAR(a.turn_angle, gait.turn_rate * between,
                0.05 * std::abs(gait.turn_rate * between) + 1.0 * kDeg);
  } else {
    EXPECT_LT(std::abs(a.facts.turn_rate), 0.5 * kDeg);
    const double heading = spec.initial_heading + spec.travel_direction;
    EXPECT_LT(AngleDiff(a.facts.travel_heading, heading), 5.0 * kDeg)
        << "travel heading " << a.facts.travel_heading / kDeg;
    EXPECT_LT(AngleDiff(a.facing_start, spec.initial_heading), 5.0 * kDeg);
  }
  EXPECT_LT(AngleDiff(a.facts.travel_direction, gait.travel_direction), 10.0 * kDeg)
      << "travel direction " << a.facts.travel_direction / kDeg;

  // Each gait cycle on its own.
  const double cycle_seconds = 120.0 / spec.cadence;
  EXPECT_GE(a.cycles.size(), static_cast<size_t>(spec.seconds / cycle_seconds) - 2);
  for (const GaitCycle& c : a.cycles) {
    SCOPED_TRACE("cycle " + std::to_string(c.first) + "-" + std::to_string(c.last));
    EXPECT_EQ(c.gait, spec.run ? GaitClass::kRun : GaitClass::kWalk);
    EXPECT_NEAR((c.last - c.first) / spec.fps, cycle_seconds, 1.5 / spec.fps);
    EXPECT_NEAR(c.facts.speed, gait.speed, 0.02 * gait.speed);
    EXPECT_NEAR(c.facts.stride, gait.stride, 0.03 * gait.stride);
    EXPECT_NEAR(c.facts.cadence, gait.cadence, 0.05 * gait.cadence);  // one cycle, +-1 frame
    if (gait.turn_rate != 0.0) {
      EXPECT_NEAR(c.facts.turn_rate, gait.turn_rate, 0.05 * std::abs(gait.turn_rate));
    } else {
      EXPECT_LT(std::abs(c.facts.turn_rate), 1.0 * kDeg);
    }
    EXPECT_LT(AngleDiff(c.facts.travel_direction, gait.travel_direction), 10.0 * kDeg)
        << c.facts.travel_direction / kDeg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Gaits, SyntheticGaitTest,
    ::testing::Values(GaitCase{"walk_straight", Walk(1.3)},
                      GaitCase{"walk_curving_left", Walk(1.3, 25.0)},
                      GaitCase{"walk_curving_right", Walk(1.2, -35.0)},
                      GaitCase{"walk_backward", Walk(0.8, 0.0, 180.0)},
                      GaitCase{"walk_backward_curving_left", Walk(0.8, 20.0, 180.0)},
                      GaitCase{"walk_sideways_left", With(Walk(0.6, 0.0, 90.0), 30, 1, 100)},
                      GaitCase{"walk_sideways_right", With(Walk(0.6, 0.0, -90.0), 30, 1, 100)},
                      GaitCase{"walk_slow_old", With(Walk(0.55), 30, 1, 80)},
                      GaitCase{"walk_at_60_fps", With(Walk(1.4, 15.0), 60)},
                      GaitCase{"walk_child_sized", With(Walk(0.9, -20.0), 30, 0.6, 140)},
                      GaitCase{"run_straight", Run(3.2)},
                      GaitCase{"run_curving_left", Run(2.8, 40.0)},
                      GaitCase{"run_curving_right", Run(2.6, -40.0)},
                      GaitCase{"run_giant_at_120_fps", With(Run(4.0), 120, 1.4, 150)}),
    [](const ::testing::TestParamInfo<GaitCase>& info) { return std::string(info.param.name); });

TEST(ClipAnalysisTest, RotatingTheWorldRotatesOnlyTheWorldHeading) {
  GaitSpec spec = Walk(1.2, 20.0);
  spec.initial_heading = 0.0;
  const ClipAnalysis a = Analyze(testing::MakeGait(spec));
  spec.initial_heading = 90.0 * kDeg;  // the same walk, started facing +X
  const ClipAnalysis b = Analyze(testing::MakeGait(spec));
  EXPECT_NEAR(a.facts.speed, b.facts.speed, 1e-3);
  EXPECT_NEAR(a.facts.turn_rate, b.facts.turn_rate, 1e-3);
  EXPECT_NEAR(a.facts.stride, b.facts.stride, 1e-3);
  EXPECT_LT(AngleDiff(a.facts.travel_direction, b.facts.travel_direction), 0.5 * kDeg);
  EXPECT_LT(AngleDiff(b.facts.travel_heading - a.facts.travel_heading, 90.0 * kDeg), 0.5 * kDeg);
  EXPECT_EQ(a.step_count, b.step_count);
}

TEST(ClipAnalysisTest, FacingPlusZIsHeadingZeroAndLeftIsPlusX) {
  // Walking toward +X while facing +Z is walking to the character's left (+90 degrees).
  GaitSpec spec = Walk(0.7, 0.0, 90.0);
  spec.initial_heading = 0.0;
  const ClipAnalysis a = Analyze(testing::MakeGait(spec));
  EXPECT_LT(AngleDiff(a.facing_start, 0.0), 5.0 * kDeg) << a.facing_start / kDeg;
  EXPECT_LT(AngleDiff(a.facts.travel_heading, 90.0 * kDeg), 5.0 * kDeg)
      << a.facts.travel_heading / kDeg;
  EXPECT_GT(a.facts.travel_direction, 80.0 * kDeg);
}

TEST(ClipAnalysisTest, StandingIsStationaryWithoutSteps) {
  const ClipAnalysis a = Analyze(testing::MakeStanding(6.0));
  EXPECT_EQ(a.gait, GaitClass::kStationary) << GaitClassName(a.gait);
  EXPECT_EQ(a.step_count, 0);
  EXPECT_TRUE(a.cycles.empty());
  EXPECT_LT(a.facts.speed, 0.05f);
  EXPECT_TRUE(std::isnan(a.facts.stride));
  EXPECT_TRUE(std::isnan(a.facts.cadence));
  EXPECT_TRUE(std::isnan(a.facts.travel_direction)) << "standing still travels nowhere";
  // Both feet stand the whole clip: one contact each, from the first frame to the last.
  ASSERT_EQ(a.contacts.size(), 2u) << ContactsText(a);
  for (const FootContact& c : a.contacts) {
    EXPECT_EQ(c.first, 0);
    EXPECT_EQ(c.last, a.frame_count - 1);
  }
}

TEST(ClipAnalysisTest, TwoFootedJumpsAreJumps) {
  const ClipAnalysis a = Analyze(testing::MakeJumps(3));
  EXPECT_EQ(a.gait, GaitClass::kJump) << GaitClassName(a.gait) << " " << ContactsText(a);
  EXPECT_GT(a.max_flight_seconds, 0.35f);
  EXPECT_GT(a.facts.vertical_range, 0.2f);
}

TEST(ClipAnalysisTest, SmallHopsAreNotJumps) {
  // Feet off the ground for less than a run's flight is no jump.
  const ClipAnalysis a = Analyze(testing::MakeJumps(3, 0.15, 0.03));
  EXPECT_NE(a.gait, GaitClass::kJump) << ContactsText(a);
}

TEST(ClipAnalysisTest, ContactsAreIntervalsNotFlicker) {
  const SyntheticGait gait = testing::MakeGait(Walk(1.3));
  const ClipAnalysis a = Analyze(gait);
  // One contact per planted foot: as many contacts as the generator planted in the clip.
  int left = 0;
  for (const FootContact& c : a.contacts) left += c.foot == Side::kLeft;
  const int planted_left = static_cast<int>(gait.left_onsets.size()) +
                           (gait.left_liftoffs.size() > gait.left_onsets.size() ? 1 : 0);
  EXPECT_NEAR(left, planted_left, 1) << ContactsText(a);
  for (const FootContact& c : a.contacts) {
    if (c.first == 0 || c.last == a.frame_count - 1) continue;  // cut by the clip's ends
    EXPECT_GE(c.last - c.first + 1, 10) << ContactsText(a);
  }
}

TEST(ClipAnalysisTest, SkeletonWithoutFeetGetsNoGaitFactsButAPath) {
  const SyntheticGait gait = testing::MakeGait(Walk(1.3));
  Skeleton skeleton = gait.skeleton;
  int renamed = 0;
  for (const char* name : {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"}) {
    skeleton.joints[skeleton.FindJoint(name)].name = "paw_" + std::to_string(++renamed);
  }
  const SkeletonFeet feet = DetectFeet(skeleton);
  ASSERT_FALSE(feet.found());
  ClipAnalysis a;
  ASSERT_TRUE(AnalyzeClip(skeleton, gait.clip, feet, {}, &a).ok());
  EXPECT_EQ(a.feet, FeetSource::kNone);
  EXPECT_FALSE(a.has_gait());
  EXPECT_EQ(a.gait, GaitClass::kUnknown);
  EXPECT_NE(a.note.find("foot"), std::string::npos) << a.note;
  EXPECT_TRUE(a.contacts.empty());
  EXPECT_TRUE(std::isnan(a.facts.stride));
  EXPECT_TRUE(std::isnan(a.facts.turn_rate));
  EXPECT_NEAR(a.facts.speed, 1.3, 0.03) << "the pelvis path is still measured";
}

TEST(ClipAnalysisTest, TracksThatDisagreeAreRejected) {
  const SyntheticGait gait = testing::MakeGait(Walk(1.3));
  TrackBuffers buffers;
  ASSERT_TRUE(ExtractTracks(gait.skeleton, gait.clip, DetectFeet(gait.skeleton), &buffers).ok());
  GaitTracks tracks = buffers.tracks;
  tracks.right_foot = tracks.right_foot.first(10);
  ClipAnalysis a;
  Status status = AnalyzeTracks(tracks, {}, &a);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("right foot"), std::string::npos) << status.ToString();
  tracks = buffers.tracks;
  tracks.leg_length = 0.0f;
  status = AnalyzeTracks(tracks, {}, &a);
  EXPECT_NE(status.message().find("leg length"), std::string::npos) << status.ToString();
  tracks = buffers.tracks;
  tracks.fps = 0.0;
  EXPECT_FALSE(AnalyzeTracks(tracks, {}, &a).ok());
}

TEST(ClipAnalysisTest, AStartWalkStopClipIsFoundByItsSteadyMiddle) {
  GaitSpec spec = Walk(1.4);
  spec.seconds = 12.0;
  spec.ramp_seconds = 3.5;
  const SyntheticGait gait = testing::MakeGait(spec);
  const ClipAnalysis a = Analyze(gait);
  EXPECT_EQ(a.gait, GaitClass::kWalk);
  EXPECT_LT(a.facts.speed, 0.9 * spec.speed) << "the clip's mean includes the start and stop";
  EXPECT_LT(a.speed_min, 0.7 * spec.speed);
  EXPECT_NEAR(a.speed_max, spec.speed, 0.03 * spec.speed);
  EXPECT_NEAR(a.facts.stride, gait.stride, 0.03 * gait.stride) << "strides stay the same";

  // The clip and its cycles as index entries: a search for 1.4 m/s finds the middle.
  ClipIndex::ClipRecord clip;
  clip.id = 1;
  clip.name = "start-walk-stop";
  clip.group = "walk";
  clip.frame_count = a.frame_count;
  clip.duration = a.duration_seconds();
  clip.gait = a.gait;
  clip.analysed = true;
  clip.facts = a.facts;
  std::vector<ClipIndex::SegmentRecord> segments;
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    const GaitCycle& c = a.cycles[i];
    segments.push_back(
        {1, static_cast<int>(i), c.first, c.last, (c.last - c.first) / a.fps, c.gait, c.facts});
  }
  const ClipIndex index = ClipIndex::Build({clip}, segments);
  SearchQuery q;
  q.level = SearchLevel::kAll;
  q.targets = {{Fact::kSpeed, spec.speed, 1.0}};
  q.limit = 3;
  auto result = Search(index, q);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->hits.size(), 3u);
  const int ramp_frames = static_cast<int>(spec.ramp_seconds * spec.fps);
  const int cycle_frames = static_cast<int>(120.0 / spec.cadence * spec.fps);
  for (const SearchHit& h : result->hits) {
    EXPECT_EQ(h.kind, EntryKind::kSegment) << "a cycle matches better than the whole clip";
    EXPECT_GE(h.first_frame, ramp_frames - cycle_frames);
    EXPECT_LE(h.last_frame, a.frame_count - 1 - ramp_frames + cycle_frames);
    EXPECT_NEAR(h.facts[static_cast<int>(Fact::kSpeed)], spec.speed, 0.03 * spec.speed);
  }
}

TEST(ClipAnalysisTest, TinyClipsAnalyseWithoutError) {
  for (double seconds : {0.0, 1.0 / 30.0, 0.1}) {
    GaitSpec spec = Walk(1.3);
    spec.seconds = seconds;
    const SyntheticGait gait = testing::MakeGait(spec);
    const ClipAnalysis a = Analyze(gait);
    EXPECT_EQ(a.frame_count, gait.clip.frame_count());
    EXPECT_TRUE(std::isfinite(a.facts.speed)) << seconds;
    EXPECT_TRUE(a.cycles.empty());
  }
}

TEST(ClipAnalysisTest, GaitClassNamesRoundTrip) {
  for (int g = 0; g < kGaitClassCount; ++g) {
    auto parsed = ParseGaitClass(GaitClassName(static_cast<GaitClass>(g)));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(static_cast<int>(*parsed), g);
  }
  auto bad = ParseGaitClass("trot");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'trot'"), std::string::npos);
}

}  // namespace
}  // namespace motionkb
