// The JSON clip interchange format (importers/json_clip.h, docs/json-clip.md): dense and keyframe
// documents with inline and referenced skeletons, skeleton documents with limits, bit-exact
// round trips, and every class of bad input named by file and JSON path.

#include "importers/json_clip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "exporters/json_clip_writer.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Hips -> Spine, Hips -> LeftLeg, an end site on the spine.
Skeleton SmallSkeleton() {
  Skeleton skeleton;
  skeleton.name = "small";
  skeleton.joints = {{"Hips", -1, {0.0f, 0.95f, 0.0f}, std::nullopt},
                     {"Spine", 0, {0.0f, 0.2f, 0.0f}, std::nullopt},
                     {"LeftLeg", 0, {0.1f, -0.05f, 0.0f}, std::nullopt}};
  skeleton.end_sites = {{1, {0.0f, 0.6f, 0.0f}}};
  return skeleton;
}

json SmallSkeletonJson() {
  return {{"name", "small"},
          {"joints",
           {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.95, 0}}},
            {{"name", "Spine"}, {"parent", "Hips"}, {"offset", {0, 0.2, 0}}},
            {{"name", "LeftLeg"}, {"parent", "Hips"}, {"offset", {0.1, -0.05, 0}}}}},
          {"end_sites", {{{"parent", "Spine"}, {"offset", {0, 0.6, 0}}}}}};
}

// Two frames of the small skeleton.
json DenseDocument() {
  return {{"format", "motionkb-clip"},
          {"version", 1},
          {"name", "walk"},
          {"group", "samples/locomotion"},
          {"description", "two frames"},
          {"tags", {{"gait", "walk"}, {"take", ""}}},
          {"fps", 30},
          {"skeleton", SmallSkeletonJson()},
          {"frames",
           {{"root_positions", {{0, 0.95, 0}, {0.05, 0.95, 0}}},
            {"rotations",
             {{{0, 0, 0, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}},
              {{0, 0, 0, 1}, {0.6, 0, 0, 0.8}, {0, 0, 0, 1}}}}}}};
}

// Keys on LeftLeg (four of them) and Spine, root keys.
json KeysDocument() {
  json doc = DenseDocument();
  doc.erase("frames");
  doc["keys"] = {
      {"duration", 1.0},
      {"loop", false},
      {"root", {{{"t", 0}, {"position", {0, 0.95, 0}}}, {{"t", 1}, {"position", {1, 0.95, 0}}}}},
      {"joints",
       {{"LeftLeg",
         {{"order", "XYZ"},
          {"keys",
           {{{"t", 0}, {"euler_deg", {0, 0, 0}}},
            {{"t", 0.25}, {"euler_deg", {30, 0, 0}}},
            {{"t", 0.5}, {"euler_deg", {0, 0, 0}}},
            {{"t", 0.75}, {"euler_deg", {-30, 0, 0}}}}}}},
        {"Spine", {{"keys", {{{"t", 0}, {"rotation", {0, 0, 0, 1}}}}}}}}}};
  return doc;
}

// The message of a document that must fail, or a note that it did not.
std::string ErrorOf(const json& doc, const SkeletonResolver& resolver = nullptr) {
  auto parsed = ParseJsonClip(doc.dump(), "walk.json", resolver);
  if (parsed.ok()) return "(parsed without error)";
  EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
  return parsed.status().message();
}

