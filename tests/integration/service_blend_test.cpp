// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). POST /v1/blend: its operations as the spec documents them,
// sampling, pose blending, synthesis, and unknown clips.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "app/fit_steps.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectFieldProblem;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::ServiceTest;

// POST /v1/blend's operations and their fields as the spec documents them: every operation of
// the enum is served, another is refused naming the enum, and each property is taken by
// exactly the operations its x-motionkb-operations lists (an unknown field is a 400 naming it).
TEST_F(ServiceTest, OpenApiBlendOperationsAndTheirFieldsAreTheServedOnes) {
  Start();
  const json spec = json::parse(client_->Get("/v1/openapi.json")->body);
  const json& request = spec["components"]["schemas"]["BlendRequest"];
  const json& operations = request["properties"]["operation"]["enum"];
  ASSERT_GE(operations.size(), 4u);
  auto res = PostBlend({{"operation", "dance"}});
  ExpectFieldProblem(res, 400, "operation");
  for (const json& op : operations) {
    EXPECT_NE(res->body.find(op.get<std::string>()), std::string::npos) << res->body;
  }
  const std::string before = Fingerprint();
  for (const json& op : operations) {
    for (const auto& [name, property] : request["properties"].items()) {
      if (name == "operation") continue;
      SCOPED_TRACE(op.get<std::string>() + " " + name);
      const json& takers = property["x-motionkb-operations"];
      ASSERT_TRUE(takers.is_array()) << name;
      const bool taken = std::find(takers.begin(), takers.end(), op) != takers.end();
      // A null is a bad value for every field: refused, but as a bad value when it is known.
      auto answer = PostBlend({{"operation", op}, {name, nullptr}}, "author");
      ASSERT_TRUE(answer);
      EXPECT_EQ(answer->status, 400) << answer->body;
      const bool unknown = answer->body.find("unknown field '" + name + "'") != std::string::npos;
      EXPECT_EQ(unknown, !taken) << answer->body;
    }
  }
  EXPECT_EQ(Fingerprint(), before);
}

// The fixture's clips (MarkedBvh): the root at x = marker m, y = 0.9 m, z = 1 cm per frame,
// the spine (joint 1, 0.2 m above the root) rotated by `marker` degrees about Z.
TEST_F(ServiceTest, SampleReturnsPosesBetweenFramesAndWrapsLoops) {
  Start();
  const json info = json::parse(client_->Get("/v1/clips/walk_a", As("reader"))->body);
  const double fps = info["fps"].get<double>();
  const double duration = info["duration_seconds"].get<double>();
  const json request = {{"clip", "walk_a"},
                        {"times", {5.0 / fps, 5.5 / fps, duration + 5.0 / fps, -1.0}},
                        {"wrap", "loop"},
                        {"world", true}};
  auto res = client_->Post("/v1/sample", As("reader"), request.dump(), "application/json");
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_EQ(out["clip"], "walk_a");
  EXPECT_EQ(out["joints"], json({"Hips", "Spine", "LeftLeg"}));
  ASSERT_EQ(out["poses"].size(), 4u);
  const json& at5 = out["poses"][0];
  EXPECT_NEAR(at5["root_position"][0].get<double>(), 1.0, 1e-5);
  EXPECT_NEAR(at5["root_position"][1].get<double>(), 0.9, 1e-5);
  EXPECT_NEAR(at5["root_position"][2].get<double>(), 0.05, 1e-5);
  const double half = 0.5 * 1.0 * 3.14159265358979 / 180.0;
  EXPECT_NEAR(at5["rotations"][1][2].get<double>(), std::sin(half), 1e-6);
  EXPECT_NEAR(at5["rotations"][1][3].get<double>(), std::cos(half), 1e-6);
  // World position of the spine: the root plus its 0.2 m offset (the root does not rotate).
  EXPECT_NEAR(at5["world_positions"][1][1].get<double>(), 1.1, 1e-5);
  EXPECT_NEAR(at5["world_positions"][1][2].get<double>(), 0.05, 1e-5);
  // Half way between frames 5 and 6.
  EXPECT_NEAR(out["poses"][1]["root_position"][2].get<double>(), 0.055, 1e-5);
  // One cycle later: the root has advanced by (last - first) = 0.29 m, rotations wrap.
  EXPECT_NEAR(out["poses"][2]["root_position"][2].get<double>(), 0.05 + 0.29, 1e-4);
  EXPECT_NEAR(out["poses"][2]["rotations"][1][2].get<double>(), std::sin(half), 1e-6);
  // Without world: no world positions; clamp (the default) holds frame 0 before the start.
  auto clamped = client_->Post("/v1/sample", As("reader"), R"({"clip": "walk_a", "times": [-1]})",
                               "application/json");
  ASSERT_TRUE(clamped && clamped->status == 200);
  const json first = json::parse(clamped->body)["poses"][0];
  EXPECT_FALSE(first.contains("world_positions"));
  EXPECT_NEAR(first["root_position"][2].get<double>(), 0.0, 1e-6);

  // Bad requests name the field.
  auto post = [&](const std::string& body) {
    return client_->Post("/v1/sample", As("reader"), body, "application/json");
  };
  ExpectProblem(post(R"({"clip": "walk_a", "times": [0], "extra": 1})"), 400, "extra");
  ExpectProblem(post(R"({"clip": "walk_a", "times": [0, "x"]})"), 400, "times[1]");
  ExpectProblem(post(R"({"clip": "walk_a", "times": [0, 1e300]})"), 400, "times[1]");
  ExpectProblem(post(R"({"clip": "walk_a", "times": []})"), 400, "times");
  ExpectProblem(post(R"({"clip": "walk_a", "times": [0], "wrap": "bounce"})"), 400, "wrap");
  ExpectProblem(post(R"({"clip": "walk_a", "times": [0], "world": 1})"), 400, "world");
  ExpectProblem(post(R"({"times": [0]})"), 400, "clip");
  ExpectProblem(post(R"({"clip": "ghost", "times": [0]})"), 404, "ghost");
  json many = {{"clip", "walk_a"}, {"times", json::array()}};
  for (int i = 0; i < 10001; ++i) many["times"].push_back(0.0);
  ExpectProblem(post(many.dump()), 400, "10001");
  ExpectProblem(client_->Post("/v1/sample", As("none"), R"({"clip": "walk_a", "times": [0]})",
                              "application/json"),
                401);
}

