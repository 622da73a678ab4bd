// Baking a scene character's schedule into frames (query/path_motion.h, docs/scene.md "How a
// plan is baked"), judged from the written frames only, as an outside viewer would: the
// pelvis's floor position is the character's position. On the sample library (data/) and on
// a few Bandai takes (skipped when ../shared/mocap is absent): a straight walk stopping on its
// point, an L path followed within the deviation bounds, walk -> run -> walk with a timed
// waypoint, foot skate per contact within the worst source contact + 1 cm, no pelvis jump, and
// the same bytes when baked twice.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/library_import.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "motion/clip_analysis.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "query/path_curve.h"
#include "query/path_motion.h"
#include "query/plan.h"
#include "query/scene_timing.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

struct TestLibrary {
  std::unique_ptr<testing::TempDir> temp;
  std::unique_ptr<Library> library;
  std::unique_ptr<ClipIndex> index;
};

// A library of `files`, imported as `./run demo` does.
std::unique_ptr<TestLibrary> Import(const std::vector<std::string>& files, const std::string& group,
                                    const std::string& pattern) {
  auto out = std::make_unique<TestLibrary>();
  out->temp = std::make_unique<testing::TempDir>();
  auto library = Library::Open(out->temp->File("plan.mkb"));
  EXPECT_TRUE(library.ok());
  if (!library.ok()) return nullptr;
  ImportOptions options;
  options.group = group;
  if (!pattern.empty()) options.name_pattern = *NamePattern::Parse(pattern);
  const ImportReport report = ImportMotionFiles(**library, files, options);
  EXPECT_EQ(report.clips, static_cast<int>(files.size()));
  out->library = std::move(library).value();
  auto index = ClipIndex::Load(*out->library);
  EXPECT_TRUE(index.ok());
  out->index = std::make_unique<ClipIndex>(std::move(index).value());
  return out;
}

SceneStretch Stretch(double x, double z, const std::string& motion) {
  SceneStretch s;
  s.to = {x, z};
  s.motion = motion;
  return s;
}

// The schedule as the timing half makes it (no synchronization: one character).
Result<CharacterSchedule> Schedule(const TestLibrary& lib, const SceneCharacter& ch) {
  Scene scene;
  scene.characters = {ch};
  std::vector<std::vector<MotionRange>> ranges(1);
  for (size_t k = 0; k < ch.path.size(); ++k) {
    const SceneStretch& s = ch.path[k];
    auto range = FindMotionRange(*lib.index, s.motion, ch.tags, StretchSpeedHint(ch, k));
    if (!range.ok()) return range.status();
    ranges[0].push_back(*range);
  }
  auto schedules = ScheduleScene(scene, ranges);
  if (!schedules.ok()) return schedules.status();
  return std::move(schedules->front());
}

struct Baked {
  CharacterSchedule schedule;
  CharacterBake bake;
  std::vector<glm::dvec2> pelvis;  // per frame, floor (x, z)
  SkateReport skate;
};

Result<Baked> Bake(const TestLibrary& lib, const SceneCharacter& ch, double fps = 30.0) {
  Baked out;
  auto schedule = Schedule(lib, ch);
  if (!schedule.ok()) return schedule.status();
  out.schedule = std::move(schedule).value();
  PathBakeJob job;
  job.character = &ch;
  job.schedule = &out.schedule;
  job.library = lib.library.get();
  job.index = lib.index.get();
  job.fps = fps;
  job.output = &out.bake;
  MOTIONKB_RETURN_IF_ERROR(job.Run());
  const Skeleton& sk = out.bake.skeleton;
  const Clip& clip = out.bake.clip;
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(sk));
  auto feet = lib.library->FeetOf(sk);
  if (!feet.ok()) return feet.status();
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * sk.joint_count());
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(sk, clip, world));
  for (int f = 0; f < clip.frame_count(); ++f) {
    const glm::vec3 p = world[static_cast<size_t>(f) * sk.joint_count() + feet->pelvis].position;
    out.pelvis.emplace_back(p.x, p.z);
  }
  ClipAnalysis analysis;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(sk, clip, *feet, {}, &analysis));
  auto skate = MeasureFootSkate(sk, clip, *feet, analysis);
  if (!skate.ok()) return skate.status();
  out.skate = std::move(skate).value();
  return out;
}