TEST(JsonClipTest, ReadsADenseDocumentWithAnInlineSkeleton) {
  auto parsed = ParseJsonClip(DenseDocument().dump(), "dir/walk.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  ASSERT_TRUE(parsed->clip.has_value());
  EXPECT_FALSE(parsed->keys.has_value());
  EXPECT_EQ(parsed->skeleton_reference, "");
  const Skeleton& skeleton = parsed->skeleton;
  ASSERT_EQ(skeleton.joint_count(), 3);
  EXPECT_EQ(skeleton.name, "small");
  EXPECT_EQ(skeleton.joints[2].name, "LeftLeg");
  EXPECT_EQ(skeleton.joints[2].parent, 0);
  EXPECT_TRUE(SameBits(skeleton.joints[2].offset.y, -0.05f));
  ASSERT_EQ(skeleton.end_sites.size(), 1u);
  EXPECT_EQ(skeleton.end_sites[0].parent, 1);
  const Clip& clip = *parsed->clip;
  EXPECT_EQ(clip.name, "walk");
  EXPECT_EQ(clip.group, "samples/locomotion");
  EXPECT_EQ(clip.description, "two frames");
  EXPECT_EQ(clip.tags.at("gait"), "walk");
  EXPECT_EQ(clip.tags.at("take"), "");
  EXPECT_EQ(clip.fps, 30.0);
  EXPECT_EQ(clip.source_file, "walk.json");
  EXPECT_EQ(clip.content_hash.rfind("xxh3-128:", 0), 0u);
  ASSERT_EQ(clip.frame_count(), 2);
  EXPECT_EQ(clip.joint_count, 3);
  EXPECT_TRUE(SameBits(clip.root_positions[1].x, 0.05f));
  // [x, y, z, w]: the second frame's spine is 0.6 about x with w 0.8.
  const glm::quat spine = clip.rotations[1 * 3 + 1];
  EXPECT_TRUE(SameBits(spine.x, 0.6f));
  EXPECT_TRUE(SameBits(spine.w, 0.8f));
  EXPECT_EQ(spine.y, 0.0f);
  EXPECT_FALSE(clip.has_translations());
}

TEST(JsonClipTest, ReadsKeysWithEulerDegreesInTheTrackOrder) {
  json doc = KeysDocument();
  // ZXY (the default order) lists Y third: 60 degrees there is a rotation about Y alone.
  doc["keys"]["joints"]["Spine"]["keys"].push_back({{"t", 0.5}, {"euler_deg", {0, 0, 60}}});
  auto parsed = ParseJsonClip(doc.dump(), "walk.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  ASSERT_TRUE(parsed->keys.has_value());
  EXPECT_FALSE(parsed->clip.has_value());
  const KeyframeClip& keys = *parsed->keys;
  EXPECT_EQ(keys.name, "walk");
  EXPECT_EQ(keys.fps, 30.0);
  EXPECT_EQ(keys.duration, 1.0);
  EXPECT_FALSE(keys.loop);
  ASSERT_EQ(keys.rotation_keys.size(), 3u);
  EXPECT_TRUE(keys.rotation_keys[0].empty());  // Hips holds its rest pose
  ASSERT_EQ(keys.rotation_keys[2].size(), 4u);
  // XYZ with 30 degrees on the first listed axis: half-angle 15 degrees about X.
  const glm::quat leg = keys.rotation_keys[2][1].rotation;
  const double half = 15.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(leg.w, std::cos(half), 1e-6);
  EXPECT_NEAR(leg.x, std::sin(half), 1e-6);
  EXPECT_NEAR(leg.y, 0.0, 1e-6);
  EXPECT_NEAR(leg.z, 0.0, 1e-6);
  EXPECT_EQ(keys.rotation_keys[2][3].time, 0.75);
  ASSERT_EQ(keys.rotation_keys[1].size(), 2u);
  const glm::quat spine = keys.rotation_keys[1][1].rotation;
  EXPECT_NEAR(spine.w, std::cos(30.0 * std::numbers::pi / 180.0), 1e-6);
  EXPECT_NEAR(spine.y, std::sin(30.0 * std::numbers::pi / 180.0), 1e-6);
  EXPECT_NEAR(spine.x, 0.0, 1e-6);
  ASSERT_EQ(keys.root_keys.size(), 2u);
  EXPECT_EQ(keys.root_keys[1].position.x, 1.0f);
  EXPECT_TRUE(keys.Validate(parsed->skeleton).ok());
}

TEST(JsonClipTest, AReferencedSkeletonComesFromTheResolver) {
  json doc = KeysDocument();
  doc["skeleton"] = "#7";
  std::vector<std::string> asked;
  const SkeletonResolver resolver = [&](const std::string& reference) -> Result<Skeleton> {
    asked.push_back(reference);
    Skeleton skeleton = SmallSkeleton();
    skeleton.id = 7;
    return skeleton;
  };
  auto parsed = ParseJsonClip(doc.dump(), "walk.json", resolver);
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(asked, std::vector<std::string>{"#7"});
  EXPECT_EQ(parsed->skeleton_reference, "#7");
  EXPECT_EQ(parsed->skeleton.id, 7);
  EXPECT_EQ(parsed->keys->skeleton_id, 7);
  EXPECT_EQ(parsed->keys->rotation_keys[2].size(), 4u);

  json dense = DenseDocument();
  dense["skeleton"] = "small.skeleton.json";
  auto dense_parsed = ParseJsonClip(dense.dump(), "walk.json", resolver);
  ASSERT_TRUE(dense_parsed.ok()) << dense_parsed.status().message();
  EXPECT_EQ(dense_parsed->clip->skeleton_id, 7);

  // The resolver's error reaches the caller with the file named.
  const SkeletonResolver missing = [](const std::string& reference) -> Result<Skeleton> {
    return Status::NotFound("no stored skeleton named '" + reference + "'");
  };
  auto failed = ParseJsonClip(dense.dump(), "walk.json", missing);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(failed.status().message(),
            "walk.json: skeleton: no stored skeleton named 'small.skeleton.json'");
  EXPECT_NE(ErrorOf(dense).find("walk.json: skeleton: refers to skeleton 'small.skeleton.json'"),
            std::string::npos);
}

TEST(JsonClipTest, DenseRoundTripIsBitExact) {
  testing::SyntheticGait gait = testing::MakeGait({.seconds = 1.0});
  Skeleton& skeleton = gait.skeleton;
  Clip& clip = gait.clip;
  skeleton.unit_scale = 0.01f;
  skeleton.joints[3].limits =
      JointLimits{EulerOrder::kXYZ, {-2.0f, -0.3f, -0.1f}, {0.2f, 0.3f, 1e-7f}};
  clip.name = "synthetic \"walk\"";
  clip.group = "synthetic/walks";
  clip.tags = {{"gait", "walk"}, {"note", "é ünïcode"}};
  clip.description = "line one\nline two";
  // Awkward floats: negative zero, denormal-sized, long mantissas, translations on every joint.
  std::mt19937 random(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  clip.root_positions[0] = {-0.0f, 1e-30f, 123456.789f};
  clip.translations.assign(clip.rotations.size(), glm::vec3(0.0f));
  for (size_t i = 0; i < clip.rotations.size(); ++i) {
    clip.rotations[i] =
        glm::normalize(glm::quat(unit(random), unit(random), unit(random), unit(random)));
    if (i % static_cast<size_t>(clip.joint_count) != 0) {
      clip.translations[i] = {unit(random) * 0.1f, unit(random) * 1e-3f, unit(random)};
    }
  }
  std::string text;
  ASSERT_TRUE(WriteJsonClip(skeleton, clip, {}, text).ok());
  auto parsed = ParseJsonClip(text, "synthetic.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  ASSERT_TRUE(parsed->clip.has_value());
  const Clip& back = *parsed->clip;
  EXPECT_EQ(back.name, clip.name);
  EXPECT_EQ(back.group, clip.group);
  EXPECT_EQ(back.tags, clip.tags);
  EXPECT_EQ(back.description, clip.description);
  EXPECT_EQ(back.fps, clip.fps);
  testing::ExpectSameBits(back.root_positions, clip.root_positions, "root positions");
  testing::ExpectSameBits(back.rotations, clip.rotations, "rotations");
  testing::ExpectSameBits(back.translations, clip.translations, "translations");
  const Skeleton& back_skeleton = parsed->skeleton;
  EXPECT_TRUE(back_skeleton.SameStructure(skeleton, 0.0f));
  EXPECT_EQ(back_skeleton.name, skeleton.name);
  EXPECT_TRUE(SameBits(back_skeleton.unit_scale, 0.01f));
  ASSERT_TRUE(back_skeleton.joints[3].limits.has_value());
  EXPECT_EQ(back_skeleton.joints[3].limits->order, EulerOrder::kXYZ);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(SameBits(back_skeleton.joints[3].limits->min[i], skeleton.joints[3].limits->min[i]))
        << i;
    EXPECT_TRUE(SameBits(back_skeleton.joints[3].limits->max[i], skeleton.joints[3].limits->max[i]))
        << i;
  }
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    EXPECT_EQ(back_skeleton.joints[j].limits.has_value(), skeleton.joints[j].limits.has_value());
  }
  // Written again, the document is the same text.
  std::string again;
  ASSERT_TRUE(WriteJsonClip(back_skeleton, back, {}, again).ok());
  EXPECT_EQ(again, text);
}

TEST(JsonClipTest, FloatsAreWrittenShortAndReadBackExactlyOverManyValues) {
  // Every float written must come back bit for bit through the double the reader parses.
  Skeleton skeleton;
  skeleton.joints = {{"Root", -1, {0.0f, 0.0f, 0.0f}, std::nullopt}};
  Clip clip;
  clip.name = "floats";
  clip.joint_count = 1;
  std::mt19937 random(11);
  std::uniform_int_distribution<uint32_t> bits(0, 0x7f7fffffu);
  for (int f = 0; f < 20000; ++f) {
    glm::vec3 p;
    for (int a = 0; a < 3; ++a) {
      uint32_t b = bits(random) | (f % 2 == 0 ? 0x80000000u : 0u);
      std::memcpy(&p[a], &b, sizeof b);
    }
    clip.root_positions.push_back(p);
    clip.rotations.emplace_back(1.0f, 0.0f, 0.0f, 0.0f);
  }
  std::string text;
  ASSERT_TRUE(WriteJsonClip(skeleton, clip, {}, text).ok());
  auto parsed = ParseJsonClip(text, "floats.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  testing::ExpectSameBits(parsed->clip->root_positions, clip.root_positions, "random floats");
  // Plain values stay plain: 0.1f is "0.1", not its 17-digit double.
  EXPECT_NE(text.find("\"root_positions\": [\n      ["), std::string::npos);
  Clip simple = clip;
  simple.root_positions = {{0.1f, 0.95f, -0.0f}};
  simple.rotations = {glm::quat(1.0f, 0.0f, 0.0f, 0.0f)};
  ASSERT_TRUE(WriteJsonClip(skeleton, simple, {}, text).ok());
  EXPECT_NE(text.find("[0.1, 0.95, -0.0]"), std::string::npos) << text;
  EXPECT_NE(text.find("[0, 0, 0, 1]"), std::string::npos) << text;
}

TEST(JsonClipTest, KeyframeRoundTripIsExactAndReferencesAreWritten) {
  const Skeleton skeleton = SmallSkeleton();
  KeyframeClip keys;
  keys.name = "authored";
  keys.group = "authoring";
  keys.fps = 24.0;
  keys.duration = 1.0 / 3.0;
  keys.loop = true;
  keys.tags = {{"style", "bouncy"}};
  keys.root_keys = {{0.0, {0.0f, 0.95f, 0.0f}}, {1.0 / 3.0, {0.3f, 0.95f, 0.01f}}};
  keys.rotation_keys.resize(3);
  keys.rotation_keys[2] = {{0.0, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)},
                           {0.1, glm::normalize(glm::quat(0.9f, 0.3f, 0.1f, 0.0f))},
                           {1.0 / 3.0, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}};
  std::string text;
  ASSERT_TRUE(WriteJsonKeyframeClip(skeleton, keys, {}, text).ok());
  auto parsed = ParseJsonClip(text, "authored.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message() << "\n" << text;
  ASSERT_TRUE(parsed->keys.has_value());
  const KeyframeClip& back = *parsed->keys;
  EXPECT_EQ(back.name, keys.name);
  EXPECT_EQ(back.group, keys.group);
  EXPECT_EQ(back.fps, keys.fps);
  EXPECT_EQ(back.duration, keys.duration);
  EXPECT_TRUE(back.loop);
  EXPECT_EQ(back.tags, keys.tags);
  ASSERT_EQ(back.root_keys.size(), 2u);
  EXPECT_EQ(back.root_keys[1].time, keys.root_keys[1].time);
  EXPECT_TRUE(SameBits(back.root_keys[1].position.z, 0.01f));
  ASSERT_EQ(back.rotation_keys.size(), 3u);
  EXPECT_TRUE(back.rotation_keys[0].empty());
  EXPECT_TRUE(back.rotation_keys[1].empty());
  ASSERT_EQ(back.rotation_keys[2].size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back.rotation_keys[2][k].time, keys.rotation_keys[2][k].time);
    for (int c = 0; c < 4; ++c) {
      EXPECT_TRUE(
          SameBits(back.rotation_keys[2][k].rotation[c], keys.rotation_keys[2][k].rotation[c]));
    }
  }

  // With a reference the skeleton is not inline.
  ASSERT_TRUE(WriteJsonKeyframeClip(skeleton, keys, {.skeleton_reference = "#4"}, text).ok());
  const json doc = json::parse(text);
  EXPECT_EQ(doc["skeleton"], "#4");
  EXPECT_FALSE(doc["keys"]["joints"].contains("Hips"));
}

TEST(JsonClipTest, SkeletonDocumentsCarryLimitsInDegrees) {
  json doc = SmallSkeletonJson();
  doc["format"] = "motionkb-skeleton";
  doc["version"] = 1;
  doc["joints"][2]["limits"] = {
      {"order", "XYZ"}, {"min_deg", {-120, -40, -45}}, {"max_deg", {30, 40, 30}}};
  auto skeleton = ParseJsonSkeleton(doc.dump(), "small.skeleton.json");
  ASSERT_TRUE(skeleton.ok()) << skeleton.status().message();
  ASSERT_TRUE(skeleton->joints[2].limits.has_value());
  EXPECT_FALSE(skeleton->joints[1].limits.has_value());
  const JointLimits& limits = *skeleton->joints[2].limits;
  EXPECT_EQ(limits.order, EulerOrder::kXYZ);
  EXPECT_FLOAT_EQ(limits.min.x, static_cast<float>(-120.0 * std::numbers::pi / 180.0));
  EXPECT_FLOAT_EQ(limits.max.z, static_cast<float>(30.0 * std::numbers::pi / 180.0));
  EXPECT_TRUE(IsJsonSkeletonDocument(doc.dump()));
  EXPECT_FALSE(IsJsonSkeletonDocument(DenseDocument().dump()));

  std::string text;
  ASSERT_TRUE(WriteJsonSkeleton(*skeleton, text).ok());
  // Whole degrees stay whole.
  EXPECT_NE(text.find("\"min_deg\": [-120, -40, -45], \"max_deg\": [30, 40, 30]"),
            std::string::npos)
      << text;
  auto back = ParseJsonSkeleton(text, "again.skeleton.json");
  ASSERT_TRUE(back.ok()) << back.status().message();
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(SameBits(back->joints[2].limits->min[i], limits.min[i]));
    EXPECT_TRUE(SameBits(back->joints[2].limits->max[i], limits.max[i]));
  }

  // A clip document is not a skeleton document, and the limits are checked.
  auto wrong = ParseJsonSkeleton(DenseDocument().dump(), "walk.json");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.status().message(),
            "walk.json: format: expected \"motionkb-skeleton\", found \"motionkb-clip\" (this is "
            "a clip document, not a skeleton)");
  json swapped = doc;
  swapped["joints"][2]["limits"]["min_deg"][1] = 50;
  auto inverted = ParseJsonSkeleton(swapped.dump(), "small.skeleton.json");
  ASSERT_FALSE(inverted.ok());
  EXPECT_EQ(inverted.status().message(),
            "small.skeleton.json: joints[2].limits: min_deg[1] 50 is above max_deg[1] 40");
}

