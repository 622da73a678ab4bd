// Synthesis on takes nobody tuned for (issue 11, item 1): sources recorded crossing the room in
// other directions (turned at joint 0, or at the joint carrying the motion below a static root
// as a capture system writes it) and sources whose body faces away from their travel (backward
// and sideways walks). The output is judged from its frames as a viewer would, against the
// cycles it was made from: the body's facing follows its travel as closely as the sources'
// (median |facing - travel| within 10 degrees of theirs), no joint's rotation steps more per
// frame than the sources' largest plus 5 degrees, the pelvis never jumps along the floor, and
// the synthesis's own summary agrees (no warnings).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "app/library_import.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "query/synthesis.h"
#include "tests/support/clip_variants.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPi = std::numbers::pi;

double Wrap(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// The pelvis's floor positions and the hips' facing per frame, from forward kinematics.
struct Track {
  std::vector<glm::vec3> pelvis;
  std::vector<double> facing;
};

Track TrackOf(const Skeleton& skeleton, const Clip& clip) {
  const SkeletonFeet feet = DetectFeet(skeleton);
  EXPECT_TRUE(feet.found()) << feet.note;
  const int joints = skeleton.joint_count();
  std::vector<JointTransform> world(joints);
  Track t;
  for (int f = 0; f < clip.frame_count(); ++f) {
    EXPECT_TRUE(ComputeWorldPose(skeleton, clip, f, world).ok());
    t.pelvis.push_back(world[feet.pelvis].position);
    const glm::vec3 across = world[feet.left.hip].position - world[feet.right.hip].position;
    t.facing.push_back(std::atan2(-static_cast<double>(across.z), static_cast<double>(across.x)));
  }
  return t;
}

double MaxFloorStep(const Track& t, int first, int last) {
  double step = 0.0;
  for (int f = first + 1; f <= last; ++f) {
    const glm::vec3 d = t.pelvis[f] - t.pelvis[f - 1];
    step = std::max(step, std::hypot(static_cast<double>(d.x), static_cast<double>(d.z)));
  }
  return step;
}

// "facing every 6 frames: -3 163 10 ..." relative to the first frame's, as the issue printed it.
std::string FacingSamples(const Track& t) {
  std::string text;
  for (size_t f = 0; f < t.facing.size(); f += 6) {
    text += std::to_string(static_cast<int>(std::lround(Wrap(t.facing[f] - t.facing[0]) / kDeg)));
    text += ' ';
  }
  return text;
}

// A library with the variants, one skeleton record per rig.
class VariantSynthesisTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    temp_ = new testing::TempDir;
    auto library = Library::Open(temp_->File("variants.mkb"));
    ASSERT_TRUE(library.ok());
    library_ = library->release();
    AddSynthetic();
    AddPerformers();
    if (auto dir = testing::BandaiDir()) AddBandai(*dir);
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

  static void Put(Clip clip, int64_t skeleton_id, const std::string& group,
                  const std::string& name) {
    clip.id = 0;
    clip.name = name;
    clip.group = group;
    clip.skeleton_id = skeleton_id;
    auto put = library_->PutClip(clip);
    ASSERT_TRUE(put.ok()) << name << ": " << put.status().ToString();
  }

  // Synthetic walks forward, backward and sideways at three speeds, each once as made and once
  // turned (alternately at joint 0 and, on the static-root rig, at the carrying joint).
  static void AddSynthetic() {
    testing::GaitSpec spec;
    auto humanoid = library_->PutSkeleton(testing::SyntheticHumanoid(spec));
    ASSERT_TRUE(humanoid.ok());
    const testing::SyntheticGait probe = testing::MakeGait(spec);
    const testing::ClipVariant rooted_probe = testing::WithStaticRoot(probe.skeleton, probe.clip);
    auto rooted = library_->PutSkeleton(rooted_probe.skeleton);
    ASSERT_TRUE(rooted.ok());
    struct Kind {
      const char* group;
      double travel;
    };
    const double angles[] = {kPi, 0.5 * kPi, 37.0 * kDeg, -100.0 * kDeg};
    int n = 0;
    for (const Kind kind : {Kind{"forward", 0.0}, Kind{"backward", kPi}, Kind{"left", 0.5 * kPi}}) {
      for (double speed : {0.9, 1.2, 1.5}) {
        spec.speed = speed;
        spec.cadence = 80.0 + 30.0 * speed;
        spec.travel_direction = kind.travel;
        spec.initial_heading = 0.3 * n;
        const testing::SyntheticGait gait = testing::MakeGait(spec);
        const double angle = angles[n % 4];
        const glm::vec3 shift(1.5f * n, 0.0f, -2.0f * n);
        const std::string name = std::string(kind.group) + "-" + std::to_string(n++);
        const std::string group = std::string("synthetic/") + kind.group;
        Put(gait.clip, *humanoid, group, name);
        Put(testing::RotatedAboutVertical(gait.skeleton, gait.clip, angle, shift).clip, *humanoid,
            group, name + "-turned");
        // The static-root rig: as made, and turned at the carrier (Hips, joint 1).
        const testing::ClipVariant r = testing::WithStaticRoot(gait.skeleton, gait.clip);
        Put(r.clip, *rooted, group + "-rooted", name + "-rooted");
        Put(testing::RotatedAtCarrier(r.skeleton, r.clip, angle, shift, 1).clip, *rooted,
            group + "-rooted", name + "-rooted-turned");
      }
    }
  }

  // Two performers of one rig (issue 11, item 4 for synthesis): the synthetic humanoid and a
  // second skeleton record of the same joints 12% longer in every bone, walking at speeds
  // between each other's (group synthetic/performers).
  static void AddPerformers() {
    testing::GaitSpec spec;
    spec.scale = 1.12;
    auto tall = library_->PutSkeleton(testing::SyntheticHumanoid(spec));
    ASSERT_TRUE(tall.ok());
    spec.scale = 1.0;
    auto plain = library_->PutSkeleton(testing::SyntheticHumanoid(spec));
    ASSERT_TRUE(plain.ok());
    ASSERT_NE(*tall, *plain) << "two skeleton records";
    struct Walk {
      double speed, scale;
      int64_t skeleton;
    };
    int n = 0;
    for (const Walk w : {Walk{0.9, 1.0, *plain}, Walk{1.2, 1.12, *tall}, Walk{1.35, 1.12, *tall},
                         Walk{1.5, 1.0, *plain}}) {
      spec.speed = w.speed;
      spec.cadence = 80.0 + 30.0 * w.speed;
      spec.scale = w.scale;
      spec.initial_heading = 0.4 * n;
      Put(testing::MakeGait(spec).clip, w.skeleton, "synthetic/performers",
          "performer-" + std::to_string(n++));
    }
  }

  // The Bandai walks, runs, backward and sideways walks as recorded (group bandai/...), and
  // the same takes with every second one turned: "flipped/..." 180 degrees at the carrier
  // (Hips), the reproducer; "turned/..." by 90, 180, 37 degrees at joint 0 or at the
  // carrier, and moved.
  static void AddBandai(const std::filesystem::path& dir) {
    std::vector<std::string> files;
    for (const std::string& f : CollectMotionFiles({dir.string()})) {
      const std::string stem = std::filesystem::path(f).stem().string();
      for (const char* kind : {"_walk_", "_run_", "_walk-back_", "_walk-left_"}) {
        if (stem.find(kind) != std::string::npos) files.push_back(f);
      }
    }
    ImportOptions options;
    options.group = "bandai";
    options.name_pattern = *NamePattern::Parse("dataset-1_{group}_{style}_{_}");
    const ImportReport report = ImportMotionFiles(*library_, files, options);
    ASSERT_EQ(report.clips, 75);
    bandai_ = true;
    auto clips = library_->ListClips();
    ASSERT_TRUE(clips.ok());
    const double angles[] = {90.0 * kDeg, 180.0 * kDeg, 37.0 * kDeg, -125.0 * kDeg};
    int n = 0;
    for (const ClipInfo& info : *clips) {
      if (info.group.rfind("bandai/", 0) != 0) continue;
      const std::string kind = info.group.substr(7);
      auto clip = library_->ReadClip(info.id);
      ASSERT_TRUE(clip.ok());
      auto skeleton = library_->GetSkeleton(clip->skeleton_id);
      ASSERT_TRUE(skeleton.ok());
      clip->tags = info.tags;
      const glm::vec3 shift(0.7f * (n % 5), 0.0f, 3.0f - 1.1f * (n % 7));
      const bool odd = n % 2 == 1;
      Clip flipped = odd ? testing::RotatedAtCarrier(*skeleton, *clip, kPi, shift, 1).clip : *clip;
      Put(std::move(flipped), clip->skeleton_id, "flipped/" + kind,
          clip->name + (odd ? "-flipped" : "-f-as-recorded"));
      const double angle = angles[n % 4];
      Clip turned = n % 3 == 0 ? *clip
                    : n % 3 == 1
                        ? testing::RotatedAboutVertical(*skeleton, *clip, angle, shift).clip
                        : testing::RotatedAtCarrier(*skeleton, *clip, angle, shift, 1).clip;
      Put(std::move(turned), clip->skeleton_id, "turned/" + kind,
          clip->name + (n % 3 == 0 ? "-t-as-recorded"
                        : n % 3 == 1
                            ? "-turned-" + std::to_string(std::lround(angle / kDeg))
                            : "-turned-hips-" + std::to_string(std::lround(angle / kDeg))));
      ++n;
    }
  }

  struct Judged {
    double facing_median = 0.0, sources_facing_median = 0.0;
    double facing_p95 = 0.0, sources_facing_max = 0.0;
    double worst_step_excess = 0.0;  // rad: the joint whose step exceeds its sources' the most
    std::string worst_joint;
    double floor_step = 0.0, sources_floor_step = 0.0;  // m per frame (at the result's rate)
    std::string facing_samples;
    std::vector<std::string> summary_warnings;  // the synthesis's own (SynthesisResult::viewer)
  };

  // Synthesizes and judges the output against its sources, from the frames.
  static Judged Run(const std::string& type, double speed, const std::string& tag_style = "",
                    int max_sources = 3) {
    SynthesisRequest request;
    request.types = {type};
    if (!tag_style.empty()) request.tags = {{"style", tag_style}};
    request.speed = speed;
    request.duration = 4.0;
    request.max_sources = max_sources;
    auto r = Synthesize(*library_, *index_, request);
    EXPECT_TRUE(r.ok()) << type << " at " << speed << ": " << r.status().ToString();
    Judged j;
    if (!r.ok()) return j;
    EXPECT_TRUE(r->clip.Validate(r->skeleton).ok());

    const SkeletonFeet feet = DetectFeet(r->skeleton);
    auto out = MeasureBodyMotion(r->skeleton, r->clip, feet);
    EXPECT_TRUE(out.ok());
    if (!out.ok()) return j;
    const Track track = TrackOf(r->skeleton, r->clip);
    j.facing_samples = FacingSamples(track);
    j.facing_median = out->facing.median_rad;
    j.facing_p95 = out->facing.p95_rad;
    j.floor_step = MaxFloorStep(track, 0, r->clip.frame_count() - 1);
    std::vector<double> source_steps(r->skeleton.joint_count(), 0.0);
    std::string names;
    for (const WeightedSegment& s : r->sources) {
      names += " " + s.clip_name.substr(std::min<size_t>(10, s.clip_name.size()));
      auto clip = library_->ReadClip(s.clip_id);
      EXPECT_TRUE(clip.ok());
      auto skeleton = library_->GetSkeleton(clip->skeleton_id);
      EXPECT_TRUE(skeleton.ok());
      auto m =
          MeasureBodyMotion(*skeleton, *clip, DetectFeet(*skeleton), s.first_frame, s.last_frame);
      EXPECT_TRUE(m.ok());
      const double rate = clip->fps / r->clip.fps;
      j.sources_facing_median += s.weight * m->facing.median_rad;
      j.sources_facing_max = std::max(j.sources_facing_max, m->facing.max_rad);
      for (size_t k = 0; k < source_steps.size(); ++k) {
        source_steps[k] = std::max(source_steps[k], m->joint_steps[k] * rate);
      }
      j.sources_floor_step =
          std::max(j.sources_floor_step,
                   MaxFloorStep(TrackOf(*skeleton, *clip), s.first_frame, s.last_frame) * rate);
    }
    j.summary_warnings = r->viewer.warnings;
    j.worst_step_excess = -1e9;
    for (size_t k = 0; k < source_steps.size(); ++k) {
      const double excess = out->joint_steps[k] - source_steps[k];
      if (excess > j.worst_step_excess) {
        j.worst_step_excess = excess;
        j.worst_joint = r->skeleton.joints[k].name;
      }
    }
    std::printf(
        "%s at %.2f m/s%s%s from %zu: |facing - travel| median %.1f deg (sources %.1f), p95 "
        "%.1f (sources' max %.1f); worst joint step %s %+.1f deg over the sources'; pelvis "
        "floor step %.3f m (sources %.3f)\n  sources:%s\n  facing every 6 frames: %s\n",
        type.c_str(), speed, tag_style.empty() ? "" : " style=", tag_style.c_str(),
        r->sources.size(), j.facing_median / kDeg, j.sources_facing_median / kDeg,
        j.facing_p95 / kDeg, j.sources_facing_max / kDeg, j.worst_joint.c_str(),
        j.worst_step_excess / kDeg, j.floor_step, j.sources_floor_step, names.c_str(),
        j.facing_samples.c_str());
    return j;
  }

  // The bounds.
  static void ExpectLikeItsSources(const Judged& j, const std::string& what) {
    EXPECT_NEAR(j.facing_median, j.sources_facing_median, 10.0 * kDeg) << what;
    EXPECT_LE(j.facing_p95, j.sources_facing_max + 10.0 * kDeg) << what;
    EXPECT_LE(j.worst_step_excess, 5.0 * kDeg) << what << ": joint " << j.worst_joint;
    EXPECT_LE(j.floor_step, j.sources_floor_step + 0.02) << what;
    // The synthesis's own summary judges as this test does: it warns exactly when a joint is
    // more than 5 degrees over (the facing being within bounds, checked above).
    const bool over = j.worst_step_excess > 5.0 * kDeg;
    EXPECT_EQ(!j.summary_warnings.empty(), over)
        << what << ": " << (j.summary_warnings.empty() ? "no warning" : j.summary_warnings[0]);
    if (over && !j.summary_warnings.empty()) {
      EXPECT_NE(j.summary_warnings.back().find(j.worst_joint), std::string::npos) << what;
    }
  }

  static testing::TempDir* temp_;
  static Library* library_;
  static ClipIndex* index_;
  static bool bandai_;
};
testing::TempDir* VariantSynthesisTest::temp_ = nullptr;
Library* VariantSynthesisTest::library_ = nullptr;
ClipIndex* VariantSynthesisTest::index_ = nullptr;
bool VariantSynthesisTest::bandai_ = false;