double DistanceToSegment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 d = b - a;
  const double u = std::clamp(glm::dot(p - a, d) / glm::dot(d, d), 0.0, 1.0);
  return glm::length(p - (a + u * d));
}

double DistanceToPolyline(glm::dvec2 p, const std::vector<glm::dvec2>& points) {
  double best = 1e300;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    best = std::min(best, DistanceToSegment(p, points[i], points[i + 1]));
  }
  return best;
}

// The issue's deviation: the pelvis smoothed over 1 s (a centred mean) against the polyline, on
// samples more than 1 m from the (sharp) interior corners and 0.7 m from the ends.
void Deviation(const Baked& b, const std::vector<glm::dvec2>& points, double fps, double* mean,
               double* max) {
  const int n = static_cast<int>(b.pelvis.size()), half = static_cast<int>(std::lround(fps / 2));
  double sum = 0.0;
  int counted = 0;
  *max = 0.0;
  for (int f = 0; f < n; ++f) {
    glm::dvec2 s(0.0);
    int k = 0;
    for (int g = std::max(0, f - half); g <= std::min(n - 1, f + half); ++g, ++k) s += b.pelvis[g];
    s /= k;
    bool near = glm::length(s - points.front()) < 0.7 || glm::length(s - points.back()) < 0.7;
    for (size_t i = 1; i + 1 < points.size(); ++i) {
      const glm::dvec2 in = points[i] - points[i - 1], out = points[i + 1] - points[i];
      const double turn = std::acos(
          std::clamp(glm::dot(in, out) / (glm::length(in) * glm::length(out)), -1.0, 1.0));
      if (turn > 30.0 * 3.14159265358979 / 180.0) near = near || glm::length(s - points[i]) < 1.0;
    }
    if (near) continue;
    const double d = DistanceToPolyline(s, points);
    sum += d;
    *max = std::max(*max, d);
    ++counted;
  }
  *mean = counted > 0 ? sum / counted : 0.0;
  std::printf("  deviation: mean %.3f max %.3f m over %d samples\n", *mean, *max, counted);
  EXPECT_GT(counted, fps) << "too few samples for the deviation";
}

// At rest over the last 0.5 s (< 0.1 m/s) within 0.1 m of the end point.
void ExpectStoppedOn(const Baked& b, glm::dvec2 end, double fps) {
  const int n = static_cast<int>(b.pelvis.size()), window = static_cast<int>(std::lround(fps / 2));
  ASSERT_GT(n, window);
  const double speed = glm::length(b.pelvis[n - 1] - b.pelvis[n - 1 - window]) / 0.5;
  EXPECT_LT(speed, 0.1);
  EXPECT_LT(glm::length(b.pelvis.back() - end), 0.1)
      << "ends at " << b.pelvis.back().x << ", " << b.pelvis.back().y;
}

// No pelvis jump: no frame step faster than `max_speed`.
void ExpectNoJump(const Baked& b, double fps, double max_speed) {
  double worst = 0.0;
  int at = 0;
  for (size_t f = 1; f < b.pelvis.size(); ++f) {
    const double v = glm::length(b.pelvis[f] - b.pelvis[f - 1]) * fps;
    if (v > worst) {
      worst = v;
      at = static_cast<int>(f);
    }
  }
  std::printf("  largest pelvis speed between frames %.2f m/s (frame %d)\n", worst, at);
  EXPECT_LE(worst, max_speed) << "pelvis step at frame " << at;
}

std::string Contacts(const SkateReport& skate) {
  std::string out;
  for (const ContactSkate& c : skate.per_contact) {
    out += (c.foot == Side::kLeft ? "L" : "R") + std::to_string(c.first) + "-" +
           std::to_string(c.last) + ":" + std::to_string(c.cm) + " ";
  }
  return out;
}

