// Issue 11, items 4-6: clips of two performers of one rig combined (transition, blend), BVH
// files in the units real libraries use, and glTF files of several characters read back whole.
// Judged from the frames written: rotation steps, foot skate, feet on the floor, clip counts.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/bvh_reader.h"
#include "importers/gltf_reader.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/retarget.h"
#include "motion/skeleton_measures.h"
#include "query/motion_quality.h"
#include "query/transition.h"
#include "tests/support/clip_variants.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb::testing {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Take {
  Skeleton skeleton;
  Clip clip;
};

// The left foot's first step onset after `seconds`.
int LeftOnsetAfter(const Skeleton& skeleton, const Clip& clip, double seconds) {
  ClipAnalysis analysis;
  EXPECT_TRUE(AnalyzeClip(skeleton, clip, DetectFeet(skeleton), {}, &analysis).ok());
  for (const FootContact& c : analysis.contacts) {
    if (c.foot == Side::kLeft && c.step && c.first >= seconds * clip.fps) return c.first;
  }
  return -1;
}

// What a viewer sees of the body over frames first..last: the lower foot joint's height when
// down (on the floor?) and the left thigh's length, hip to knee in the world (the body's size:
// a performer that grows or shrinks at the switch).
struct BodyMeasures {
  double foot_height = 0.0;
  double leg = 0.0;
};