TEST(JsonClipTest, UnknownFieldsAreNamedByPath) {
  json doc = DenseDocument();
  doc["colour"] = "red";
  EXPECT_NE(ErrorOf(doc).find("walk.json: colour: unknown field (expected format, version"),
            std::string::npos)
      << ErrorOf(doc);
  doc = DenseDocument();
  doc["frames"]["rotation"] = json::array();
  EXPECT_EQ(ErrorOf(doc).rfind("walk.json: frames.rotation: unknown field", 0), 0u) << ErrorOf(doc);
  doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["value"] = 1;
  EXPECT_EQ(ErrorOf(doc).rfind("walk.json: keys.joints.LeftLeg.keys[1].value: unknown field", 0),
            0u)
      << ErrorOf(doc);
  doc = DenseDocument();
  doc["skeleton"]["joints"][1]["limit"] = json::object();
  EXPECT_EQ(ErrorOf(doc).rfind("walk.json: skeleton.joints[1].limit: unknown field", 0), 0u)
      << ErrorOf(doc);
}

TEST(JsonClipTest, WrongTypesAreNamedByPath) {
  json doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][3]["t"] = "0.75";
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.keys[3].t: expected a number, found a string");
  doc = DenseDocument();
  doc["fps"] = "30";
  EXPECT_EQ(ErrorOf(doc), "walk.json: fps: expected a number, found a string");
  doc = DenseDocument();
  doc["tags"]["gait"] = 3;
  EXPECT_EQ(ErrorOf(doc), "walk.json: tags.gait: expected a string, found a number");
  doc = DenseDocument();
  doc["frames"]["root_positions"][1][2] = nullptr;
  EXPECT_EQ(ErrorOf(doc), "walk.json: frames.root_positions[1][2]: expected a number, found null");
  doc = DenseDocument();
  doc["skeleton"] = 12;
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: skeleton: expected a reference (string) or an inline skeleton (object), "
            "found a number");
  doc = KeysDocument();
  doc["keys"]["loop"] = "yes";
  EXPECT_EQ(ErrorOf(doc), "walk.json: keys.loop: expected true or false, found a string");
  doc = KeysDocument();
  doc["keys"]["joints"] = json::array();
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints: expected an object of joint tracks, found an array");
  // Joint names that are not plain words are quoted in the path.
  doc = KeysDocument();
  doc["keys"]["joints"]["Left Leg.1"] = {{"keys", json::array()}};
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints[\"Left Leg.1\"]: the skeleton has no joint named 'Left Leg.1'");
}

