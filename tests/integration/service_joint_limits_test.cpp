// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Joint limits: in degrees and their errors, and what a store
// does with a clip outside them (report, clamp, reject), keyframe clips and inline skeletons.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectFieldProblem;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::ServiceTest;

// The spine's (joint 1's) angle about Z in degrees on frame `f` of a GET frames answer: the
// fixture's clips (MarkedBvh) turn it about Z only.
double SpineZDegrees(const json& frames, int f) {
  const json& q = frames["rotations"][f][1];
  double z = q[2].get<double>(), w = q[3].get<double>();
  if (w < 0.0) z = -z, w = -w;
  return 2.0 * std::atan2(z, w) * 180.0 / 3.14159265358979323846;
}

TEST_F(ServiceTest, JointLimitsInDegreesAndTheirErrors) {
  Start();
  const std::string before = Fingerprint();
  auto put = [&](const std::string& body) {
    return client_->Put("/v1/skeletons/1/limits", As("admin"), body, "application/json");
  };
  ExpectProblem(put(R"({"joints": {"Elbow": null}})"), 400, "Elbow");
  ExpectProblem(put(R"({"joints": {"Spine": {"min_deg": [10, 0, 0], "max_deg": [0, 0, 0]}}})"), 400,
                "Spine");
  ExpectProblem(put(R"({"joints": {"Spine": {"min_deg": [0, 0], "max_deg": [0, 0, 0]}}})"), 400,
                "joints.Spine.min_deg");
  ExpectProblem(put(R"({"joints": {"Spine": {"min_deg": [0, 0, "a"], "max_deg": [0, 0, 0]}}})"),
                400, "joints.Spine.min_deg[2]");
  ExpectProblem(put(R"({"joints": {"Spine": {"min_deg": [0, 0, 400], "max_deg": [0, 0, 0]}}})"),
                400, "out of range");
  ExpectProblem(
      put(R"({"joints": {"Spine": {"min_deg": [0, 0, 0], "max_deg": [0, 0, 0], "x": 1}}})"), 400,
      "joints.Spine.x");
  ExpectProblem(
      put(R"({"joints": {"Spine": {"order": "ABC", "min_deg": [0,0,0], "max_deg": [0,0,0]}}})"),
      400, "order");
  ExpectProblem(put(R"({"joint": {}})"), 400, "joint");
  ExpectProblem(put(R"({"joints": )"), 400, "malformed JSON");
  ExpectProblem(put(R"([1, 2])"), 400, "object");
  EXPECT_EQ(Fingerprint(), before);

  auto ok = put(R"({"joints": {"Spine": {"order": "ZXY", "min_deg": [-45, -30, -10],
                                         "max_deg": [45, 30, 10]}}})");
  ASSERT_TRUE(ok && ok->status == 200) << (ok ? ok->body : "");
  auto skeleton = json::parse(client_->Get("/v1/skeletons/1", As("reader"))->body);
  EXPECT_NEAR(skeleton["joints"][1]["limits"]["min_deg"][0].get<double>(), -45.0, 1e-4);
  EXPECT_EQ(skeleton["joints"][1]["limits"]["order"], "ZXY");
  EXPECT_TRUE(skeleton["joints"][2]["limits"].is_null());
  ASSERT_EQ(put(R"({"joints": {"Spine": null}})")->status, 200);
  EXPECT_TRUE(
      json::parse(client_->Get("/v1/skeletons/1", As("reader"))->body)["joints"][1]["limits"]
          .is_null());
}