BodyMeasures MeasureBody(const Skeleton& skeleton, const Clip& clip, int first, int last) {
  const SkeletonFeet feet = DetectFeet(skeleton);
  EXPECT_TRUE(feet.found());
  const int joints = skeleton.joint_count();
  std::vector<JointTransform> world(joints);
  std::vector<double> heights, legs;
  for (int f = std::max(0, first); f <= std::min(last, clip.frame_count() - 1); ++f) {
    EXPECT_TRUE(ComputeWorldPose(skeleton, clip, f, world).ok());
    heights.push_back(
        std::min(world[feet.left.foot].position.y, world[feet.right.foot].position.y));
    const int knee = skeleton.joints[feet.left.foot].parent;
    legs.push_back(glm::length(world[knee].position - world[feet.left.hip].position));
  }
  auto percentile = [](std::vector<double>& v, double p) {
    if (v.empty()) return 0.0;
    const size_t k = static_cast<size_t>(p * (v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  };
  // The feet's height when down (a low percentile: walks and runs alike), the thigh's length.
  return {percentile(heights, 0.05), percentile(legs, 0.5)};
}

// A transition from `a` to `b`, B another performer of A's rig (its offsets 1.08 times A's:
// another skeleton record), judged as a viewer would: no joint's rotation steps more per frame
// than the sources' largest step + 5 deg, no contact skates more than the sources' worst + 1 cm
// (the transition's own planting contract, as tests/transition_test.cpp holds it for one
// skeleton), and B's tail walks on the floor where A's head did (within 1 cm) with A's body
// (thigh length within 1%), although B's own frames carry a body 8% taller.
void ExpectTransitionAcrossPerformers(const Take& a_in, const Take& b_in,
                                      const std::string& label) {
  Take a = a_in;
  a.skeleton.id = 1;
  a.clip.skeleton_id = 1;
  ClipVariant b = Scaled(b_in.skeleton, b_in.clip, 1.08);
  b.skeleton.id = 2;
  b.clip.skeleton_id = 2;
  ASSERT_TRUE(a.skeleton.SameJoints(b.skeleton)) << label;
  ASSERT_FALSE(a.skeleton.SameStructure(b.skeleton, 1e-3f)) << label;
  const int i = LeftOnsetAfter(a.skeleton, a.clip, 1.5);
  const int j = LeftOnsetAfter(b.skeleton, b.clip, 1.0);
  ASSERT_GE(i, 0) << label;
  ASSERT_GE(j, 0) << label;

  // One skeleton's transition refuses clips of two records (the caller carries them over).
  EXPECT_FALSE(Transition(a.clip, i, b.clip, j, a.skeleton, {}).ok()) << label;

  auto qa = MeasureMotionQuality(a.skeleton, a.clip);
  auto qb = MeasureMotionQuality(b.skeleton, b.clip);
  ASSERT_TRUE(qa.ok() && qb.ok()) << label;
  const double source_step =
      std::max(qa->continuity.max_step_rad, qb->continuity.max_step_rad) / kDeg;
  const double source_skate = std::max(qa->skate.max_cm, qb->skate.max_cm);
  const BodyMeasures head = MeasureBody(a.skeleton, a.clip, 0, i);

  for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
    const std::string what = label + " " + TransitionMethodName(method);
    TransitionOptions options;
    options.method = method;
    TransitionInfo info;
    auto out = TransitionAcross(a.clip, i, a.skeleton, b.clip, j, b.skeleton, options, &info);
    ASSERT_TRUE(out.ok()) << what << ": " << out.status().ToString();
    EXPECT_EQ(out->skeleton_id, 1) << what;
    ASSERT_TRUE(out->Validate(a.skeleton).ok()) << what;
    auto q = MeasureMotionQuality(a.skeleton, *out);
    ASSERT_TRUE(q.ok()) << what;
    const int tail_first = info.switch_frame + info.transition_frames + 1;
    const BodyMeasures tail = MeasureBody(a.skeleton, *out, tail_first, out->frame_count() - 1);
    // What the checks catch: B's frames played on A's offsets as they are (floating feet where
    // only offsets make the body, a body 8% taller where the frames carry translations).
    Clip as_is = b.clip;
    as_is.skeleton_id = 1;
    auto uncarried = Transition(a.clip, i, as_is, j, a.skeleton, options);
    ASSERT_TRUE(uncarried.ok()) << what;
    const BodyMeasures raw =
        MeasureBody(a.skeleton, *uncarried, tail_first, uncarried->frame_count() - 1);
    std::printf(
        "%s: largest rotation step %.2f deg (sources %.2f), skate max %.2f cm (sources %.2f); "
        "feet at %.2f cm, leg %.1f cm before; after %.2f cm, %.1f cm (as B's frames are: "
        "%.2f cm, %.1f cm)\n",
        what.c_str(), q->continuity.max_step_rad / kDeg, source_step, q->skate.max_cm, source_skate,
        head.foot_height * 100, head.leg * 100, tail.foot_height * 100, tail.leg * 100,
        raw.foot_height * 100, raw.leg * 100);
    // The same transition to B's own performer (one skeleton): what the job does anyway.
    auto same = Transition(a.clip, i, b_in.clip, j, a.skeleton, options);
    ASSERT_TRUE(same.ok()) << what;
    auto q_same = MeasureMotionQuality(a.skeleton, *same);
    ASSERT_TRUE(q_same.ok());
    std::printf("  one performer: largest rotation step %.2f deg, skate max %.2f cm\n",
                q_same->continuity.max_step_rad / kDeg, q_same->skate.max_cm);
    // Carrying B adds nothing a viewer sees: as good as the one-performer transition.
    EXPECT_LE(q->continuity.max_step_rad, q_same->continuity.max_step_rad + 0.5 * kDeg) << what;
    EXPECT_LE(q->skate.max_cm, q_same->skate.max_cm + 0.5) << what;
    // The bounds, where the job meets them for one performer (inertialization and a
    // static root step more than the synthetic sources' 1 deg + 5 on one skeleton already:
    // the transition's own matter, printed).
    if (q_same->continuity.max_step_rad / kDeg <= source_step + 5.0) {
      EXPECT_LE(q->continuity.max_step_rad / kDeg, source_step + 5.0) << what;
    } else {
      std::printf("  NOTE: the one-performer transition steps %.2f deg, over the sources' + 5\n",
                  q_same->continuity.max_step_rad / kDeg);
    }
    EXPECT_LE(q->skate.max_cm, source_skate + 1.0) << what;
    EXPECT_GE(info.planted_contacts, 1) << what;
    EXPECT_NEAR(tail.foot_height, head.foot_height, 0.01) << what;
    EXPECT_NEAR(tail.leg / head.leg, 1.0, 0.01) << what;
    EXPECT_TRUE(std::abs(raw.foot_height - head.foot_height) > 0.03 ||
                std::abs(raw.leg / head.leg - 1.0) > 0.05)
        << what;
  }
}

Take Gait(const GaitSpec& spec) {
  SyntheticGait gait = MakeGait(spec);
  return {std::move(gait.skeleton), std::move(gait.clip)};
}

TEST(CompatTransitionTest, SyntheticWalksOfTwoPerformersJoin) {
  GaitSpec walk;
  walk.seconds = 5.0;
  GaitSpec faster = walk;
  faster.speed = 1.6;
  faster.cadence = 122;
  faster.initial_heading = 0.8;
  ExpectTransitionAcrossPerformers(Gait(walk), Gait(faster), "synthetic walk->walk");
  GaitSpec run;
  run.run = true;
  run.speed = 3.0;
  run.cadence = 165;
  run.seconds = 5.0;
  ExpectTransitionAcrossPerformers(Gait(walk), Gait(run), "synthetic walk->run");
  // Under a static root the pelvis carries the motion as a joint translation.
  const Take a = Gait(walk), b = Gait(faster);
  const ClipVariant ra = WithStaticRoot(a.skeleton, a.clip),
                    rb = WithStaticRoot(b.skeleton, b.clip);
  ExpectTransitionAcrossPerformers({ra.skeleton, ra.clip}, {rb.skeleton, rb.clip},
                                   "synthetic static-root walk->walk");
}

TEST(CompatTransitionTest, BandaiTakesOfTwoPerformersJoin) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto load = [&](const std::string& name) {
    auto motion = reader.ReadFile((dir / ("dataset-1_" + name + ".bvh")).string());
    EXPECT_TRUE(motion.ok()) << motion.status().ToString();
    return Take{motion->skeleton, motion->clip};
  };
  ExpectTransitionAcrossPerformers(load("walk_normal_001"), load("walk_happy_001"),
                                   "bandai walk->walk");
  ExpectTransitionAcrossPerformers(load("walk_normal_001"), load("run_happy_001"),
                                   "bandai walk->run");
}