void ExpectSkateWithinSources(const Baked& b) {
  for (const PlannedSegment& s : b.bake.segments) {
    std::printf("  segment %s %s frames %d-%d clip %lld at %.2f m/s\n", s.kind.c_str(),
                s.motion.c_str(), s.first_frame, s.last_frame,
                static_cast<long long>(s.clip_ids.empty() ? 0 : s.clip_ids[0]), s.speed);
  }
  for (const std::string& w : b.bake.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf(
      "  skate per contact: mean %.2f max %.2f cm over %d contacts (worst source contact "
      "%.2f cm); %d frames\n",
      b.skate.mean_cm, b.skate.max_cm, b.skate.contacts, b.bake.worst_source_contact_cm,
      b.bake.clip.frame_count());
  EXPECT_GT(b.skate.contacts, 2);
  EXPECT_LE(b.skate.max_cm, b.bake.worst_source_contact_cm + 1.0)
      << "mean " << b.skate.mean_cm << " cm over " << b.skate.contacts << " contacts; "
      << Contacts(b.skate);
}

// The closest approach of the raw pelvis to `point`, and its frame.
int ClosestFrame(const Baked& b, glm::dvec2 point, double* distance) {
  int best = 0;
  for (size_t f = 0; f < b.pelvis.size(); ++f) {
    if (glm::length(b.pelvis[f] - point) < glm::length(b.pelvis[best] - point)) {
      best = static_cast<int>(f);
    }
  }
  *distance = glm::length(b.pelvis[best] - point);
  std::printf("  closest approach %.3f m at %.3f s\n", *distance, best / 30.0);
  return best;
}

// Walk 0..4 m, run 4..12 m (passing (0, 12) at `asked`), walk 12..16 m and stop: the timed
// waypoint's closest approach within 0.15 m at the asked time +-1 frame, two crossfades (walk
// to run, run to walk), at rest on the end, no pelvis faster than `max_speed`, skate in bounds.
void ExpectWalkRunWalk(const Baked& b, double asked, double max_speed) {
  double closest = 0.0;
  const int frame = ClosestFrame(b, {0, 12}, &closest);
  EXPECT_LE(closest, 0.15);
  EXPECT_NEAR(frame / 30.0, asked, 1.0 / 30.0 + 1e-9);
  ExpectStoppedOn(b, {0, 16}, 30.0);
  ExpectNoJump(b, 30.0, max_speed);
  ExpectSkateWithinSources(b);
  int transitions = 0;
  for (const PlannedSegment& s : b.bake.segments) transitions += s.kind == "transition" ? 1 : 0;
  EXPECT_EQ(transitions, 2);
}

// At rest within 0.1 m of `point` over the whole first wait.
void ExpectRestsDuringTheWait(const Baked& b, glm::dvec2 point) {
  const StretchSchedule& first = b.schedule.stretches[0];
  ASSERT_GE(first.leave - first.arrive, 2.0 - 1e-9);
  for (int f = static_cast<int>(std::ceil(first.arrive * 30.0));
       f <= static_cast<int>(std::floor(first.leave * 30.0)); ++f) {
    EXPECT_LT(glm::length(b.pelvis[f] - point), 0.1) << "frame " << f;
  }
}

bool SameBytes(const Clip& a, const Clip& b) {
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::equal(reinterpret_cast<const char*>(x.data()),
                                              reinterpret_cast<const char*>(x.data() + x.size()),
                                              reinterpret_cast<const char*>(y.data()));
  };
  return same(a.root_positions, b.root_positions) && same(a.rotations, b.rotations) &&
         same(a.translations, b.translations);
}

// --- the sample library -------------------------------------------------------------------

class SamplePlanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<std::string> files;
    for (const char* name :
         {"walk_neutral.json", "walk_slow.json", "walk_fast.json", "run_neutral.json"}) {
      files.push_back((testing::SourceDir() / "data" / name).string());
    }
    lib_ = Import(files, "", "").release();
  }
  static void TearDownTestSuite() {
    delete lib_;
    lib_ = nullptr;
  }
  static SceneCharacter Character(std::vector<SceneStretch> path) {
    SceneCharacter ch;
    ch.name = "A";
    ch.path = std::move(path);
    return ch;
  }
  static TestLibrary* lib_;
};
TestLibrary* SamplePlanTest::lib_ = nullptr;