TEST(JsonClipTest, MissingRequiredFieldsAreNamed) {
  for (const char* field : {"format", "version", "name", "fps", "skeleton"}) {
    json doc = DenseDocument();
    doc.erase(field);
    EXPECT_EQ(ErrorOf(doc), std::string("walk.json: ") + field + ": missing (it is required)");
  }
  json doc = DenseDocument();
  doc["frames"].erase("rotations");
  EXPECT_EQ(ErrorOf(doc), "walk.json: frames.rotations: missing (it is required)");
  doc = KeysDocument();
  doc["keys"].erase("duration");
  EXPECT_EQ(ErrorOf(doc), "walk.json: keys.duration: missing (it is required)");
  doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][0].erase("euler_deg");
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.keys[0]: missing rotation [x, y, z, w] or euler_deg "
            "[a0, a1, a2]");
  doc = DenseDocument();
  doc["skeleton"]["joints"][2].erase("offset");
  EXPECT_EQ(ErrorOf(doc), "walk.json: skeleton.joints[2].offset: missing (it is required)");
}

TEST(JsonClipTest, ExactlyOneOfFramesAndKeys) {
  json both = DenseDocument();
  both["keys"] = KeysDocument()["keys"];
  EXPECT_EQ(ErrorOf(both), "walk.json: holds both frames and keys; give exactly one");
  json neither = DenseDocument();
  neither.erase("frames");
  EXPECT_EQ(ErrorOf(neither),
            "walk.json: holds neither frames (dense) nor keys (keyframes); give exactly one");
}