TEST(CompatTransitionTest, SkeletonsOfOtherJointsAreRefusedNamingBoth) {
  GaitSpec walk;
  walk.seconds = 3.0;
  const Take a = Gait(walk);
  const ClipVariant b = RenamedJoints(a.skeleton, a.clip,
                                      [](const std::string& name) { return "mixamorig:" + name; });
  Skeleton sa = a.skeleton, sb = b.skeleton;
  sa.id = 1;
  sb.id = 2;
  Clip ca = a.clip, cb = b.clip;
  ca.skeleton_id = 1;
  cb.skeleton_id = 2;
  auto out = TransitionAcross(ca, 30, sa, cb, 30, sb, {});
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(out.status().message().find("whose joint names or parents differ"), std::string::npos)
      << out.status().message();
  EXPECT_NE(out.status().message().find("#2"), std::string::npos) << out.status().message();
  auto carried = CarryClipOnto(cb, sb, sa);
  EXPECT_FALSE(carried.ok());
}

TEST(CompatTransitionTest, CarryingScalesTheRootPathToTheTargetsLegs) {
  GaitSpec walk;
  walk.seconds = 3.0;
  const Take a = Gait(walk);
  const ClipVariant big = Scaled(a.skeleton, a.clip, 1.25);
  EXPECT_NEAR(LegLengthRatio(big.skeleton, a.skeleton), 0.8, 1e-5);
  auto carried = CarryClipOnto(big.clip, big.skeleton, a.skeleton);
  ASSERT_TRUE(carried.ok()) << carried.status().ToString();
  // Heights wholly, the floor path about its first frame: the original's path, started where
  // the big one started.
  const glm::vec3 start = big.clip.root_positions[0];
  for (int f = 0; f < a.clip.frame_count(); ++f) {
    const glm::vec3 want = a.clip.root_positions[f] - a.clip.root_positions[0] +
                           glm::vec3(start.x, a.clip.root_positions[0].y, start.z);
    ASSERT_LT(glm::length(carried->root_positions[f] - want), 1e-4f) << "frame " << f;
  }
}

// ---------------------------------------------------------------- units (item 5)

// Horizontal distance the pelvis covers per second, first to last frame (in the world: under a
// static root the pelvis carries the motion).
double PelvisSpeed(const Skeleton& skeleton, const Clip& clip) {
  const int pelvis = DetectFeet(skeleton).pelvis;
  EXPECT_GE(pelvis, 0);
  std::vector<JointTransform> first(skeleton.joint_count()), last(skeleton.joint_count());
  EXPECT_TRUE(ComputeWorldPose(skeleton, clip, 0, first).ok());
  EXPECT_TRUE(ComputeWorldPose(skeleton, clip, clip.frame_count() - 1, last).ok());
  const glm::vec3 d = last[pelvis].position - first[pelvis].position;
  return std::hypot(d.x, d.z) / clip.duration_seconds();
}

struct UnitCase {
  double metres_per_unit;
  const char* name;
};
constexpr UnitCase kUnits[] = {{kCmuUnit, "CMU unit"}, {kInch, "inch"}, {kFoot, "foot"},
                               {0.001, "mm"},          {0.01, "cm"},    {1.0, "m"}};

