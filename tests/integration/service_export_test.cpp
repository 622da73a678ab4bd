// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Frames and export: float32 and JSON frames against the stored
// clip, an exported file that reads back.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "db/frame_blob.h"
#include "db/library.h"
#include "importers/bvh_reader.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::ServiceTest;

TEST_F(ServiceTest, FramesAsFloat32AndJsonAgreeWithTheStoredClip) {
  Start();
  auto res = client_->Get("/v1/clips/walk_b/frames?format=f32&from=5&to=15", As("reader"));
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/octet-stream");
  EXPECT_EQ(res->get_header_value("Motionkb-Frame-Count"), "10");
  EXPECT_EQ(res->get_header_value("Motionkb-First-Frame"), "5");
  // The body is a frames BLOB of the ten frames: it decodes with the library's own decoder.
  Clip clip;
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(res->body.data()),
                                       res->body.size());
  ASSERT_TRUE(DecodeFrameBlob(bytes, 3, clip).ok());
  ASSERT_EQ(clip.frame_count(), 10);
  EXPECT_NEAR(clip.root_positions[0].x, 2.0f, 1e-6);   // marker 2 m
  EXPECT_NEAR(clip.root_positions[0].z, 0.05f, 1e-6);  // frame 5: 5 cm
  EXPECT_NEAR(clip.root_positions[9].z, 0.14f, 1e-6);
  const glm::quat spine = clip.rotations[0 * 3 + 1];  // 2 degrees about Z
  EXPECT_NEAR(spine.z, std::sin(1.0 * 3.14159265358979 / 180.0), 1e-6);

  auto as_json = client_->Get("/v1/clips/walk_b/frames?from=5&to=15", As("reader"));
  ASSERT_TRUE(as_json && as_json->status == 200);
  json frames = json::parse(as_json->body);
  ASSERT_EQ(frames["root_positions"].size(), 10u);
  EXPECT_NEAR(frames["root_positions"][9][2].get<double>(), 0.14, 1e-6);
  EXPECT_NEAR(frames["rotations"][0][1][2].get<double>(), spine.z, 1e-7);
  EXPECT_EQ(frames["from"], 5);

  auto all = client_->Get("/v1/clips/walk_b/frames?format=f32", As("reader"));
  ASSERT_TRUE(all && all->status == 200);
  EXPECT_EQ(all->body.size(), FrameBlobSize(40, 3, false));
  {  // All frames are the stored BLOB, byte for byte.
    OpenOptions options;
    options.read_only = true;
    auto library = Library::Open(library_, options);
    ASSERT_TRUE(library.ok());
    std::vector<uint8_t> stored;
    ASSERT_TRUE((*library)->ReadFrameBlob((*library)->FindClip("walk_b")->id, stored).ok());
    EXPECT_EQ(all->body, std::string(stored.begin(), stored.end()));
  }
  httplib::Headers unchanged = As("reader");
  unchanged.emplace("If-None-Match", all->get_header_value("ETag"));
  auto not_modified = client_->Get("/v1/clips/walk_b/frames?format=f32", unchanged);
  ASSERT_TRUE(not_modified);
  EXPECT_EQ(not_modified->status, 304);
  EXPECT_TRUE(not_modified->body.empty());
  ExpectProblem(client_->Get("/v1/clips/walk_b/frames?from=10&to=5", As("reader")), 400, "to");
  ExpectProblem(client_->Get("/v1/clips/walk_b/frames?to=41", As("reader")), 400, "to");
  ExpectProblem(client_->Get("/v1/clips/walk_b/frames?from=-1", As("reader")), 400, "from");
  ExpectProblem(client_->Get("/v1/clips/walk_b/frames?format=xml", As("reader")), 400, "format");
  ExpectProblem(client_->Get("/v1/clips/nope/frames", As("reader")), 404);
}

TEST_F(ServiceTest, ExportReturnsAFileThatReadsBack) {
  Start();
  auto res = client_->Get("/v1/clips/walk_a/export?format=bvh", As("reader"));
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/x-bvh");
  BvhReader reader;
  auto back = reader.Parse(res->body, "export.bvh");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->clip.frame_count(), 30);
  EXPECT_NEAR(back->clip.root_positions[29].z, 0.29f, 1e-5);
  ExpectProblem(client_->Get("/v1/clips/walk_a/export?format=doc", As("reader")), 400, "format");
  ExpectProblem(client_->Get("/v1/clips/walk_a/export?rotation_order=ABC", As("reader")), 400,
                "rotation_order");
}

}  // namespace
}  // namespace motionkb
