// The gait facts in exported glTF files (animation.extras.motionkb.analysis, docs/gltf.md):
// written from the stored analysis in the documented form, read back by our reader and by
// three.js (as the AnimationClip's userData), clean under the Khronos validator, ignored on
// re-import (the library analyses the motion itself, and gets the same facts), and the same
// through a .gltf whose buffer is an external .bin.

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "app/library_export.h"
#include "app/library_import.h"
#include "db/library.h"
#include "exporters/gltf_writer.h"
#include "importers/gltf_extras.h"
#include "importers/gltf_reader.h"
#include "tests/support/gltf_test_fixtures.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// The JSON chunk of a GLB, parsed.
json GlbJson(const std::string& glb) {
  uint32_t length = 0;
  EXPECT_GE(glb.size(), 20u);
  if (glb.size() < 20) return nullptr;
  std::memcpy(&length, glb.data() + 12, 4);
  return json::parse(glb.substr(20, length));
}

// Every animation's extras, read by tinygltf as our importer reads them.
std::vector<tinygltf::Value> AnimationExtras(const std::string& glb) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  const bool loaded = loader.LoadBinaryFromMemory(
      &model, &error, &warning, reinterpret_cast<const unsigned char*>(glb.data()),
      static_cast<unsigned int>(glb.size()));
  EXPECT_TRUE(loaded) << error;
  std::vector<tinygltf::Value> out;
  for (const tinygltf::Animation& animation : model.animations) out.push_back(animation.extras);
  return out;
}

// A fact as written: present exactly when measured; angles in degrees.
void ExpectFact(const json& object, const char* key, float value, bool angle = false) {
  SCOPED_TRACE(key);
  if (std::isnan(value)) {
    EXPECT_FALSE(object.contains(key)) << object.dump();
    return;
  }
  ASSERT_TRUE(object.contains(key)) << object.dump();
  ASSERT_TRUE(object[key].is_number());
  if (angle) {
    EXPECT_NEAR(object[key].get<double>(), value * kDegreesPerRadian, 1e-4);
  } else {
    EXPECT_EQ(object[key].get<float>(), value);  // the float itself, in its shortest form
  }
}

void ExpectFacts(const json& object, const MotionFacts& facts) {
  ExpectFact(object, "speed", facts.speed);
  ExpectFact(object, "stride", facts.stride);
  ExpectFact(object, "cadence", facts.cadence);
  ExpectFact(object, "turn_rate_deg", facts.turn_rate, true);
  ExpectFact(object, "travel_heading_deg", facts.travel_heading, true);
  ExpectFact(object, "travel_direction_deg", facts.travel_direction, true);
  ExpectFact(object, "vertical_range", facts.vertical_range);
}

// The written analysis object against the stored analysis, member by member (docs/gltf.md).
void ExpectDocumentedForm(const json& written, const ClipAnalysis& stored) {
  ASSERT_TRUE(written.is_object()) << written.dump();
  EXPECT_EQ(written["version"], stored.version);
  EXPECT_EQ(written["gait"], GaitClassName(stored.gait));
  EXPECT_EQ(written["feet"], FeetSourceName(stored.feet));
  EXPECT_EQ(written["note"], stored.note);
  EXPECT_EQ(written["step_count"], stored.step_count);
  EXPECT_EQ(written["max_flight_seconds"].get<float>(), stored.max_flight_seconds);
  ExpectFact(written, "leg_length", stored.leg_length);
  ExpectFact(written, "ground_height", stored.ground_height);
  ExpectFact(written, "speed_min", stored.speed_min);
  ExpectFact(written, "speed_max", stored.speed_max);
  ExpectFact(written, "facing_start_deg", stored.facing_start, true);
  ExpectFact(written, "facing_end_deg", stored.facing_end, true);
  ExpectFact(written, "turn_angle_deg", stored.turn_angle, true);
  ExpectFacts(written["facts"], stored.facts);
  const auto key_time = [&](int frame) { return static_cast<float>(frame / stored.fps); };
  ASSERT_EQ(written.contains("contacts"), !stored.contacts.empty());
  if (!stored.contacts.empty()) {
    ASSERT_EQ(written["contacts"].size(), stored.contacts.size());
    for (size_t i = 0; i < stored.contacts.size(); ++i) {
      const json& c = written["contacts"][i];
      const FootContact& s = stored.contacts[i];
      EXPECT_EQ(c["foot"], s.foot == Side::kLeft ? "left" : "right") << i;
      EXPECT_EQ(c["first_frame"], s.first) << i;
      EXPECT_EQ(c["last_frame"], s.last) << i;
      EXPECT_EQ(c["step"], s.step) << i;
      EXPECT_EQ(c["start_time"].get<float>(), key_time(s.first)) << i;
      EXPECT_EQ(c["end_time"].get<float>(), key_time(s.last)) << i;
    }
  }
  ASSERT_EQ(written.contains("cycles"), !stored.cycles.empty());
  if (!stored.cycles.empty()) {
    ASSERT_EQ(written["cycles"].size(), stored.cycles.size());
    for (size_t i = 0; i < stored.cycles.size(); ++i) {
      const json& c = written["cycles"][i];
      const GaitCycle& s = stored.cycles[i];
      EXPECT_EQ(c["foot"], s.foot == Side::kLeft ? "left" : "right") << i;
      EXPECT_EQ(c["first_frame"], s.first) << i;
      EXPECT_EQ(c["last_frame"], s.last) << i;
      EXPECT_EQ(c["gait"], GaitClassName(s.gait)) << i;
      EXPECT_EQ(c["start_time"].get<float>(), key_time(s.first)) << i;
      ExpectFacts(c["facts"], s.facts);
    }
  }
}