constexpr const char* kSampleWalk = "samples/locomotion";

TEST_F(SamplePlanTest, StraightWalkStopsOnItsPointAndBakesTheSameBytesTwice) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 6, kSampleWalk)});
  ch.path[0].speed = 1.3;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectStoppedOn(*b, {0, 6}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  ExpectSkateWithinSources(*b);
  // It leaves when scheduled and stands before: frame 0 is scene time 0 at the start point.
  EXPECT_LT(glm::length(b->pelvis.front()), 0.1);
  // States every second, stretch and motion named.
  ASSERT_GE(b->bake.states.size(), 5u);
  EXPECT_EQ(b->bake.states[2].motion, kSampleWalk);
  EXPECT_NEAR(b->bake.states[2].time, 2.0, 1e-9);
  EXPECT_EQ(b->bake.states.back().motion, "stand");
  auto again = Bake(*lib_, ch);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(SameBytes(b->bake.clip, again->bake.clip));
}

TEST_F(SamplePlanTest, LPathFollowedWithinTheDeviationBounds) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 5, kSampleWalk), Stretch(5, 5, kSampleWalk)});
  ch.path[0].speed = ch.path[1].speed = 1.3;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  double mean = 0.0, max = 0.0;
  Deviation(*b, {{0, 0}, {0, 5}, {5, 5}}, 30.0, &mean, &max);
  EXPECT_LE(mean, 0.05);
  EXPECT_LE(max, 0.15);
  // The corner is cut by at most 0.3 m.
  double corner = 0.0;
  ClosestFrame(*b, {0, 5}, &corner);
  EXPECT_LE(corner, 0.3 + 0.05);
  ExpectStoppedOn(*b, {5, 5}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  ExpectSkateWithinSources(*b);
}

TEST_F(SamplePlanTest, WalkRunWalkPassesItsTimedWaypointOnTime) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character(
      {Stretch(0, 4, kSampleWalk), Stretch(0, 12, kSampleWalk), Stretch(0, 16, kSampleWalk)});
  ch.path[0].speed = 1.3;
  ch.path[1].speed = 2.9;
  ch.path[2].speed = 1.3;
  auto plain = Schedule(*lib_, ch);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  // Ask the run's end a little later than the speeds alone would reach it.
  ch.path[1].speed.reset();
  ch.path[1].arrive_at = plain->stretches[1].arrive + 0.2;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectWalkRunWalk(*b, *ch.path[1].arrive_at, 4.5);
}

TEST_F(SamplePlanTest, AScheduleThatDoesNotMatchThePathIsRefusedNamingTheCharacter) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 6, kSampleWalk)});
  CharacterSchedule schedule;  // no stretches
  CharacterBake out;
  PathBakeJob job;
  job.character = &ch;
  job.schedule = &schedule;
  job.library = lib_->library.get();
  job.index = lib_->index.get();
  job.output = &out;
  const Status s = job.Run();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("character 'A'"), std::string::npos) << s.message();
  ch.path[0].motion = "samples/none";
  auto missing = Bake(*lib_, ch);
  EXPECT_FALSE(missing.ok());
}

// end = continue: it passes its last point at speed and goes on along the last stretch.
TEST_F(SamplePlanTest, ContinuePassesTheLastPointMoving) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 6, kSampleWalk)});
  ch.path[0].speed = 1.3;
  ch.end = SceneCharacter::End::kContinue;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  double closest = 0.0;
  const int frame = ClosestFrame(*b, {0, 6}, &closest);
  EXPECT_LE(closest, 0.15);
  ASSERT_GT(frame, 0);
  ASSERT_LT(frame + 1, static_cast<int>(b->pelvis.size()));
  const double speed = glm::length(b->pelvis[frame + 1] - b->pelvis[frame - 1]) * 15.0;
  std::printf("  passes the end at %.2f m/s, ends at z = %.2f\n", speed, b->pelvis.back().y);
  EXPECT_GT(speed, 0.8);
  EXPECT_GT(b->pelvis.back().y, 6.5);
  EXPECT_LT(std::abs(b->pelvis.back().x), 0.15);
  ExpectNoJump(*b, 30.0, 3.0);
}

