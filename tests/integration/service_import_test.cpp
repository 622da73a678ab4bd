// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Import and clip bodies: files reported one by one, GLB, glTF
// JSON and JSON clip bodies.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "app/library_export.h"
#include "db/frame_blob.h"
#include "db/library.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectFieldProblem;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::ServiceTest;

TEST_F(ServiceTest, ImportReportsEachFileAndKeepsOnlyTheGoodOnes) {
  Start();
  httplib::MultipartFormDataItems items = {
      {"file", MarkedBvh(8, 1), "run_fast_01.bvh", "application/octet-stream"},
      {"file", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n", "run_broken_02.bvh",
       "application/octet-stream"},
      {"file", MarkedBvh(9, 2), "run_slow_03.bvh", "application/octet-stream"},
  };
  auto res = client_->Post("/v1/import?group=run&pattern=run_{pace}_{_}&tag=source=test",
                           As("admin"), items);
  ASSERT_TRUE(res) << "no response";
  ExpectProblem(res, 422, "run_broken_02.bvh");
  json report = json::parse(res->body)["report"];
  EXPECT_EQ(report["clips"], 2);
  EXPECT_EQ(report["failed"], 1);
  ASSERT_EQ(report["results"].size(), 3u);
  EXPECT_TRUE(report["results"][0]["ok"].get<bool>());
  EXPECT_FALSE(report["results"][1]["ok"].get<bool>());
  // The error names the file as sent (and its line), never the server's temporary folder.
  const std::string error = report["results"][1]["error"];
  EXPECT_EQ(error.rfind("run_broken_02.bvh:", 0), 0u) << error;
  EXPECT_EQ(error.find("/tmp"), std::string::npos) << error;
  auto fast = json::parse(client_->Get("/v1/clips/run_fast_01", As("reader"))->body);
  EXPECT_EQ(fast["group"], "run");
  EXPECT_EQ(fast["tags"]["pace"], "fast");
  EXPECT_EQ(fast["tags"]["source"], "test");
  ExpectProblem(client_->Get("/v1/clips/run_broken_02", As("reader")), 404);

  // A raw body needs a file name; a good one is stored.
  ExpectProblem(client_->Post("/v1/import", As("admin"), MarkedBvh(3, 1), "application/x-bvh"), 400,
                "filename");
  auto raw = client_->Post("/v1/import?filename=solo.bvh", As("admin"), MarkedBvh(3, 1),
                           "application/x-bvh");
  ASSERT_TRUE(raw && raw->status == 200) << (raw ? raw->body : "");
  EXPECT_EQ(json::parse(raw->body)["clips"], 1);
  // A failing import alone changes nothing.
  const std::string before = Fingerprint();
  ExpectProblem(client_->Post("/v1/import?filename=bad.bvh", As("admin"), "MOTION\n", "text/plain"),
                422);
  ExpectProblem(
      client_->Post("/v1/import?filename=x.bvh&pattern={", As("admin"), "x", "text/plain"), 400,
      "pattern");
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, GlbBodiesBecomeClipsAndRevisions) {
  Start();
  auto glb = [&](const std::string& clip) {
    auto res = client_->Get("/v1/clips/" + clip + "/export?format=glb", As("reader"));
    EXPECT_TRUE(res && res->status == 200);
    return res ? res->body : std::string();
  };
  const std::string walk_a = glb("walk_a");
  ASSERT_EQ(walk_a.substr(0, 4), "glTF");
  auto posted = client_->Post("/v1/clips?name=walk_glb&group=from_gltf", As("author"), walk_a,
                              "model/gltf-binary");
  ASSERT_TRUE(posted && posted->status == 201) << (posted ? posted->body : "");
  const json clip = json::parse(posted->body);
  const json original = json::parse(client_->Get("/v1/clips/walk_a", As("reader"))->body);
  EXPECT_EQ(clip["frame_count"], 30);
  EXPECT_EQ(clip["group"], "from_gltf");
  EXPECT_EQ(clip["tags"]["style"], "normal");  // from the file's extras
  // A glTF round trip loses nothing: the original source is restored from the extras.
  EXPECT_EQ(clip["source_file"], original["source_file"]);
  EXPECT_EQ(clip["content_hash"], original["content_hash"]);
  auto frames = [&](const std::string& name) {
    auto res = client_->Get("/v1/clips/" + name + "/frames?format=f32", As("reader"));
    EXPECT_TRUE(res && res->status == 200);
    Clip decoded;
    const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(res->body.data()),
                                         res->body.size());
    EXPECT_TRUE(DecodeFrameBlob(bytes, 3, decoded).ok());
    return decoded;
  };
  const Clip a = frames("walk_a"), b = frames("walk_glb");
  ASSERT_EQ(a.frame_count(), b.frame_count());
  EXPECT_EQ(a.root_positions, b.root_positions);
  for (size_t i = 0; i < a.rotations.size(); ++i) {
    EXPECT_GT(std::abs(glm::dot(a.rotations[i], b.rotations[i])), 1.0f - 1e-6f) << i;
  }
  EXPECT_TRUE(
      json::parse(client_->Get("/v1/clips/walk_glb", As("reader"))->body)["analysis"].is_object());

  // A new revision from a GLB body.
  httplib::Headers current = As("author");
  current.emplace("If-Match", posted->get_header_value("ETag"));
  auto revised = client_->Put("/v1/clips/walk_glb", current, glb("walk_b"), "model/gltf-binary");
  ASSERT_TRUE(revised && revised->status == 200) << (revised ? revised->body : "");
  EXPECT_EQ(json::parse(revised->body)["revision"], 2);
  EXPECT_EQ(json::parse(revised->body)["frame_count"], 40);

  // Bad GLB bodies are 400s that name the upload, and change nothing.
  const std::string before = Fingerprint();
  std::string two;
  {
    OpenOptions options;
    options.read_only = true;
    auto library = Library::Open(library_, options);
    ASSERT_TRUE(library.ok());
    ExportOptions glb_options;
    auto file = ExportClips(**library, {"walk_a", "walk_b"}, "", glb_options);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    two = file->bytes;
  }
  ExpectProblem(client_->Post("/v1/clips?name=two", As("author"), two, "model/gltf-binary"), 400,
                "two.glb: holds 2 animations");
  ExpectProblem(
      client_->Post("/v1/clips?name=cut", As("author"), walk_a.substr(0, 300), "model/gltf-binary"),
      400, "cut.glb:");
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, JsonClipBodiesInDenseAndKeyframeForms) {
  Start();
  // Dense form, inline skeleton of one joint: two frames, the root 0.25 m further in z.
  const std::string dense = R"({"format": "motionkb-clip", "version": 1, "name": "dense",
      "fps": 10, "skeleton": {"name": "stick", "joints": [
        {"name": "Hips", "parent": null, "offset": [0, 1, 0]}]},
      "frames": {"root_positions": [[0, 1, 0], [0, 1, 0.25]],
                 "rotations": [[[0, 0, 0, 1]], [[0, 0.6, 0, 0.8]]]}})";
  auto posted = client_->Post("/v1/clips?group=authored", As("author"), dense, "application/json");
  ASSERT_TRUE(posted && posted->status == 201) << (posted ? posted->body : "");
  const json clip = json::parse(posted->body);
  EXPECT_EQ(clip["name"], "dense");
  EXPECT_EQ(clip["group"], "authored");
  EXPECT_EQ(clip["frame_count"], 2);
  EXPECT_EQ(clip["joint_count"], 1);
  const json frames =
      json::parse(client_->Get("/v1/clips/dense/frames?format=json", As("reader"))->body);
  EXPECT_FLOAT_EQ(frames["root_positions"][1][2].get<float>(), 0.25f);
  EXPECT_FLOAT_EQ(frames["rotations"][1][0][1].get<float>(), 0.6f);

  // Keyframe form against the stored three-joint skeleton, by id: 1 s at 10 fps is 11 frames.
  const json skeletons = json::parse(client_->Get("/v1/skeletons", As("reader"))->body);
  int64_t three = 0;
  for (const json& s : skeletons["skeletons"]) {
    if (s["joint_count"] == 3) three = s["id"].get<int64_t>();
  }
  ASSERT_GT(three, 0) << skeletons;
  auto keyed = [&](double end_z) {
    return R"({"format": "motionkb-clip", "version": 1, "name": "keyed", "fps": 10,
        "skeleton": "#)" +
           std::to_string(three) + R"(", "tags": {"gait": "walk"},
        "keys": {"duration": 1.0, "root": [{"t": 0, "position": [0, 0.9, 0]},
                                           {"t": 1, "position": [0, 0.9, )" +
           std::to_string(end_z) + R"(]}],
                 "joints": {"Spine": {"keys": [{"t": 0, "euler_deg": [0, 0, 0]},
                                               {"t": 1, "euler_deg": [0, 30, 0]}]}}}})";
  };
  auto put_keys = client_->Post("/v1/clips", As("author"), keyed(1.0), "application/json");
  ASSERT_TRUE(put_keys && put_keys->status == 201) << (put_keys ? put_keys->body : "");
  const json keyed_clip = json::parse(put_keys->body);
  EXPECT_EQ(keyed_clip["frame_count"], 11);
  EXPECT_EQ(keyed_clip["skeleton_id"], three);
  EXPECT_EQ(keyed_clip["tags"]["gait"], "walk");
  // The keys are stored: the JSON export gives them back.
  auto exported = client_->Get("/v1/clips/keyed/export?format=json", As("reader"));
  ASSERT_TRUE(exported && exported->status == 200);
  EXPECT_TRUE(json::parse(exported->body).contains("keys")) << exported->body;
  const json keyed_frames =
      json::parse(client_->Get("/v1/clips/keyed/frames?format=json", As("reader"))->body);
  EXPECT_NEAR(keyed_frames["root_positions"][10][2].get<double>(), 1.0, 1e-5);

  // A new revision from keys: the root now ends at z = 2.
  httplib::Headers current = As("author");
  current.emplace("If-Match", put_keys->get_header_value("ETag"));
  auto revised = client_->Put("/v1/clips/keyed", current, keyed(2.0), "application/json");
  ASSERT_TRUE(revised && revised->status == 200) << (revised ? revised->body : "");
  EXPECT_EQ(json::parse(revised->body)["revision"], 2);
  const json revised_frames =
      json::parse(client_->Get("/v1/clips/keyed/frames?format=json", As("reader"))->body);
  EXPECT_NEAR(revised_frames["root_positions"][10][2].get<double>(), 2.0, 1e-5);

  // Bad documents are 4xx problems naming the field, and change nothing.
  const std::string before = Fingerprint();
  std::string bad_rotation = dense;
  bad_rotation.replace(bad_rotation.find("[0, 0.6, 0, 0.8]"), 16, "[0, 0.6, 0]");
  ExpectProblem(client_->Post("/v1/clips?name=bad", As("author"), bad_rotation, "application/json"),
                400, "frames.rotations[1][0]");
  std::string file_reference = keyed(1.0);
  file_reference.replace(file_reference.find("\"#"), 2 + std::to_string(three).size(),
                         "\"humanoid.skeleton.json");
  auto refused =
      client_->Post("/v1/clips?name=file_ref", As("author"), file_reference, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_GE(refused->status, 400);
  EXPECT_LT(refused->status, 500);
  ExpectProblem(refused, refused->status, "skeleton: 'humanoid.skeleton.json'");
  std::string no_skeleton = keyed(1.0);
  no_skeleton.replace(no_skeleton.find("\"#"), 2, "\"#9999");
  auto missing =
      client_->Post("/v1/clips?name=missing", As("author"), no_skeleton, "application/json");
  ASSERT_TRUE(missing);
  EXPECT_GE(missing->status, 400);
  EXPECT_LT(missing->status, 500);
  std::string unknown_joint = keyed(1.0);
  unknown_joint.replace(unknown_joint.find("\"Spine\""), 7, "\"Tail\"");
  ExpectProblem(
      client_->Post("/v1/clips?name=tail", As("author"), unknown_joint, "application/json"), 400,
      "keys.joints.Tail");
  ExpectProblem(client_->Post("/v1/clips", As("author"), keyed(1.0), "application/json"), 409);
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, GltfJsonBodiesNeedEmbeddedBuffers) {
  Start();
  auto exported = client_->Get("/v1/clips/walk_b/export?format=gltf", As("reader"));
  ASSERT_TRUE(exported && exported->status == 200);
  const json gltf = json::parse(exported->body);
  ASSERT_EQ(gltf["buffers"][0]["uri"].get<std::string>().rfind("data:", 0), 0u);
  auto posted = client_->Post("/v1/clips?name=walk_gltf&group=from_gltf", As("author"),
                              exported->body, "model/gltf+json");
  ASSERT_TRUE(posted && posted->status == 201) << (posted ? posted->body : "");
  const json clip = json::parse(posted->body);
  EXPECT_EQ(clip["frame_count"], 40);
  EXPECT_EQ(clip["group"], "from_gltf");
  const json a = json::parse(client_->Get("/v1/clips/walk_b/frames", As("reader"))->body);
  const json b = json::parse(client_->Get("/v1/clips/walk_gltf/frames", As("reader"))->body);
  EXPECT_EQ(a["root_positions"], b["root_positions"]);
  // A revision from a .gltf body.
  httplib::Headers current = As("author");
  current.emplace("If-Match", posted->get_header_value("ETag"));
  auto walk_a = client_->Get("/v1/clips/walk_a/export?format=gltf", As("reader"));
  auto revised = client_->Put("/v1/clips/walk_gltf", current, walk_a->body, "model/gltf+json");
  ASSERT_TRUE(revised && revised->status == 200) << (revised ? revised->body : "");
  EXPECT_EQ(json::parse(revised->body)["frame_count"], 30);

  // A buffer in a file beside the upload cannot be fetched: a 400 naming it; nothing stored.
  const std::string before = Fingerprint();
  json external = gltf;
  external["buffers"][0]["uri"] = "walk_b.bin";
  ExpectFieldProblem(
      client_->Post("/v1/clips?name=external", As("author"), external.dump(), "model/gltf+json"),
      400, "buffers[0].uri", "external.gltf: buffers[0].uri is the external file 'walk_b.bin'");
  external["buffers"][0]["uri"] = "../../etc/passwd";
  ExpectFieldProblem(
      client_->Post("/v1/clips?name=external", As("author"), external.dump(), "model/gltf+json"),
      400, "buffers[0].uri", "'../../etc/passwd'");
  ExpectProblem(client_->Post("/v1/clips?name=cut", As("author"), exported->body.substr(0, 200),
                              "model/gltf+json"),
                400, "cut.gltf:");
  ExpectProblem(
      client_->Post("/v1/clips?name=other", As("author"), exported->body, "model/vnd.other"), 415,
      "model/gltf+json");
  EXPECT_EQ(Fingerprint(), before);
}

}  // namespace
}  // namespace motionkb