TEST_F(ServiceTest, LimitsQueryReportsClampsOrRejectsClipsOutsideTheirJointLimits) {
  Start();
  // The fixture's three-joint skeleton gets a spine limited to +-30 deg about Z (the first
  // angle of ZXY); MarkedBvh(6, 45) bends the spine 45 deg on each of its 6 frames.
  const json skeletons = json::parse(client_->Get("/v1/skeletons", As("reader"))->body);
  int64_t three = 0;
  for (const json& s : skeletons["skeletons"]) {
    if (s["joint_count"] == 3) three = s["id"].get<int64_t>();
  }
  ASSERT_GT(three, 0) << skeletons;
  auto limited = client_->Put("/v1/skeletons/" + std::to_string(three) + "/limits", As("admin"),
                              R"({"joints": {"Spine": {"order": "ZXY", "min_deg": [-30, -90, -90],
                                                       "max_deg": [30, 90, 90]}}})",
                              "application/json");
  ASSERT_TRUE(limited && limited->status == 200) << (limited ? limited->body : "");
  const std::string bent = MarkedBvh(6, 45);
  auto frames_of = [&](const std::string& name) {
    auto res = client_->Get("/v1/clips/" + name + "/frames?format=json", As("reader"));
    EXPECT_TRUE(res && res->status == 200) << name;
    return res ? json::parse(res->body) : json();
  };

  // report (also the default): stored as it is, the violations in the answer.
  for (const std::string query : {"?name=bent_report&limits=report", "?name=bent_default"}) {
    SCOPED_TRACE(query);
    auto res = client_->Post("/v1/clips" + query, As("author"), bent, "application/x-bvh");
    ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
    const json answer = json::parse(res->body);
    EXPECT_EQ(answer["skeleton_id"], three);
    EXPECT_EQ(answer["limits"]["policy"], "report");
    EXPECT_EQ(answer["limits"]["limit_violations"], 6);
    EXPECT_FALSE(answer["limits"]["clamped"].get<bool>());
    EXPECT_NE(answer["limits"]["first_violation"].get<std::string>().find("joint 'Spine' frame 0"),
              std::string::npos)
        << answer;
    ASSERT_FALSE(answer["limits"]["notes"].empty());
    EXPECT_NE(answer["limits"]["notes"][0].get<std::string>().find("stored as they are"),
              std::string::npos);
    const json frames = frames_of(answer["name"]);
    for (int f = 0; f < 6; ++f) EXPECT_NEAR(SpineZDegrees(frames, f), 45.0, 1e-3) << f;
  }

  // clamp: stored clamped into the range; the root is untouched.
  auto clamped = client_->Post("/v1/clips?name=bent_clamp&limits=clamp", As("author"), bent,
                               "application/x-bvh");
  ASSERT_TRUE(clamped && clamped->status == 201) << (clamped ? clamped->body : "");
  const json clamp_answer = json::parse(clamped->body)["limits"];
  EXPECT_EQ(clamp_answer["policy"], "clamp");
  EXPECT_EQ(clamp_answer["limit_violations"], 6);
  EXPECT_TRUE(clamp_answer["clamped"].get<bool>());
  ASSERT_FALSE(clamp_answer["notes"].empty());
  EXPECT_NE(clamp_answer["notes"][0].get<std::string>().find("6 joint angles clamped"),
            std::string::npos)
      << clamp_answer;
  const json clamped_frames = frames_of("bent_clamp");
  const json report_frames = frames_of("bent_report");
  for (int f = 0; f < 6; ++f) {
    EXPECT_LE(SpineZDegrees(clamped_frames, f), 30.0 + 0.01) << f;
    EXPECT_GE(SpineZDegrees(clamped_frames, f), 30.0 - 0.01) << f;
    EXPECT_EQ(clamped_frames["root_positions"][f], report_frames["root_positions"][f]) << f;
  }

  // reject: a 422 naming the joint, frame, axis and angle; nothing stored.
  const std::string before = Fingerprint();
  auto rejected = client_->Post("/v1/clips?name=bent_reject&limits=reject", As("author"), bent,
                                "application/x-bvh");
  ExpectProblem(rejected, 422, "joint 'Spine' frame 0: z angle 45.0 deg outside -30.0..30.0 deg");
  const json problem = json::parse(rejected->body);
  EXPECT_EQ(problem["joint"], "Spine");
  EXPECT_EQ(problem["frame"], 0);
  EXPECT_EQ(problem["axis"], "z");
  EXPECT_NEAR(problem["angle_deg"].get<double>(), 45.0, 1e-3);
  EXPECT_EQ(problem["limit_violations"], 6);
  EXPECT_EQ(client_->Get("/v1/clips/bent_reject", As("reader"))->status, 404);
  // A new revision under reject changes nothing either; under clamp it is stored clamped.
  httplib::Headers current = As("author");
  current.emplace("If-Match",
                  client_->Get("/v1/clips/walk_a", As("reader"))->get_header_value("ETag"));
  ExpectProblem(client_->Put("/v1/clips/walk_a?limits=reject", current, bent, "application/x-bvh"),
                422, "joint 'Spine' frame 0");
  // The import under reject fails the file, naming it as sent.
  ExpectProblem(client_->Post("/v1/import?filename=bent_import.bvh&limits=reject", As("admin"),
                              bent, "application/x-bvh"),
                422, "bent_import.bvh");
  // A bad policy is a 400 naming limits, on every route that takes it.
  ExpectFieldProblem(client_->Post("/v1/clips?name=bad_policy&limits=squash", As("author"), bent,
                                   "application/x-bvh"),
                     400, "limits", "squash");
  ExpectFieldProblem(
      client_->Put("/v1/clips/walk_a?limits=squash", current, bent, "application/x-bvh"), 400,
      "limits", "squash");
  ExpectFieldProblem(client_->Post("/v1/import?filename=bad_policy.bvh&limits=squash", As("admin"),
                                   bent, "application/x-bvh"),
                     400, "limits", "squash");
  EXPECT_EQ(Fingerprint(), before);

  auto revised = client_->Put("/v1/clips/walk_a?limits=clamp", current, bent, "application/x-bvh");
  ASSERT_TRUE(revised && revised->status == 200) << (revised ? revised->body : "");
  EXPECT_EQ(json::parse(revised->body)["revision"], 2);
  EXPECT_TRUE(json::parse(revised->body)["limits"]["clamped"].get<bool>());
  const json revised_frames = frames_of("walk_a");
  for (int f = 0; f < 6; ++f) EXPECT_NEAR(SpineZDegrees(revised_frames, f), 30.0, 0.01) << f;

  // The import under clamp: the file's report says what was clamped, as the CLI prints it.
  auto imported = client_->Post("/v1/import?filename=bent_import.bvh&limits=clamp", As("admin"),
                                bent, "application/x-bvh");
  ASSERT_TRUE(imported && imported->status == 200) << (imported ? imported->body : "");
  const json report = json::parse(imported->body);
  EXPECT_EQ(report["limits"], "clamp");
  const json& file = report["results"][0];
  EXPECT_EQ(file["limit_violations"], 6);
  EXPECT_TRUE(file["clamped"].get<bool>());
  bool noted = false;
  for (const json& note : file["notes"]) {
    noted |= note.get<std::string>().rfind("bent_import.bvh: 6 joint angles clamped", 0) == 0;
  }
  EXPECT_TRUE(noted) << file;
  const json imported_frames = frames_of("bent_import");
  for (int f = 0; f < 6; ++f) EXPECT_NEAR(SpineZDegrees(imported_frames, f), 30.0, 0.01) << f;
}