// Turning back without a rest: baked (finite frames, no pelvis jump) and warned of.
TEST_F(SamplePlanTest, TurningBackWithoutARestIsBakedAndWarnedOf) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 3, kSampleWalk), Stretch(0, 0.5, kSampleWalk)});
  ch.path[0].speed = ch.path[1].speed = 1.3;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  bool warned = false;
  for (const std::string& w : b->bake.warnings)
    warned = warned || w.find("waypoint 0 turns 180") != std::string::npos;
  EXPECT_TRUE(warned);
  ExpectStoppedOn(*b, {0, 0.5}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
}

// An S curve drawn as a dense polyline (every 0.25 m, no corner near 30 degrees): followed
// everywhere within the deviation bounds.
TEST_F(SamplePlanTest, DenseSCurveFollowedWithinTheDeviationBounds) {
  ASSERT_NE(lib_, nullptr);
  std::vector<SceneStretch> path;
  std::vector<glm::dvec2> drawn = {{0, 0}};
  for (int i = 1; i <= 40; ++i) {
    const double z = 0.25 * i;
    const glm::dvec2 p(0.8 * std::sin(z * 2.0 * 3.14159265358979 / 10.0), z);
    path.push_back(Stretch(p.x, p.y, kSampleWalk));
    path.back().speed = 1.3;
    drawn.push_back(p);
  }
  auto b = Bake(*lib_, Character(path));
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  double mean = 0.0, max = 0.0;
  Deviation(*b, drawn, 30.0, &mean, &max);
  EXPECT_LE(mean, 0.05);
  EXPECT_LE(max, 0.15);
  ExpectStoppedOn(*b, drawn.back(), 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  ExpectSkateWithinSources(*b);
}

// A wait on a straight path: at rest on the point for the wait, then on; skate in bounds.
TEST_F(SamplePlanTest, WaitRestsOnThePointThenGoesOn) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 3, kSampleWalk), Stretch(0, 6, kSampleWalk)});
  ch.path[0].speed = ch.path[1].speed = 1.3;
  ch.path[0].wait = 2.0;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectRestsDuringTheWait(*b, {0, 3});
  ExpectStoppedOn(*b, {0, 6}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  ExpectSkateWithinSources(*b);
}