TEST_F(VariantSynthesisTest, SyntheticTakesTurnedAndFacingAwayFromTravel) {
  for (const char* group : {"forward", "backward", "left"}) {
    for (const char* rig : {"", "-rooted"}) {
      const std::string type = std::string("synthetic/") + group + rig;
      for (double speed : {1.0, 1.3}) {
        ExpectLikeItsSources(Run(type, speed), type + " at " + std::to_string(speed));
      }
    }
  }
}

// The largest |bone length / rest length - 1| over frames first..last and the joints with a
// rest length, from forward kinematics; but the thighs and shins (the knees and ankles): the
// synthetic legs bend by their translations' directions, and a blend of two directions is
// shorter than either (cos of half the angle between them: 2% on a performers' blend).
double WorstBoneStretch(const Skeleton& skeleton, const Clip& clip, int first, int last) {
  const SkeletonFeet feet = DetectFeet(skeleton);
  std::set<int> legs;
  for (const LegJoints* leg : {&feet.left, &feet.right}) {
    legs.insert(leg->foot);
    legs.insert(skeleton.joints[leg->foot].parent);
  }
  const int joints = skeleton.joint_count();
  std::vector<JointTransform> world(joints);
  double worst = 0.0;
  for (int f = first; f <= last; ++f) {
    EXPECT_TRUE(ComputeWorldPose(skeleton, clip, f, world).ok());
    for (int j = 1; j < joints; ++j) {
      const double rest = glm::length(skeleton.joints[j].offset);
      if (rest < 1e-3 || legs.count(j) != 0) continue;
      const double bone =
          glm::distance(world[j].position, world[skeleton.joints[j].parent].position);
      worst = std::max(worst, std::abs(bone / rest - 1.0));
    }
  }
  return worst;
}