// Two facts agree: both unmeasured, or within `tolerance` (relative, with an absolute floor).
void ExpectSameFact(float a, float b, double tolerance, const std::string& what) {
  if (std::isnan(a) || std::isnan(b)) {
    EXPECT_EQ(std::isnan(a), std::isnan(b)) << what << ": " << a << " vs " << b;
    return;
  }
  EXPECT_NEAR(a, b, tolerance * std::max(1.0f, std::abs(a))) << what;
}

void ExpectSameFacts(const MotionFacts& a, const MotionFacts& b, double tolerance,
                     const std::string& what) {
  ExpectSameFact(a.speed, b.speed, tolerance, what + " speed");
  ExpectSameFact(a.stride, b.stride, tolerance, what + " stride");
  ExpectSameFact(a.cadence, b.cadence, tolerance, what + " cadence");
  ExpectSameFact(a.turn_rate, b.turn_rate, tolerance, what + " turn_rate");
  ExpectSameFact(a.travel_heading, b.travel_heading, tolerance, what + " travel_heading");
  ExpectSameFact(a.travel_direction, b.travel_direction, tolerance, what + " travel_direction");
  ExpectSameFact(a.vertical_range, b.vertical_range, tolerance, what + " vertical_range");
}

// Two analyses of one motion agree: the same contacts, steps and cycles, facts within
// `tolerance`.
void ExpectSameAnalysis(const ClipAnalysis& a, const ClipAnalysis& b, double tolerance) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.frame_count, b.frame_count);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.feet, b.feet);
  EXPECT_EQ(a.note, b.note);
  EXPECT_EQ(a.gait, b.gait) << GaitClassName(a.gait) << " vs " << GaitClassName(b.gait);
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_EQ(ContactsText(a), ContactsText(b));
  ExpectSameFact(a.leg_length, b.leg_length, tolerance, "leg_length");
  ExpectSameFact(a.ground_height, b.ground_height, tolerance, "ground_height");
  ExpectSameFacts(a.facts, b.facts, tolerance, "clip");
  ExpectSameFact(a.speed_min, b.speed_min, tolerance, "speed_min");
  ExpectSameFact(a.speed_max, b.speed_max, tolerance, "speed_max");
  ExpectSameFact(a.facing_start, b.facing_start, tolerance, "facing_start");
  ExpectSameFact(a.facing_end, b.facing_end, tolerance, "facing_end");
  ExpectSameFact(a.turn_angle, b.turn_angle, tolerance, "turn_angle");
  ExpectSameFact(a.max_flight_seconds, b.max_flight_seconds, tolerance, "max_flight_seconds");
  ASSERT_EQ(a.cycles.size(), b.cycles.size());
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    EXPECT_EQ(a.cycles[i].foot, b.cycles[i].foot) << i;
    EXPECT_EQ(a.cycles[i].first, b.cycles[i].first) << i;
    EXPECT_EQ(a.cycles[i].last, b.cycles[i].last) << i;
    EXPECT_EQ(a.cycles[i].gait, b.cycles[i].gait) << i;
    ExpectSameFacts(a.cycles[i].facts, b.cycles[i].facts, tolerance, "cycle " + std::to_string(i));
  }
}