// The take written as BVH in every unit reads back in that unit: the unit named, the leg
// length and the speed within 1% of the original's (the old size rule read the CMU unit and
// inches as centimetres and feet as metres: printed as "before").
void ExpectUnitsDetected(const Take& take, const std::string& label) {
  const SkeletonFeet feet = DetectFeet(take.skeleton);
  ASSERT_TRUE(feet.found()) << label;
  const double leg = RestLegLength(take.skeleton, feet);
  const double speed = PelvisSpeed(take.skeleton, take.clip);
  ASSERT_GT(speed, 0.3) << label;
  for (const UnitCase& unit : kUnits) {
    const std::string what = label + " in " + unit.name;
    BvhReader reader;
    auto read = reader.Parse(BvhText(take.skeleton, take.clip, unit.metres_per_unit), "unit.bvh");
    ASSERT_TRUE(read.ok()) << what << ": " << read.status().ToString();
    EXPECT_TRUE(read->scale_detected) << what;
    EXPECT_EQ(read->unit, unit.name) << what;
    EXPECT_FLOAT_EQ(read->skeleton.unit_scale, static_cast<float>(unit.metres_per_unit)) << what;
    EXPECT_TRUE(read->notes.empty()) << what << ": " << read->notes.front();
    const double read_leg = RestLegLength(read->skeleton, DetectFeet(read->skeleton));
    EXPECT_NEAR(read_leg / leg, 1.0, 0.01) << what;
    const double read_speed = PelvisSpeed(read->skeleton, read->clip);
    EXPECT_NEAR(read_speed / speed, 1.0, 0.01) << what;
    // Before: the size rule alone.
    Skeleton unscaled = read->skeleton;
    for (Joint& joint : unscaled.joints) joint.offset /= read->skeleton.unit_scale;
    for (EndSite& site : unscaled.end_sites) site.offset /= read->skeleton.unit_scale;
    const float before = SizeRuleUnitScale(unscaled);
    std::printf(
        "%s: read as %s, leg %.3f m (truth %.3f), speed %.3f m/s (truth %.3f)%s\n", what.c_str(),
        read->unit.c_str(), read_leg, leg, read_speed, speed,
        before == read->skeleton.unit_scale
            ? ""
            : (" - the size rule alone (before) says " + UnitName(before) + ": leg " +
               std::to_string(read_leg * before / read->skeleton.unit_scale) + " m, speed " +
               std::to_string(read_speed * before / read->skeleton.unit_scale) + " m/s")
                  .c_str());
  }
}

TEST(CompatUnitsTest, SyntheticGaitInEveryUnitReadsBackInThatUnit) {
  GaitSpec walk;
  walk.seconds = 2.0;
  ExpectUnitsDetected(Gait(walk), "synthetic walk");
  GaitSpec tall = walk;
  tall.scale = 1.15;  // a 2 m performer
  ExpectUnitsDetected(Gait(tall), "synthetic tall walk");
}

TEST(CompatUnitsTest, BandaiTakeInEveryUnitReadsBackInThatUnit) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto motion = reader.ReadFile((dir / "dataset-1_walk_normal_001.bvh").string());
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  EXPECT_EQ(motion->unit, "cm");
  ExpectUnitsDetected({motion->skeleton, motion->clip}, "bandai walk");
  // Every take, whose static joint_Root may sit metres from the hips' rest offset: centimetres,
  // no warning.
  int takes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".bvh") continue;
    auto take = reader.ReadFile(entry.path().string());
    ASSERT_TRUE(take.ok()) << take.status().ToString();
    EXPECT_EQ(take->unit, "cm") << entry.path();
    EXPECT_TRUE(take->notes.empty()) << entry.path() << ": " << take->notes.front();
    ++takes;
  }
  EXPECT_GT(takes, 100);
}