// Sources of two performers of one rig: every source is carried onto the heaviest's skeleton
// before blending (query/synthesis.h LoadCycles), so the output's bones have that skeleton's
// lengths in every frame (mixed, they would be a blend of two performers' and the root path of
// two leg lengths), the pelvis does not jump and the speed is the one asked.
TEST_F(VariantSynthesisTest, PerformersOfOneRigAreCarriedOntoTheHeaviestSkeleton) {
  // Between a plain and a tall walk, the tall one heavier at 1.15 and the plain at 1.45.
  for (double speed : {1.05, 1.15, 1.45}) {
    const std::string what = "performers at " + std::to_string(speed);
    SynthesisRequest request;
    request.types = {"synthetic/performers"};
    request.speed = speed;
    request.duration = 4.0;
    request.max_sources = 3;
    auto r = Synthesize(*library_, *index_, request);
    ASSERT_TRUE(r.ok()) << what << ": " << r.status().ToString();
    // Both performers among the sources, or this proves nothing.
    std::set<int64_t> skeletons;
    for (const WeightedSegment& s : r->sources) {
      auto clip = library_->ReadClip(s.clip_id);
      ASSERT_TRUE(clip.ok());
      skeletons.insert(clip->skeleton_id);
      if (&s == &r->sources.front()) {
        EXPECT_EQ(r->skeleton.id, clip->skeleton_id) << what << ": the heaviest source's";
      }
    }
    ASSERT_EQ(skeletons.size(), 2u) << what;
    auto chosen = ChooseSources(*index_, request);
    ASSERT_TRUE(chosen.ok());
    auto loaded = LoadCycles(*library_, *chosen);
    ASSERT_TRUE(loaded.ok());
    EXPECT_GE(loaded->carried, 1) << what;
    for (const PreparedCycle& c : loaded->cycles) {
      EXPECT_EQ(c.skeleton->id, r->skeleton.id) << what;
    }
    // Every bone (but the legs', above), every frame, as long as the result's skeleton says
    // (mixed, 12% x the other performer's weight off), as the sources' are as long as theirs.
    double sources_worst = 0.0;
    for (const WeightedSegment& s : r->sources) {
      auto clip = library_->ReadClip(s.clip_id);
      ASSERT_TRUE(clip.ok());
      auto own = library_->GetSkeleton(clip->skeleton_id);
      ASSERT_TRUE(own.ok());
      sources_worst =
          std::max(sources_worst, WorstBoneStretch(*own, *clip, s.first_frame, s.last_frame));
    }
    const double worst = WorstBoneStretch(r->skeleton, r->clip, 0, r->clip.frame_count() - 1);
    EXPECT_LT(worst, sources_worst + 1e-3) << what << ": a bone's length is off its skeleton's by "
                                           << worst << " (sources " << sources_worst << ")";
    EXPECT_NEAR(r->measured_speed, speed, 0.01 * speed) << what;
    // The pelvis's path, facing, joint steps and the summary, as for every variant.
    ExpectLikeItsSources(Run("synthetic/performers", speed), what);
  }
}