TEST_F(ServiceTest, LimitsClampOnAKeyframeClipClampsItsKeys) {
  Start();
  const json skeletons = json::parse(client_->Get("/v1/skeletons", As("reader"))->body);
  int64_t three = 0;
  for (const json& s : skeletons["skeletons"]) {
    if (s["joint_count"] == 3) three = s["id"].get<int64_t>();
  }
  ASSERT_GT(three, 0) << skeletons;
  auto limited = client_->Put("/v1/skeletons/" + std::to_string(three) + "/limits", As("admin"),
                              R"({"joints": {"Spine": {"order": "ZXY", "min_deg": [-30, -90, -90],
                                                       "max_deg": [30, 90, 90]}}})",
                              "application/json");
  ASSERT_TRUE(limited && limited->status == 200) << (limited ? limited->body : "");
  // Spine keys 0 -> 60 deg about Z over 1 s at 10 fps: the second key leaves the limit.
  const std::string keyed = R"({"format": "motionkb-clip", "version": 1, "name": "bend", "fps": 10,
      "skeleton": "#)" + std::to_string(three) +
                            R"(", "keys": {"duration": 1.0,
        "joints": {"Spine": {"keys": [{"t": 0, "euler_deg": [0, 0, 0]},
                                      {"t": 1, "euler_deg": [60, 0, 0]}]}}}})";
  auto res = client_->Post("/v1/clips?limits=clamp", As("author"), keyed, "application/json");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  const json limits = json::parse(res->body)["limits"];
  EXPECT_TRUE(limits["clamped"].get<bool>());
  EXPECT_GT(limits["limit_violations"].get<int>(), 0);
  bool keys_noted = false;
  for (const json& note : limits["notes"]) {
    keys_noted |= note.get<std::string>().find("1 keys clamped") != std::string::npos;
  }
  EXPECT_TRUE(keys_noted) << limits;
  // The keys are stored clamped and flagged; the frames stay within the limit.
  auto exported = client_->Get("/v1/clips/bend/export?format=json", As("reader"));
  ASSERT_TRUE(exported && exported->status == 200);
  const json document = json::parse(exported->body);
  ASSERT_TRUE(document.contains("keys")) << exported->body;
  EXPECT_TRUE(document["keys"].value("clamp_to_limits", false)) << exported->body;
  const json frames =
      json::parse(client_->Get("/v1/clips/bend/frames?format=json", As("reader"))->body);
  ASSERT_EQ(frames["rotations"].size(), 11u);
  for (int f = 0; f < 11; ++f) EXPECT_LE(std::abs(SpineZDegrees(frames, f)), 30.0 + 0.01) << f;
  EXPECT_NEAR(SpineZDegrees(frames, 10), 30.0, 0.01);
}