// A wait at a right-angle corner: at rest on the point, turning standing, then on. Turning
// standing is not stepped yet: the planted legs twist as the body turns, and where they cannot
// (the knee's pace is limited) the standing feet slide. The moving contacts keep the bound;
// the standing ones are held to 6 cm (measured 5.0 cm with main's knee pace limit).
TEST_F(SamplePlanTest, WaitAtACornerTurnsStandingOnThePoint) {
  ASSERT_NE(lib_, nullptr);
  SceneCharacter ch = Character({Stretch(0, 3, kSampleWalk), Stretch(3, 3, kSampleWalk)});
  ch.path[0].speed = ch.path[1].speed = 1.3;
  ch.path[0].wait = 2.0;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectRestsDuringTheWait(*b, {0, 3});
  ExpectStoppedOn(*b, {3, 3}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  const StretchSchedule& first = b->schedule.stretches[0];
  for (const ContactSkate& contact : b->skate.per_contact) {
    const bool standing =
        contact.last >= first.arrive * 30.0 && contact.first <= first.leave * 30.0;
    std::printf("  %s contact %d-%d: %.2f cm\n", standing ? "standing" : "moving", contact.first,
                contact.last, contact.cm);
    EXPECT_LE(contact.cm, standing ? 6.0 : b->bake.worst_source_contact_cm + 1.0)
        << (standing ? "standing" : "moving") << " contact " << contact.first << "-"
        << contact.last;
  }
}

// The whole plan (PlanJob): two characters arriving together from 5 m and 9 m, judged from
// the written frames; planned twice, the same bytes.
TEST_F(SamplePlanTest, PlanArrivesTogetherFromFiveAndNineMetresAndIsDeterministic) {
  ASSERT_NE(lib_, nullptr);
  Scene scene;
  SceneCharacter a = Character({Stretch(0, 5, kSampleWalk)});
  SceneCharacter b = Character({Stretch(2, 5, kSampleWalk)});
  b.name = "B";
  b.start_position = {2, -4};
  scene.characters = {a, b};
  scene.sync = {ArriveTogether{{{"A", 0}, {"B", 0}}}};
  PlanResult result;
  PlanJob job{&scene, lib_->library.get(), lib_->index.get(), {}, &result};
  const Status run = job.Run();
  ASSERT_TRUE(run.ok()) << run.ToString();
  ASSERT_EQ(result.characters.size(), 2u);
  const CharacterPlan& pa = result.characters[0];
  const CharacterPlan& pb = result.characters[1];
  EXPECT_EQ(pa.clip.frame_count(), pb.clip.frame_count());
  ASSERT_EQ(pa.waypoints.size(), 1u);
  ASSERT_EQ(pb.waypoints.size(), 1u);
  std::printf("  arrivals %.3f and %.3f s (closest %.3f, %.3f m)\n", pa.waypoints[0].achieved_time,
              pb.waypoints[0].achieved_time, pa.waypoints[0].closest_distance,
              pb.waypoints[0].closest_distance);
  for (const std::string& line : result.sync_errors) std::printf("  %s\n", line.c_str());
  EXPECT_LE(std::abs(pa.waypoints[0].achieved_time - pb.waypoints[0].achieved_time),
            1.0 / scene.fps + 1e-9);
  EXPECT_TRUE(pa.stopped);
  EXPECT_TRUE(pb.stopped);
  EXPECT_LE(pa.skate.max_cm, pa.worst_source_skate_cm + 1.0);
  EXPECT_LE(pb.skate.max_cm, pb.worst_source_skate_cm + 1.0);
  for (const CharacterPlan* p : {&pa, &pb}) {
    std::printf(
        "  %s viewer: facing vs travel median %.1f deg (sources %.1f), worst joint step "
        "excess %.1f deg, %zu warnings\n",
        p->name.c_str(), p->viewer.result.facing.median_rad * 57.2958,
        p->viewer.sources_facing_median_rad * 57.2958, p->viewer.worst_joint_excess_rad * 57.2958,
        p->viewer.warnings.size());
    for (const std::string& w : p->viewer.warnings) std::printf("    %s\n", w.c_str());
    EXPECT_GT(p->viewer.result.facing.frames, 0);
  }
  ASSERT_EQ(result.pairs.size(), 1u);
  EXPECT_GE(result.pairs[0].closest, 0.5);
  ASSERT_EQ(result.sync_errors.size(), 1u);
  EXPECT_NE(result.sync_errors[0].find("arrive_together"), std::string::npos);
  PlanResult again;
  PlanJob twice{&scene, lib_->library.get(), lib_->index.get(), {}, &again};
  ASSERT_TRUE(twice.Run().ok());
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_TRUE(SameBytes(result.characters[c].clip, again.characters[c].clip)) << c;
  }
}

// The hips' facing (forward = (left hip - right hip) x up) at a plan's last frame.
double LastFacing(const TestLibrary& lib, const CharacterPlan& plan) {
  auto feet = lib.library->FeetOf(plan.skeleton);
  EXPECT_TRUE(feet.ok());
  if (!feet.ok()) return 0.0;
  const Clip& clip = plan.clip;
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) *
                                    plan.skeleton.joint_count());
  EXPECT_TRUE(ComputeWorldPoses(plan.skeleton, clip, world).ok());
  const size_t last = static_cast<size_t>(clip.frame_count() - 1) * plan.skeleton.joint_count();
  const glm::vec3 across =
      world[last + feet->left.hip].position - world[last + feet->right.hip].position;
  const glm::vec3 forward = glm::cross(across, glm::vec3(0, 1, 0));
  return std::atan2(forward.x, forward.z);
}