#define MOTIONKB_REQUIRE_VARIANTS_OF_BANDAI() \
  if (!bandai_) GTEST_SKIP() << testing::MocapSkipMessage()

// The reproducer: `synth --type walk --speed 1.3 --duration 4` over walks half of
// which cross the room the other way.
TEST_F(VariantSynthesisTest, BandaiHalfTheWalksCrossingTheOtherWay) {
  MOTIONKB_REQUIRE_VARIANTS_OF_BANDAI();
  for (double speed : {1.0, 1.15, 1.3, 1.45}) {
    ExpectLikeItsSources(Run("flipped/walk", speed), "flipped walk " + std::to_string(speed));
  }
  for (double speed : {2.6, 3.0}) {
    ExpectLikeItsSources(Run("flipped/run", speed), "flipped run " + std::to_string(speed));
  }
  // A style subset: the two takes of one style, one of them flipped.
  ExpectLikeItsSources(Run("flipped/walk", 1.26, "normal", 2), "flipped walk style=normal");
}

TEST_F(VariantSynthesisTest, BandaiTurnedByAnyAngleAtEitherJoint) {
  MOTIONKB_REQUIRE_VARIANTS_OF_BANDAI();
  for (double speed : {1.1, 1.3, 1.5}) {
    ExpectLikeItsSources(Run("turned/walk", speed), "turned walk " + std::to_string(speed));
  }
  ExpectLikeItsSources(Run("turned/run", 2.8), "turned run");
}