TEST_F(ServiceTest, LimitsOfAnInlineSkeletonRuleAJsonClip) {
  Start();
  // A knee that bends 0..150 deg about X; frame 1 bends it -30 deg (overextended).
  const std::string leg = R"({"format": "motionkb-clip", "version": 1, "name": "NAME", "fps": 10,
      "skeleton": {"name": "leg", "joints": [
        {"name": "Hips", "parent": null, "offset": [0, 1, 0]},
        {"name": "Knee", "parent": "Hips", "offset": [0, -0.5, 0],
         "limits": {"order": "XYZ", "min_deg": [0, -1, -1], "max_deg": [150, 1, 1]}}]},
      "frames": {"root_positions": [[0, 1, 0], [0, 1, 0.1]],
                 "rotations": [[[0, 0, 0, 1], [0, 0, 0, 1]],
                               [[0, 0, 0, 1], [-0.25881905, 0, 0, 0.96592583]]]}})";
  auto named = [&](const std::string& name) {
    std::string body = leg;
    body.replace(body.find("NAME"), 4, name);
    return body;
  };
  const std::string before = Fingerprint();
  auto rejected = client_->Post("/v1/clips?limits=reject", As("author"), named("knee_reject"),
                                "application/json");
  ExpectProblem(rejected, 422, "joint 'Knee' frame 1: x angle -30.0 deg outside 0.0..150.0 deg");
  EXPECT_EQ(json::parse(rejected->body)["axis"], "x");
  EXPECT_EQ(Fingerprint(), before);  // neither the clip nor its new skeleton

  auto clamped = client_->Post("/v1/clips?limits=clamp", As("author"), named("knee_clamp"),
                               "application/json");
  ASSERT_TRUE(clamped && clamped->status == 201) << (clamped ? clamped->body : "");
  EXPECT_EQ(json::parse(clamped->body)["limits"]["limit_violations"], 1);
  const json frames =
      json::parse(client_->Get("/v1/clips/knee_clamp/frames?format=json", As("reader"))->body);
  const json& knee = frames["rotations"][1][1];  // clamped to 0 deg: the rest pose
  EXPECT_NEAR(std::abs(knee[3].get<double>()), 1.0, 1e-4) << knee;
  EXPECT_NEAR(knee[0].get<double>(), 0.0, 1e-3) << knee;
}

}  // namespace
}  // namespace motionkb