// A meeting: both come to rest 1.2 m apart, facing each other, on the line of their approach.
TEST_F(SamplePlanTest, PlanMeetingEndsAtRestFacingEachOtherAtTheDistance) {
  ASSERT_NE(lib_, nullptr);
  Scene scene;
  SceneCharacter a = Character({Stretch(0, 5, kSampleWalk)});
  SceneCharacter b = Character({Stretch(0, 5, kSampleWalk)});
  b.name = "B";
  b.start_position = {0, 10};
  b.start_heading = 3.14159265358979;
  scene.characters = {a, b};
  Meet meet;
  meet.characters = {"A", "B"};
  meet.at = {0, 5};
  meet.distance = 1.2;
  scene.sync = {meet};
  PlanResult result;
  PlanJob job{&scene, lib_->library.get(), lib_->index.get(), {}, &result};
  const Status run = job.Run();
  ASSERT_TRUE(run.ok()) << run.ToString();
  const CharacterPlan& pa = result.characters[0];
  const CharacterPlan& pb = result.characters[1];
  EXPECT_TRUE(pa.stopped);
  EXPECT_TRUE(pb.stopped);
  const CharacterState& ea = pa.states.back();
  const CharacterState& eb = pb.states.back();
  const double apart = glm::length(ea.position - eb.position);
  std::printf("  at rest %.3f m apart, headings %.1f and %.1f deg\n", apart, ea.heading * 57.2958,
              eb.heading * 57.2958);
  EXPECT_NEAR(apart, 1.2, 0.1);
  // Facing each other, by the hips of the last frames: A faces +Z (towards B), B faces -Z.
  const double fa = LastFacing(*lib_, pa), fb = LastFacing(*lib_, pb);
  std::printf("  hips facing %.1f and %.1f deg\n", fa * 57.2958, fb * 57.2958);
  EXPECT_LT(std::abs(HeadingDifference(fa, 0.0)), 0.2);
  EXPECT_LT(std::abs(HeadingDifference(fb, 3.14159265358979)), 0.2);
  for (const std::string& line : result.sync_errors) std::printf("  %s\n", line.c_str());
}

TEST_F(SamplePlanTest, PlanRefusesAnUnknownMotionTypeNamingTheFieldAndLeavesTheOutput) {
  ASSERT_NE(lib_, nullptr);
  Scene scene;
  scene.characters = {Character({Stretch(0, 5, kSampleWalk), Stretch(3, 5, "samples/none")})};
  PlanResult result;
  result.warnings = {"untouched"};
  PlanJob job{&scene, lib_->library.get(), lib_->index.get(), {}, &result};
  const Status run = job.Run();
  EXPECT_EQ(run.code(), StatusCode::kNotFound);
  EXPECT_NE(run.message().find("characters[0].path[1].motion"), std::string::npos) << run.message();
  EXPECT_EQ(result.warnings, std::vector<std::string>{"untouched"});
  PlanJob empty{nullptr, lib_->library.get(), lib_->index.get(), {}, &result};
  EXPECT_EQ(empty.Validate().code(), StatusCode::kInvalidArgument);
}

// --- Bandai ---------------------------------------------------------------------------------

class BandaiPlanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto dir = testing::BandaiDir();
    if (!dir) return;
    fs::path bandai = *dir;
    if (fs::exists(bandai / "bandai-namco-1")) bandai /= "bandai-namco-1";
    std::vector<std::string> files;
    for (const char* name : {"walk_normal_001", "walk_normal_002", "run_normal_001",
                             "run_active_001", "run_happy_001"}) {
      files.push_back((bandai / ("dataset-1_" + std::string(name) + ".bvh")).string());
    }
    lib_ = Import(files, "bandai", "dataset-1_{group}_{style}_{_}").release();
  }
  static void TearDownTestSuite() {
    delete lib_;
    lib_ = nullptr;
  }
  void SetUp() override {
    if (lib_ == nullptr) GTEST_SKIP() << testing::MocapSkipMessage();
  }
  static SceneCharacter Character(std::vector<SceneStretch> path) {
    SceneCharacter ch;
    ch.name = "B";
    ch.path = std::move(path);
    return ch;
  }
  static TestLibrary* lib_;
};
TestLibrary* BandaiPlanTest::lib_ = nullptr;