// A library of three analysed clips: a straight walk, a run curving left (both with feet the
// analysis finds), and a clip of a skeleton without feet (no gait facts, some unmeasured).
class GltfAnalysisTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(library).value();
    testing::GaitSpec walk;
    walk.seconds = 4.0;
    testing::GaitSpec run;
    run.run = true;
    run.speed = 3.0;
    run.cadence = 170.0;
    run.turn_rate = 0.4;
    run.seconds = 3.0;
    run.fps = 60.0;
    testing::SyntheticGait walking = testing::MakeGait(walk);
    Store(walking.skeleton, walking.clip, "walk", "locomotion/walk");
    testing::SyntheticGait running = testing::MakeGait(run);
    Store(running.skeleton, running.clip, "run_left", "locomotion/run");
    ImportedMotion footless = testing::SyntheticClip("footless", 40);
    Store(footless.skeleton, footless.clip, "footless", "other");
  }

  void Store(const Skeleton& skeleton_in, Clip clip, const std::string& name,
             const std::string& group) {
    auto skeleton = library_->PutSkeleton(skeleton_in);
    ASSERT_TRUE(skeleton.ok()) << skeleton.status().ToString();
    clip.skeleton_id = *skeleton;
    clip.name = name;
    clip.group = group;
    auto id = library_->PutClip(clip);
    ASSERT_TRUE(id.ok()) << id.status().ToString();
    auto analysis = library_->GetClipAnalysis(*id);
    ASSERT_TRUE(analysis.ok()) << analysis.status().ToString();
    ids_[name] = *id;
    stored_[name] = *analysis;
  }

  ExportedFile Export(const std::vector<std::string>& clips, ExportOptions options = {}) {
    auto file = ExportClips(*library_, clips, "", options);
    EXPECT_TRUE(file.ok()) << file.status().ToString();
    return file.ok() ? std::move(file).value() : ExportedFile{};
  }

  testing::TempDir temp_;
  std::unique_ptr<Library> library_;
  std::map<std::string, int64_t> ids_;
  std::map<std::string, ClipAnalysis> stored_;
};

TEST_F(GltfAnalysisTest, AnimationExtrasCarryTheStoredAnalysisInTheDocumentedForm) {
  // The clips the analysis measured as intended (else the test below proves little).
  EXPECT_EQ(stored_["walk"].gait, GaitClass::kWalk);
  EXPECT_EQ(stored_["run_left"].gait, GaitClass::kRun);
  EXPECT_GT(stored_["run_left"].facts.turn_rate, 0.3f);
  EXPECT_GT(stored_["walk"].step_count, 4);
  EXPECT_EQ(stored_["footless"].feet, FeetSource::kNone);
  EXPECT_TRUE(std::isnan(stored_["footless"].facts.cadence));

  const ExportedFile file = Export({"walk", "run_left", "footless"});
  const json document = GlbJson(file.bytes);
  ASSERT_EQ(document["animations"].size(), 3u);
  const std::vector<tinygltf::Value> extras = AnimationExtras(file.bytes);
  ASSERT_EQ(extras.size(), 3u);
  for (size_t a = 0; a < 3; ++a) {
    const std::string name = document["animations"][a]["name"];
    SCOPED_TRACE(name);
    const ClipAnalysis& stored = stored_.at(name);
    ExpectDocumentedForm(document["animations"][a]["extras"]["motionkb"]["analysis"], stored);
    // Our reader gives the stored analysis back (angles through degrees: within float
    // rounding).
    const std::optional<ClipAnalysis> read = gltf_extras::ReadAnimationAnalysis(extras[a]);
    ASSERT_TRUE(read.has_value());
    ExpectSameAnalysis(*read, stored, 1e-6);
    for (size_t c = 0; c < stored.contacts.size(); ++c) {
      EXPECT_EQ(read->contacts[c].step, stored.contacts[c].step) << c;
    }
  }
  // A footless clip says why it has no gait facts, and writes no contacts or cycles.
  const json& footless = document["animations"][2]["extras"]["motionkb"]["analysis"];
  EXPECT_EQ(footless["gait"], "unknown");
  EXPECT_FALSE(footless["note"].get<std::string>().empty());
  EXPECT_FALSE(footless.contains("contacts"));
  EXPECT_FALSE(footless["facts"].contains("cadence"));
}