TEST_F(ServiceTest, BlendPosesWeighsSourcesOfOneSkeleton) {
  Start();
  const json request = {{"operation", "poses"},
                        {"sources",
                         {{{"clip", "walk_a"}, {"time", 0.0}, {"weight", 3.0}},
                          {{"clip", "walk_b"}, {"time", 0.0}, {"weight", 1.0}}}},
                        {"world", true}};
  auto res = client_->Post("/v1/blend", As("reader"), request.dump(), "application/json");
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_NEAR(out["sources"][0]["weight"].get<double>(), 0.75, 1e-6);
  EXPECT_NEAR(out["sources"][1]["weight"].get<double>(), 0.25, 1e-6);
  const json& pose = out["pose"];
  // Root x: 0.75 * 1 m + 0.25 * 2 m.
  EXPECT_NEAR(pose["root_position"][0].get<double>(), 1.25, 1e-5);
  // The spine: rotations of 1 and 2 degrees about Z blend to about 1.25 degrees.
  const double angle = 2.0 * std::atan2(pose["rotations"][1][2].get<double>(),
                                        pose["rotations"][1][3].get<double>());
  EXPECT_NEAR(angle * 180.0 / 3.14159265358979, 1.25, 1e-3);
  EXPECT_EQ(pose["world_positions"].size(), 3u);

  // A clip of another skeleton cannot join the blend.
  const std::string stick = R"({"format": "motionkb-clip", "version": 1, "name": "stick",
      "fps": 10, "skeleton": {"joints": [{"name": "Hips", "parent": null, "offset": [0, 1, 0]}]},
      "frames": {"root_positions": [[0, 1, 0]], "rotations": [[[0, 0, 0, 1]]]}})";
  auto stored = client_->Post("/v1/clips", As("author"), stick, "application/json");
  ASSERT_TRUE(stored) << "no answer: " << httplib::to_string(stored.error());
  ASSERT_EQ(stored->status, 201) << stored->body;
  auto post = [&](const std::string& body) {
    return client_->Post("/v1/blend", As("reader"), body, "application/json");
  };
  ExpectProblem(post(R"({"operation": "poses", "sources": [{"clip": "walk_a", "time": 0},
                       {"clip": "stick", "time": 0}]})"),
                400, "sources[1].clip");
  ExpectProblem(post(R"({"operation": "poses", "sources": [{"clip": "walk_a", "time": 0},
                       {"clip": "ghost", "time": 0}]})"),
                404, "sources[1].clip");
  ExpectProblem(
      post(R"({"operation": "poses", "sources": [{"clip": "walk_a", "time": 0, "weight": -1}]})"),
      400, "sources[0].weight");
  ExpectProblem(
      post(R"({"operation": "poses", "sources": [{"clip": "walk_a", "time": 0, "weight": 0}]})"),
      400, "sources");
  ExpectProblem(post(R"({"operation": "poses", "sources": [{"clip": "walk_a"}]})"), 400,
                "sources[0].time");
  ExpectProblem(
      post(R"({"operation": "poses", "sources": [{"clip": "walk_a", "time": 0, "speed": 1}]})"),
      400, "sources[0].speed");
  ExpectProblem(post(R"({"sources": []})"), 400, "operation");
  ExpectProblem(post(R"({"operation": "dance"})"), 400, "operation");
}