TEST(JsonClipTest, QuaternionsAndAnglesHaveTheirLengths) {
  json doc = DenseDocument();
  doc["frames"]["rotations"][1][2] = {0, 0, 1};
  EXPECT_EQ(
      ErrorOf(doc),
      "walk.json: frames.rotations[1][2]: expected a quaternion [x, y, z, w], found 3 numbers");
  doc = DenseDocument();
  doc["frames"]["rotations"][0][0] = {0, 0, 0, 2};
  EXPECT_EQ(ErrorOf(doc), "walk.json: frames.rotations[0][0]: not a unit quaternion (length 2)");
  doc = DenseDocument();
  doc["frames"]["rotations"][1].erase(2);
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: frames.rotations[1]: expected 3 rotations (one per joint of the skeleton), "
            "found 2");
  doc = DenseDocument();
  doc["frames"]["rotations"].erase(1);
  EXPECT_EQ(ErrorOf(doc), "walk.json: frames.rotations: has 1 frames, but root_positions has 2");
  doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["euler_deg"] = {30, 0};
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.keys[1].euler_deg: expected 3 angles (in the track's "
            "order XYZ), found 2");
  doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["rotation"] = {0, 0, 0, 1};
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.keys[1]: give rotation or euler_deg, not both");
  doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["order"] = "XYY";
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.order: unknown Euler order 'XYY' (expected XYZ, XZY, "
            "YXZ, YZX, ZXY or ZYX)");
}