TEST_F(GltfAnalysisTest, ReadingToleratesWhatItDoesNotKnowAndDropsWhatIsMalformed) {
  // No analysis, or one without a version: nothing.
  EXPECT_FALSE(gltf_extras::ReadAnimationAnalysis(tinygltf::Value()).has_value());
  ExportOptions options;
  options.format = ExportFormat::kGltf;  // JSON with the buffer as a data: URI, easy to edit
  json document = json::parse(Export({"walk"}, options).bytes);
  auto read_back = [&]() -> std::optional<ClipAnalysis> {
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string error, warning;
    const std::string text = document.dump();
    EXPECT_TRUE(loader.LoadASCIIFromString(&model, &error, &warning, text.data(),
                                           static_cast<unsigned int>(text.size()), ""))
        << error;
    return model.animations.empty()
               ? std::nullopt
               : gltf_extras::ReadAnimationAnalysis(model.animations[0].extras);
  };
  json& ours = document["animations"][0]["extras"]["motionkb"]["analysis"];
  ASSERT_TRUE(read_back().has_value());

  ours["gait"] = "moonwalk";                 // unknown: unknown
  ours["facts"]["speed"] = "fast";           // wrong type: unmeasured
  ours["contacts"][0].erase("first_frame");  // malformed: left out
  ours["contacts"][1]["last_frame"] = -1;    // out of order: left out
  ours["cycles"][0]["foot"] = "middle";      // malformed: left out
  ours["future_member"] = {{"x", 1}};        // unknown members are ignored
  auto read = read_back();
  ASSERT_TRUE(read.has_value());
  const ClipAnalysis& stored = stored_["walk"];
  EXPECT_EQ(read->gait, GaitClass::kUnknown);
  EXPECT_TRUE(std::isnan(read->facts.speed));
  EXPECT_EQ(read->facts.stride, stored.facts.stride);
  EXPECT_EQ(read->contacts.size(), stored.contacts.size() - 2);
  EXPECT_EQ(read->cycles.size(), stored.cycles.size() - 1);
  EXPECT_EQ(read->step_count, stored.step_count);

  ours.erase("version");
  EXPECT_FALSE(read_back().has_value());
}

TEST_F(GltfAnalysisTest, ReimportIgnoresTheExtrasAndAnalysesTheMotionToTheSameFacts) {
  // (The importer takes a file's first character: walk and run_left share a skeleton.)
  const std::string both = temp_.Write("both.glb", Export({"walk", "run_left"}).bytes);
  const std::string footless = temp_.Write("footless.glb", Export({"footless"}).bytes);
  // A file whose analysis extras were changed to nonsense; its motion is unchanged.
  ExportOptions gltf;
  gltf.format = ExportFormat::kGltf;
  json text = json::parse(Export({"walk"}, gltf).bytes);
  json& lie = text["animations"][0]["extras"]["motionkb"]["analysis"];
  lie["gait"] = "jump";
  lie["step_count"] = 99;
  lie["facts"]["speed"] = 42.0;
  const std::string edited = temp_.Write("walk.gltf", text.dump());

  for (const auto& [files, names] :
       std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>>{
           {{both, footless}, {"walk", "run_left", "footless"}}, {{edited}, {"walk"}}}) {
    testing::TempDir other;
    auto second = Library::Open(other.File("second.mkb"));
    ASSERT_TRUE(second.ok());
    const ImportReport report = ImportMotionFiles(**second, files, {});
    ASSERT_TRUE(report.ok()) << report.files[0].error;
    for (const std::string& name : names) {
      SCOPED_TRACE(files[0] + " " + name);
      auto info = (*second)->FindClip(name);
      ASSERT_TRUE(info.ok()) << info.status().ToString();
      auto again = (*second)->GetClipAnalysis(info->id);
      ASSERT_TRUE(again.ok()) << again.status().ToString();
      // Analysed from the motion (float32 keys, quaternions renormalised): the same contacts,
      // steps and cycles, facts within a part in 10^4.
      ExpectSameAnalysis(*again, stored_.at(name), 1e-4);
    }
  }
}