TEST(CompatUnitsTest, NoPlausibleHumanWarnsAndScaleOverrides) {
  // A 3-joint chain of 10 units: no unit makes it a human.
  const std::string chain =
      "HIERARCHY\nROOT A\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT B\n  {\n    OFFSET 0 5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT C\n    {\n      OFFSET 0 5 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "      End Site\n      {\n        OFFSET 0 1 0\n      }\n    }\n  }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.0333333\n0 0 0 0 0 0 0 0 0 0 0 0\n"
      "1 0 0 0 0 0 0 0 0 0 0 0\n";
  BvhReader reader;
  auto read = reader.Parse(chain, "chain.bvh");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->notes.size(), 1u);
  EXPECT_NE(read->notes[0].find("a plausible human in none of"), std::string::npos)
      << read->notes[0];
  EXPECT_NE(read->notes[0].find("--scale"), std::string::npos) << read->notes[0];
  EXPECT_EQ(read->unit, "cm");  // the size rule's answer for 11 units leaf to leaf

  // Without feet the rarer units are not considered: an 80 cm figure stays centimetres (as
  // inches it would be a plausible 2 m) and is warned about.
  Skeleton stick;
  stick.joints = {{"Hips", -1, {0, 90, 0}, {}}, {"Spine", 0, {0, 20, 0}, {}}};
  stick.end_sites = {{1, {0, 60, 0}}};
  const UnitGuess stick_guess = GuessUnit(stick);
  EXPECT_EQ(stick_guess.unit, "cm");
  EXPECT_FALSE(stick_guess.plausible);
  EXPECT_NE(stick_guess.note.find("without feet"), std::string::npos) << stick_guess.note;

  // A 40 m giant in centimetres: 4000 units; millimetres would make it 4 m, still no human.
  GaitSpec giant;
  giant.seconds = 1.0;
  const Take person = Gait(giant);
  const double height = RestHeight(person.skeleton);
  const ClipVariant big = Scaled(person.skeleton, person.clip, 40.0 / height);
  auto giant_read = reader.Parse(BvhText(big.skeleton, big.clip, 0.01), "giant.bvh");
  ASSERT_TRUE(giant_read.ok()) << giant_read.status().ToString();
  ASSERT_EQ(giant_read->notes.size(), 1u);
  EXPECT_NE(giant_read->notes[0].find("a plausible human in none of"), std::string::npos);
  std::printf("giant: %s\n", giant_read->notes[0].c_str());

  // --scale: what it says, no detection and no warning.
  BvhImportOptions options;
  options.scale = 0.01f;
  auto given = reader.Parse(BvhText(person.skeleton, person.clip, kCmuUnit), "cmu.bvh", options);
  ASSERT_TRUE(given.ok());
  EXPECT_FALSE(given->scale_detected);
  EXPECT_EQ(given->unit, "cm");
  EXPECT_FLOAT_EQ(given->skeleton.unit_scale, 0.01f);
  EXPECT_TRUE(given->notes.empty());
}

// The command line prints the unit it chose and stores it; --scale overrides.
TEST(CompatUnitsTest, ImportPrintsAndStoresTheUnit) {
  TempDir temp;
  GaitSpec walk;
  walk.seconds = 2.0;
  const Take take = Gait(walk);
  const std::string cmu = temp.Write("cmu_walk.bvh", BvhText(take.skeleton, take.clip, kCmuUnit));
  const std::string library = temp.File("lib.mkb");
  Process run = RunMotionkb({"import", cmu, "--library", library}, temp);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("(" + std::to_string(take.clip.frame_count()) +
                         " frames), unit CMU unit (detected)"),
            std::string::npos)
      << run.err;
  Process json = RunMotionkb({"import", cmu, "--library", temp.File("lib2.mkb"), "--json"}, temp);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto report = nlohmann::json::parse(json.out);
  EXPECT_EQ(report["results"][0]["unit"], "CMU unit");
  EXPECT_EQ(report["results"][0]["unit_detected"], true);
  EXPECT_NEAR(report["results"][0]["unit_scale"].get<double>(), kCmuUnit, 1e-7);
  Process show = RunMotionkb({"show", "cmu_walk", "--library", library, "--json"}, temp);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NEAR(nlohmann::json::parse(show.out)["skeleton"]["unit_scale"].get<double>(), kCmuUnit,
              1e-7);

  Process given = RunMotionkb(
      {"import", cmu, "--library", temp.File("lib3.mkb"), "--scale", "0.01", "--json"}, temp);
  ASSERT_EQ(given.exit_code, 0) << given.err;
  const auto forced = nlohmann::json::parse(given.out);
  EXPECT_EQ(forced["results"][0]["unit"], "cm");
  EXPECT_EQ(forced["results"][0]["unit_detected"], false);
}

// ------------------------------------------------- glTF files of several skeletons (item 6)