// Synthesis over a small synthetic walk library (tests/synthetic_gait.h): 12 walks of known
// speed and turn rate, analysed as they are stored.
TEST_F(ServiceTest, BlendSynthMeetsTheTargetSpeedAndNamesBadFields) {
  StoreSyntheticWalks();
  Start();
  const json request = {{"operation", "synth"},   {"types", {"locomotion/walk"}},
                        {"tags", {"style=test"}}, {"speed", 1.25},
                        {"turn_rate_deg", 5.0},   {"duration", 2.0}};
  auto res = client_->Post("/v1/blend", As("reader"), request.dump(), "application/json");
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_EQ(out["gait_class"], "walk");
  EXPECT_NEAR(out["measured"]["speed"].get<double>(), 1.25, 0.05 * 1.25) << out["measured"];
  double weights = 0.0;
  for (const json& s : out["sources"]) {
    weights += s["weight"].get<double>();
    EXPECT_EQ(s["clip"].get<std::string>().rfind("synthetic-walk-", 0), 0u) << s;
  }
  EXPECT_NEAR(weights, 1.0, 1e-9);
  // The viewer measures, spelled as the command line's: as good as the sources.
  ASSERT_TRUE(out.contains("viewer")) << out;
  EXPECT_FALSE(out["viewer"]["worse_than_sources"].get<bool>()) << out["viewer"];
  EXPECT_TRUE(out["viewer"]["warnings"].empty()) << out["viewer"];
  EXPECT_LT(out["viewer"]["facing_vs_travel_deg"]["median"].get<double>(), 10.0);
  const json& clip = out["clip"];
  EXPECT_EQ(clip["format"], "motionkb-clip");
  EXPECT_EQ(clip["frames"]["root_positions"].size(), out["frames"].get<size_t>());
  EXPECT_GE(out["frames"].get<double>() / out["fps"].get<double>(), 2.0 - 0.1);
  // The same as a BVH file.
  json as_bvh = request;
  as_bvh["format"] = "bvh";
  auto bvh = client_->Post("/v1/blend", As("reader"), as_bvh.dump(), "application/json");
  ASSERT_TRUE(bvh && bvh->status == 200) << (bvh ? bvh->body : "");
  EXPECT_EQ(bvh->body.rfind("HIERARCHY", 0), 0u);
  EXPECT_FALSE(bvh->get_header_value("Motionkb-Measured-Speed").empty());
  // Nothing was stored.
  EXPECT_EQ(client_->Get("/v1/clips/synth", As("reader"))->status, 404);

  auto post = [&](const json& body) {
    return client_->Post("/v1/blend", As("reader"), body.dump(), "application/json");
  };
  json bad = request;
  bad.erase("speed");
  ExpectProblem(post(bad), 400, "speed");
  bad = request;
  bad["sped"] = 1;
  ExpectProblem(post(bad), 400, "sped");
  bad = request;
  bad["tags"] = {"=x"};
  ExpectProblem(post(bad), 400, "tags[0]");
  bad = request;
  bad["format"] = "csv";
  ExpectProblem(post(bad), 400, "format");
  bad = request;
  bad["max_sources"] = 4;
  ExpectProblem(post(bad), 400, "max_sources");
  bad = request;
  bad["speed"] = 9.0;  // no stored walk is that fast
  ExpectProblem(post(bad), 422, "");
}

TEST_F(ServiceTest, UnknownClipsInSampleAndBlendAreNotFoundsNamingTheField) {
  Start();
  ExpectFieldProblem(client_->Post("/v1/sample", As("reader"), R"({"clip": "nope", "times": [0]})",
                                   "application/json"),
                     404, "clip", "nope");
  ExpectFieldProblem(
      PostBlend(
          {{"operation", "poses"},
           {"sources", {{{"clip", "walk_a"}, {"time", 0}}, {{"clip", "nope"}, {"time", 0}}}}}),
      404, "sources[1].clip", "nope");
  ExpectFieldProblem(PostBlend({{"operation", "transition"},
                                {"from", {{"clip", "walk_a"}, {"frame", 5}}},
                                {"to", {{"clip", "nope"}, {"frame", 0}}}}),
                     404, "to.clip", "nope");
  ExpectFieldProblem(PostBlend({{"operation", "transition"},
                                {"from", {{"clip", "#9999"}, {"frame", 5}}},
                                {"to", {{"clip", "walk_b"}, {"frame", 0}}}}),
                     404, "from.clip");
}

}  // namespace
}  // namespace motionkb
