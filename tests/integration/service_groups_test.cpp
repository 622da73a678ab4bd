// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Groups and skeletons: reading the tree and deleting clips and
// groups.

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::ServiceTest;

TEST_F(ServiceTest, GroupsSkeletonsAndClipsRead) {
  Start();
  auto tree = client_->Get("/v1/groups", As("reader"));
  ASSERT_TRUE(tree && tree->status == 200);
  json root = json::parse(tree->body);
  EXPECT_EQ(root["clips"], 3);
  EXPECT_EQ(root["children"][0]["path"], "locomotion");
  EXPECT_EQ(root["children"][0]["clips"], 2);
  auto walk = client_->Get("/v1/groups/locomotion/walk", As("reader"));
  ASSERT_TRUE(walk && walk->status == 200);
  EXPECT_EQ(json::parse(walk->body)["own_clips"], 2);
  ExpectProblem(client_->Get("/v1/groups/no/such", As("reader")), 404, "no/such");
  ExpectProblem(client_->Get("/v1/groups/a/../b", As("reader")), 400);

  auto skeletons = client_->Get("/v1/skeletons", As("reader"));
  ASSERT_TRUE(skeletons && skeletons->status == 200);
  json list = json::parse(skeletons->body)["skeletons"];
  ASSERT_EQ(list.size(), 1u);  // the three clips share one skeleton
  EXPECT_EQ(list[0]["clip_count"], 3);
  auto skeleton = client_->Get("/v1/skeletons/" + list[0]["id"].dump(), As("reader"));
  ASSERT_TRUE(skeleton && skeleton->status == 200);
  json s = json::parse(skeleton->body);
  ASSERT_EQ(s["joints"].size(), 3u);
  EXPECT_EQ(s["joints"][1]["name"], "Spine");
  EXPECT_EQ(s["joints"][1]["parent"], 0);
  EXPECT_NEAR(s["joints"][1]["offset"][1].get<double>(), 0.2, 1e-6);  // metres
  EXPECT_TRUE(s["joints"][1]["limits"].is_null());
  ExpectProblem(client_->Get("/v1/skeletons/99", As("reader")), 404);
  ExpectProblem(client_->Get("/v1/skeletons/abc", As("reader")), 404);

  auto clip = client_->Get("/v1/clips/walk_b", As("reader"));
  ASSERT_TRUE(clip && clip->status == 200);
  json c = json::parse(clip->body);
  EXPECT_EQ(c["frame_count"], 40);
  EXPECT_EQ(c["group"], "locomotion/walk");
  EXPECT_EQ(c["tags"]["style"], "tired");
  EXPECT_EQ(c["revision"], 1);
  EXPECT_EQ(clip->get_header_value("ETag"), c["etag"]);
  // By id too, and a conditional GET.
  auto by_id = client_->Get("/v1/clips/" + c["id"].dump(), As("reader"));
  ASSERT_TRUE(by_id && by_id->status == 200);
  httplib::Headers conditional = As("reader");
  conditional.emplace("If-None-Match", c["etag"].get<std::string>());
  EXPECT_EQ(client_->Get("/v1/clips/walk_b", conditional)->status, 304);
  ExpectProblem(client_->Get("/v1/clips/nope", As("reader")), 404, "nope");

  auto revisions = client_->Get("/v1/clips/walk_b/revisions", As("reader"));
  ASSERT_TRUE(revisions && revisions->status == 200);
  json r = json::parse(revisions->body)["revisions"];
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["revision"], 1);
  EXPECT_TRUE(r[0]["current"].get<bool>());
}

TEST_F(ServiceTest, DeleteClipAndGroups) {
  Start();
  const std::string before = Fingerprint();
  ExpectProblem(client_->Delete("/v1/groups/locomotion/walk", As("admin")), 409, "not empty");
  ExpectProblem(client_->Delete("/v1/groups/nope", As("admin")), 404);
  httplib::Headers stale = As("admin");
  stale.emplace("If-Match", "\"clip-1-r9\"");
  ExpectProblem(client_->Delete("/v1/clips/walk_a", stale), 412);
  EXPECT_EQ(Fingerprint(), before);

  EXPECT_EQ(client_->Delete("/v1/clips/walk_a", As("admin"))->status, 204);
  EXPECT_EQ(client_->Delete("/v1/clips/walk_b", As("admin"))->status, 204);
  ExpectProblem(client_->Get("/v1/clips/walk_a", As("reader")), 404);
  EXPECT_EQ(client_->Delete("/v1/groups/locomotion/walk", As("admin"))->status, 204);

  auto created = client_->Put("/v1/groups/dance/salsa", As("admin"),
                              R"({"description": "Cuban style"})", "application/json");
  ASSERT_TRUE(created && created->status == 201) << (created ? created->body : "");
  EXPECT_EQ(json::parse(created->body)["description"], "Cuban style");
  auto again = client_->Put("/v1/groups/dance/salsa", As("admin"), "", "application/json");
  ASSERT_TRUE(again && again->status == 200);
  EXPECT_EQ(json::parse(again->body)["description"], "Cuban style");
  auto tree = client_->Get("/v1/groups/dance", As("reader"));
  EXPECT_EQ(json::parse(tree->body)["children"][0]["name"], "salsa");
}

}  // namespace
}  // namespace motionkb