TEST(JsonClipTest, KeyTimesAscendInsideTheClip) {
  json doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][2]["t"] = 0.2;
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.keys[2].t: 0.2 is not after the previous key's 0.25 "
            "(key times ascend)");
  doc = KeysDocument();
  doc["keys"]["joints"]["LeftLeg"]["keys"][3]["t"] = 0.5;
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: keys.joints.LeftLeg.keys[3].t: 0.5 is not after the previous key's 0.5 "
            "(key times ascend)");
  doc = KeysDocument();
  doc["keys"]["root"][1]["t"] = 1.5;
  EXPECT_EQ(ErrorOf(doc), "walk.json: keys.root[1].t: 1.5 is outside the clip [0, 1]");
  doc = KeysDocument();
  doc["keys"]["duration"] = 0;
  EXPECT_EQ(ErrorOf(doc), "walk.json: keys.duration: expected a number above 0, found 0");
}

TEST(JsonClipTest, JointNamesMustExist) {
  json doc = KeysDocument();
  doc["keys"]["joints"]["Tail"] = {{"keys", {{{"t", 0}, {"rotation", {0, 0, 0, 1}}}}}};
  EXPECT_EQ(ErrorOf(doc), "walk.json: keys.joints.Tail: the skeleton has no joint named 'Tail'");
  doc = DenseDocument();
  doc["skeleton"]["joints"][2]["parent"] = "Hipz";
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: skeleton.joints[2].parent: no joint named 'Hipz' comes before this one "
            "(parents come first)");
  doc = DenseDocument();
  doc["skeleton"]["joints"][1]["parent"] = "LeftLeg";  // listed after its child
  EXPECT_NE(ErrorOf(doc).find("skeleton.joints[1].parent: no joint named 'LeftLeg' comes before"),
            std::string::npos);
  doc = DenseDocument();
  doc["skeleton"]["joints"][2]["name"] = "Spine";
  EXPECT_EQ(ErrorOf(doc), "walk.json: skeleton.joints[2].name: joint 'Spine' is listed twice");
  doc = DenseDocument();
  doc["skeleton"]["joints"][2]["parent"] = nullptr;
  EXPECT_NE(ErrorOf(doc).find("skeleton.joints[2].parent: only the first joint"),
            std::string::npos);
  doc = DenseDocument();
  doc["skeleton"]["end_sites"][0]["parent"] = "Head";
  EXPECT_EQ(ErrorOf(doc), "walk.json: skeleton.end_sites[0].parent: no joint named 'Head'");
}