TEST_F(GltfAnalysisTest, TheWriterRefusesAnalysesThatDoNotFitTheClips) {
  const testing::SyntheticGait gait = testing::MakeGait({});
  const ClipAnalysis& stored = stored_["walk"];
  GltfCharacter character{"", &gait.skeleton, {&gait.clip}, nullptr, {&stored, &stored}};
  std::string out;
  Status two = WriteGltf({&character, 1}, {}, out);
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.message(),
            "skeleton 'synthetic humanoid': 2 analyses for 1 clips (give one per clip, or none)");
  ClipAnalysis shorter = stored;
  shorter.frame_count = gait.clip.frame_count() - 1;
  character.analyses = {&shorter};
  Clip named = gait.clip;
  named.name = "walk6";
  character.clips = {&named};
  Status stale = WriteGltf({&character, 1}, {}, out);
  ASSERT_FALSE(stale.ok());
  EXPECT_EQ(stale.message(), "clip 'walk6': its analysis covers " +
                                 std::to_string(shorter.frame_count) + " frames, the clip has " +
                                 std::to_string(gait.clip.frame_count()));
  character.analyses = {nullptr};  // a clip without an analysis writes none
  ASSERT_TRUE(WriteGltf({&character, 1}, {}, out).ok());
  EXPECT_FALSE(GlbJson(out)["animations"][0]["extras"]["motionkb"].contains("analysis"));
}

// Node indices of the first character's joints are 0..J-1 (docs/gltf.md, node order).
TEST_F(GltfAnalysisTest, ValidatorAndThreeJsReadTheAnalysisAndTheExternalBuffer) {
  const fs::path dir = temp_.path() / "external";
  fs::create_directories(dir);
  const ExportedFile glb = Export({"walk", "run_left", "footless"});
  std::ofstream(dir / "scene.glb", std::ios::binary) << glb.bytes;
  ExportOptions options;
  options.format = ExportFormat::kGltf;
  options.buffer_uri = GltfFileUri("run left + bin.bin");
  EXPECT_EQ(options.buffer_uri, "run%20left%20%2B%20bin.bin");
  const ExportedFile gltf = Export({"run_left"}, options);
  ASSERT_FALSE(gltf.external_buffer.empty());
  const json document = json::parse(gltf.bytes);
  EXPECT_EQ(document["buffers"][0]["uri"], options.buffer_uri);
  EXPECT_EQ(document["buffers"][0]["byteLength"], gltf.external_buffer.size());
  std::ofstream(dir / "run.gltf", std::ios::binary) << gltf.bytes;
  std::ofstream(dir / "run left + bin.bin", std::ios::binary) << gltf.external_buffer;

  // Our reader reads the external buffer back.
  auto motions = ReadGltfFile((dir / "run.gltf").string());
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  ASSERT_EQ(motions->clips.size(), 1u);
  auto run = library_->ReadClip(ids_["run_left"]);
  auto run_skeleton = library_->GetSkeleton(run->skeleton_id);
  ASSERT_TRUE(run.ok() && run_skeleton.ok());
  EXPECT_LT(testing::MaxWorldDistanceMm(*run_skeleton, *run, motions->skeleton, motions->clips[0]),
            0.1);

  json report;
  std::string why;
  if (!testing::RunNodeScript("validate_gltf.mjs", {dir.string()}, {"gltf-validator"}, &report,
                              &why)) {
    GTEST_SKIP() << why;
  }
  ASSERT_EQ(report["files"].size(), 2u);
  for (const auto& file : report["files"]) {
    EXPECT_EQ(file["errors"], 0) << file.dump();
    EXPECT_EQ(file["warnings"], 0) << file.dump();
  }

  // three.js: each animation's userData is the extras we wrote, and the external buffer's
  // motion plays as ours at the key times of several frames.
  const std::vector<int> frames = {0, 17, 90, run->frame_count() - 1};
  std::string times;
  for (int f : frames) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", static_cast<float>(f / run->fps));
    times += (times.empty() ? "" : ",") + std::string(text);
  }
  json three;
  ASSERT_TRUE(testing::RunNodeScript(
      "gltf_world_positions.mjs",
      {"--times", times, (dir / "run.gltf").string(), (dir / "scene.glb").string()}, {"three"},
      &three, &why))
      << why;
  ASSERT_EQ(three["files"].size(), 2u);
  const json written = GlbJson(glb.bytes);
  const json& scene = three["files"][1];
  ASSERT_EQ(scene["animations"].size(), 3u);
  for (size_t a = 0; a < 3; ++a) {
    EXPECT_EQ(scene["animations"][a]["userData"], written["animations"][a]["extras"]) << a;
    ExpectDocumentedForm(scene["animations"][a]["userData"]["motionkb"]["analysis"],
                         stored_.at(written["animations"][a]["name"]));
  }
  const json& external = three["files"][0]["animations"][0];
  EXPECT_EQ(external["userData"], document["animations"][0]["extras"]);
  const std::vector<glm::vec3> ours = testing::WorldPositions(*run_skeleton, *run);
  const int joints = run_skeleton->joint_count();
  int compared = 0;
  for (size_t s = 0; s < frames.size(); ++s) {
    for (const auto& node : external["samples"][s]["nodes"]) {
      const int j = node["node"];
      if (j >= joints) continue;  // end sites
      const glm::vec3 theirs(node["position"][0].get<float>(), node["position"][1].get<float>(),
                             node["position"][2].get<float>());
      EXPECT_LT(1000.0 * glm::length(theirs - ours[static_cast<size_t>(frames[s]) * joints + j]),
                0.1)
          << "frame " << frames[s] << " joint " << run_skeleton->joints[j].name;
      ++compared;
    }
  }
  EXPECT_EQ(compared, static_cast<int>(frames.size()) * joints);
}