TEST_F(BandaiPlanTest, StraightWalkStopsOnItsPoint) {
  auto b = Bake(*lib_, Character({Stretch(0, 6, "bandai/walk")}));
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectStoppedOn(*b, {0, 6}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  ExpectSkateWithinSources(*b);
}

TEST_F(BandaiPlanTest, LPathFollowedWithinTheDeviationBounds) {
  auto b = Bake(*lib_, Character({Stretch(0, 5, "bandai/walk"), Stretch(-5, 5, "bandai/walk")}));
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  double mean = 0.0, max = 0.0;
  Deviation(*b, {{0, 0}, {0, 5}, {-5, 5}}, 30.0, &mean, &max);
  EXPECT_LE(mean, 0.05);
  EXPECT_LE(max, 0.15);
  ExpectStoppedOn(*b, {-5, 5}, 30.0);
  ExpectNoJump(*b, 30.0, 3.0);
  ExpectSkateWithinSources(*b);
  auto again =
      Bake(*lib_, Character({Stretch(0, 5, "bandai/walk"), Stretch(-5, 5, "bandai/walk")}));
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(SameBytes(b->bake.clip, again->bake.clip));
}

TEST_F(BandaiPlanTest, WalkRunWalkPassesItsTimedWaypointOnTime) {
  SceneCharacter ch = Character(
      {Stretch(0, 4, "bandai/walk"), Stretch(0, 12, "bandai/run"), Stretch(0, 16, "bandai/walk")});
  auto plain = Schedule(*lib_, ch);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  ch.path[1].arrive_at = plain->stretches[1].arrive + 0.2;
  auto b = Bake(*lib_, ch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectWalkRunWalk(*b, *ch.path[1].arrive_at, 6.0);
}

// A plan bounded as one request: a waypoint asked a million years away is refused naming the
// limit before any frame is made (not an integer overflow), and the characters' frames count
// together against the samples limit.
TEST_F(SamplePlanTest, APlanPastTheWorkLimitsIsRefusedNamingTheLimit) {
  ASSERT_NE(lib_, nullptr);
  Scene far;
  SceneCharacter a = Character({Stretch(0, 5, kSampleWalk)});
  a.path[0].arrive_at = 3.2e13;
  far.characters = {a};
  PlanResult result;
  const Status too_far = PlanJob{&far, lib_->library.get(), lib_->index.get(), {}, &result}.Run();
  EXPECT_EQ(too_far.code(), StatusCode::kInvalidArgument) << too_far.ToString();
  EXPECT_NE(too_far.message().find("--max-frames"), std::string::npos) << too_far.message();
  EXPECT_TRUE(result.characters.empty()) << "nothing half-done";

  Scene two;
  SceneCharacter b = Character({Stretch(2, 5, kSampleWalk)});
  b.name = "B";
  b.start_position = {2, 0};
  two.characters = {Character({Stretch(0, 5, kSampleWalk)}), b};
  PlanResult alone;
  const Status plain = PlanJob{&two, lib_->library.get(), lib_->index.get(), {}, &alone}.Run();
  ASSERT_TRUE(plain.ok()) << plain.ToString();
  const int64_t frames = alone.characters[0].clip.frame_count();
  const int64_t joints = alone.characters[0].skeleton.joint_count();
  // Room for one character's frames x joints but not for both.
  WorkLimits limits;
  limits.max_samples = frames * joints + frames * joints / 2;
  PlanResult bounded;
  const Status both = PlanJob{&two, lib_->library.get(), lib_->index.get(), limits, &bounded}.Run();
  EXPECT_EQ(both.code(), StatusCode::kInvalidArgument) << both.ToString();
  EXPECT_NE(both.message().find("all together"), std::string::npos) << both.message();
  EXPECT_TRUE(bounded.characters.empty());
}

}  // namespace
}  // namespace motionkb
