// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Search: filters by type and tags, bad fields named.

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::ServiceTest;

TEST_F(ServiceTest, SearchFiltersByTypeAndTagsAndNamesBadFields) {
  Start();
  auto search = [&](const std::string& body) {
    return client_->Post("/v1/search", As("reader"), body, "application/json");
  };
  auto res = search(R"({"types": ["locomotion"], "tags": ["style=tired"], "limit": 5})");
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  json body = json::parse(res->body);
  ASSERT_EQ(body["hits"].size(), 1u) << body;
  EXPECT_EQ(body["hits"][0]["clip"], "walk_b");
  EXPECT_EQ(body["hits"][0]["links"]["clip"], "/v1/clips/" + body["hits"][0]["clip_id"].dump());
  auto all = json::parse(search(R"({"types": ["locomotion/walk"]})")->body);
  EXPECT_EQ(all["matched"], 2);
  // A clip stored through the service is searchable by the next request.
  ASSERT_EQ(client_
                ->Post("/v1/clips?name=walk_c&group=locomotion/walk", As("author"), MarkedBvh(5, 1),
                       "application/x-bvh")
                ->status,
            201);
  EXPECT_EQ(json::parse(search(R"({"types": ["locomotion/walk"]})")->body)["matched"], 3);
  // The index loads once for several writes before the next search (it is marked stale by
  // each write): an upload and a delete in a row are both seen.
  ASSERT_EQ(client_
                ->Post("/v1/clips?name=walk_d&group=locomotion/walk", As("author"), MarkedBvh(6, 2),
                       "application/x-bvh")
                ->status,
            201);
  ASSERT_EQ(client_->Delete("/v1/clips/walk_c", As("admin"))->status, 204);
  const json after = json::parse(search(R"({"types": ["locomotion/walk"]})")->body);
  EXPECT_EQ(after["matched"], 3) << after;
  for (const json& hit : after["hits"]) EXPECT_NE(hit["clip"], "walk_c") << after;
  ExpectProblem(search(R"({"speed": {"min": 2, "max": 1}})"), 400, "speed");
  ExpectProblem(search(R"({"speed": {"minimum": 2}})"), 400, "speed.minimum");
  ExpectProblem(search(R"({"gaits": ["fly"]})"), 400, "gaits[0]");
  ExpectProblem(search(R"({"types": [3]})"), 400, "types[0]");
  ExpectProblem(search(R"({"limit": 0})"), 400, "limit");
  ExpectProblem(search(R"({"level": "frames"})"), 400, "level");
  ExpectProblem(search(R"({"sort": "speed"})"), 400, "sort");
  ExpectProblem(search(R"({"types": )"), 400, "malformed JSON");
  // The clip's own facts and segments come with it (null where not measured).
  auto clip = json::parse(client_->Get("/v1/clips/walk_a", As("reader"))->body);
  ASSERT_TRUE(clip.contains("analysis"));
}

}  // namespace
}  // namespace motionkb