TEST_F(VariantSynthesisTest, BandaiBackwardAndSidewaysWalks) {
  MOTIONKB_REQUIRE_VARIANTS_OF_BANDAI();
  // The backward walks' leg reaches back straight as the toe lands, where the IK's knee is
  // most sensitive to its target: without PlantOptions::max_knee_step the left knee
  // (LowerLeg_L) stepped 8.3 deg per frame over its sources' (0 without foot planting); held to
  // its own pace plus 5 deg, +1.2 (docs/locomotion.md, Limits).
  const Judged as_recorded = Run("bandai/walk-back", 0.8);
  ExpectLikeItsSources(as_recorded, "walk-back as recorded");
  for (const char* group : {"turned/walk-back", "flipped/walk-back"}) {
    const Judged j = Run(group, 0.8);
    ExpectLikeItsSources(j, group);
    // Turning the sources changes nothing a viewer sees.
    EXPECT_NEAR(j.facing_median, as_recorded.facing_median, 1.0 * kDeg) << group;
    EXPECT_NEAR(j.worst_step_excess, as_recorded.worst_step_excess, 1.0 * kDeg) << group;
  }
  ExpectLikeItsSources(Run("turned/walk-left", 0.7), "turned walk-left");
}

}  // namespace
}  // namespace motionkb