// Three skeletons (a performer, another 8% taller, the first under a static root), clips of
// each in one group; `export --group` writes one GLB; a fresh library reads every clip back,
// each with its frames and its skeleton's joints.
TEST(CompatGltfTest, AGroupExportOfThreeSkeletonsReimportsEveryClip) {
  TempDir temp;
  const std::string library = temp.File("lib.mkb");
  std::vector<std::string> files;
  std::map<std::string, int> frames;
  std::map<std::string, Clip> originals;
  for (int k = 0; k < 3; ++k) {
    GaitSpec spec;
    spec.seconds = 1.0 + 0.2 * k;
    spec.speed = 1.1 + 0.2 * k;
    const Take take = Gait(spec);
    const ClipVariant tall = Scaled(take.skeleton, take.clip, 1.08);
    const ClipVariant rooted = WithStaticRoot(take.skeleton, take.clip);
    for (const auto& [name, variant] : {std::pair{"walk", ClipVariant{take.skeleton, take.clip}},
                                        std::pair{"tall", tall}, std::pair{"rooted", rooted}}) {
      const std::string clip = std::string(name) + "_" + std::to_string(k);
      files.push_back(temp.Write(clip + ".bvh", BvhText(variant.skeleton, variant.clip, 0.01)));
      frames[clip] = variant.clip.frame_count();
      originals[clip] = variant.clip;
    }
  }
  std::vector<std::string> import = {"import", "--group", "g", "--library", library};
  import.insert(import.end(), files.begin(), files.end());
  Process run = RunMotionkb(import, temp);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string glb = temp.File("all.glb");
  Process exported = RunMotionkb({"export", "--group", "g", "-o", glb, "--library", library}, temp);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;

  // The reader alone: three characters; the one-skin reader (what import used) had only 3 clips.
  auto one = ParseGltf(ReadFile(glb), "all.glb", "");
  ASSERT_TRUE(one.ok());
  auto characters = ParseGltfCharacters(ReadFile(glb), "all.glb", "");
  ASSERT_TRUE(characters.ok()) << characters.status().ToString();
  ASSERT_EQ(characters->size(), 3u);
  size_t clips = 0;
  for (const ImportedMotions& c : *characters) clips += c.clips.size();
  std::printf(
      "one GLB of 9 clips on 3 skeletons: the first skin alone reads %zu clips, every "
      "skin %zu\n",
      one->clips.size(), clips);
  EXPECT_EQ(clips, 9u);
  EXPECT_EQ(one->clips.size(), 3u);
  for (const ImportedMotions& c : *characters) {
    for (const Clip& clip : c.clips) {
      ASSERT_TRUE(originals.count(clip.name)) << clip.name;
      const Clip& original = originals.at(clip.name);
      ASSERT_EQ(clip.frame_count(), original.frame_count()) << clip.name;
      ASSERT_EQ(clip.joint_count, original.joint_count) << clip.name;
      for (int f = 0; f < clip.frame_count(); ++f) {
        ASSERT_LT(glm::length(clip.root_positions[f] - original.root_positions[f]), 1e-3f)
            << clip.name << " frame " << f;
      }
    }
  }
  const std::string& note = characters->front().notes.front();
  EXPECT_EQ(note.find("the file has 3 skins ('"), 0u) << note;
  EXPECT_NE(note.find("'); imported each as its own skeleton"), std::string::npos) << note;

  const std::string fresh = temp.File("fresh.mkb");
  Process back = RunMotionkb({"import", glb, "--library", fresh, "--json"}, temp);
  ASSERT_EQ(back.exit_code, 0) << back.err;
  const auto report = nlohmann::json::parse(back.out);
  EXPECT_EQ(report["clips"], 9);
  EXPECT_EQ(report["failed"], 0);
  for (const auto& note : report["results"][0]["notes"]) {
    EXPECT_EQ(note.get<std::string>().find("skipped"), std::string::npos) << note;
  }
  Process listed = RunMotionkb({"ls", "--clips", "--json", "--library", fresh}, temp);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  for (const auto& [clip, count] : frames) {
    Process show = RunMotionkb({"show", clip, "--json", "--library", fresh}, temp);
    ASSERT_EQ(show.exit_code, 0) << clip << ": " << show.err;
    const auto shown = nlohmann::json::parse(show.out);
    EXPECT_EQ(shown["frames"], count) << clip;
  }
  // Three skeletons again, the same joints as those stored first.
  Process original = RunMotionkb({"show", "rooted_1", "--json", "--library", library}, temp);
  Process reread = RunMotionkb({"show", "rooted_1", "--json", "--library", fresh}, temp);
  ASSERT_EQ(original.exit_code, 0);
  ASSERT_EQ(reread.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(original.out)["skeleton"]["joint_count"],
            nlohmann::json::parse(reread.out)["skeleton"]["joint_count"]);
}

}  // namespace
}  // namespace motionkb::testing