TEST(JsonClipTest, FormatAndVersionAreChecked) {
  json doc = DenseDocument();
  doc["format"] = "motionkb-skeleton";
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: format: expected \"motionkb-clip\", found \"motionkb-skeleton\" (this is a "
            "skeleton document, not a clip)");
  doc = DenseDocument();
  doc["version"] = 2;
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: version: version 2 is not supported (this build reads version 1)");
  doc = DenseDocument();
  doc["version"] = 1.5;
  EXPECT_EQ(ErrorOf(doc),
            "walk.json: version: version 1.5 is not supported (this build reads version 1)");
  doc["version"] = "1";
  EXPECT_EQ(ErrorOf(doc), "walk.json: version: expected the number 1, found a string");
  doc["version"] = 1.0;
  EXPECT_EQ(ErrorOf(doc), "(parsed without error)");
  EXPECT_EQ(ErrorOf(json::array()), "walk.json: expected an object, found an array");
  doc = DenseDocument();
  doc["group"] = "a//b";
  EXPECT_EQ(ErrorOf(doc).rfind("walk.json: group: ", 0), 0u);
}

TEST(JsonClipTest, SyntaxErrorsNameTheLineAndColumn) {
  // The second comma on line 3 is column 16.
  const std::string text = "{\n  \"format\": \"motionkb-clip\",\n  \"version\": 1,,\n}\n";
  auto parsed = ParseJsonClip(text, "walk.json");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().message().rfind("walk.json:3:16: JSON syntax error: ", 0), 0u)
      << parsed.status().message();
  // A document cut short: the error is at its end (line 2, after "[1,").
  auto cut = ParseJsonClip("{\"a\":\n[1,", "cut.json");
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.status().message().rfind("cut.json:2:", 0), 0u) << cut.status().message();
  auto skeleton = ParseJsonSkeleton("\n\n   nope", "s.skeleton.json");
  ASSERT_FALSE(skeleton.ok());
  EXPECT_EQ(skeleton.status().message().rfind("s.skeleton.json:3:", 0), 0u)
      << skeleton.status().message();
}

TEST(JsonClipTest, WritersRefuseClipsThatDoNotFit) {
  const Skeleton skeleton = SmallSkeleton();
  Clip clip;
  clip.name = "bad";
  clip.joint_count = 2;
  clip.root_positions = {{0.0f, 0.0f, 0.0f}};
  clip.rotations = {glm::quat(1.0f, 0.0f, 0.0f, 0.0f), glm::quat(1.0f, 0.0f, 0.0f, 0.0f)};
  std::string text;
  EXPECT_FALSE(WriteJsonClip(skeleton, clip, {}, text).ok());
  KeyframeClip keys;
  keys.name = "bad";
  keys.duration = 1.0;
  keys.rotation_keys.resize(2);
  EXPECT_FALSE(WriteJsonKeyframeClip(skeleton, keys, {}, text).ok());
}

}  // namespace
}  // namespace motionkb