// Bandai clips of several kinds: the extras are the stored analysis, and a re-import analyses
// the motion to the same facts.
TEST(GltfAnalysisBandai, ExtrasCarryTheStoredAnalysisAndReimportAgrees) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  std::vector<std::string> chosen;
  for (const char* name : {"dataset-1_walk_normal_001", "dataset-1_run_active_001",
                           "dataset-1_walk-left_normal_001", "dataset-1_byebye_active_001",
                           "dataset-1_bow_active_001", "dataset-1_walk-back_active_001"}) {
    const fs::path path = dir / (std::string(name) + ".bvh");
    if (fs::exists(path)) chosen.push_back(path.string());
  }
  ASSERT_GE(chosen.size(), 4u) << "the chosen Bandai clips are missing";
  testing::TempDir temp;
  auto library = Library::Open(temp.File("bandai.mkb"));
  auto second = Library::Open(temp.File("second.mkb"));
  ASSERT_TRUE(library.ok() && second.ok());
  ImportOptions options;
  options.group = "bandai";
  ASSERT_TRUE(ImportMotionFiles(**library, chosen, options).ok());
  auto clips = (*library)->ListClips();
  ASSERT_TRUE(clips.ok());
  ASSERT_EQ(clips->size(), chosen.size());
  std::set<std::string> gaits;
  for (const ClipInfo& info : *clips) {
    SCOPED_TRACE(info.name);
    auto stored = (*library)->GetClipAnalysis(info.id);
    ASSERT_TRUE(stored.ok());
    gaits.insert(GaitClassName(stored->gait));
    auto file = ExportClips(**library, {info.name}, "", {});
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    const json document = GlbJson(file->bytes);
    ExpectDocumentedForm(document["animations"][0]["extras"]["motionkb"]["analysis"], *stored);
    const auto read = gltf_extras::ReadAnimationAnalysis(AnimationExtras(file->bytes)[0]);
    ASSERT_TRUE(read.has_value());
    ExpectSameAnalysis(*read, *stored, 1e-6);
    const std::string path = temp.Write(info.name + ".glb", file->bytes);
    ASSERT_TRUE(ImportMotionFiles(**second, {path}, {}).ok());
    auto back = (*second)->FindClip(info.name);
    ASSERT_TRUE(back.ok());
    auto again = (*second)->GetClipAnalysis(back->id);
    ASSERT_TRUE(again.ok());
    ExpectSameAnalysis(*again, *stored, 1e-4);
  }
  EXPECT_GE(gaits.size(), 3u);  // walk, run and stationary (or jump) at least
}

}  // namespace
}  // namespace motionkb
