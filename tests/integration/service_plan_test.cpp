// POST /v1/plan on the real `motionkb serve` (tests/support/service_fixture.h) with the sample
// clips of data/ imported beside the fixture's: the report with every character's frames, a
// GLB, save_as by role, and bad scenes answered 400 naming the field, nothing stored.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ExpectFieldProblem;
using testing::ServiceTest;

class ServicePlanTest : public ServiceTest {
 protected:
  // The sample library of data/ in the fixture's library, then the service over it.
  void StartWithSamples() {
    std::vector<std::string> args{"import", "--library", library_};
    for (const auto& entry : fs::directory_iterator(testing::SourceDir() / "data")) {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() == ".json" && !name.ends_with(".skeleton.json")) {
        args.push_back(entry.path().string());
      }
    }
    const testing::Process import = testing::RunMotionkb(args, temp_);
    ASSERT_EQ(import.exit_code, 0) << import.err;
    Start();
  }

  static json Example(const std::string& name) {
    return json::parse(
        testing::ReadFile((testing::SourceDir() / "data" / "scenes" / (name + ".json")).string()));
  }

  httplib::Result PostPlan(const json& body, const std::string& role = "reader") {
    return client_->Post("/v1/plan", As(role), body.dump(), "application/json");
  }
};

TEST_F(ServicePlanTest, AnswersTheReportWithEveryCharactersFramesOrAGlb) {
  StartWithSamples();
  auto res = PostPlan({{"scene", Example("arrive_together")}});
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  const json answer = json::parse(res->body);
  ASSERT_EQ(answer["report"]["characters"].size(), 2u);
  ASSERT_EQ(answer["clips"].size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(answer["clips"][c]["name"], answer["report"]["characters"][c]["name"]);
    EXPECT_EQ(answer["clips"][c]["frames"]["rotations"].size(),
              answer["report"]["characters"][c]["frames"].get<size_t>());
  }
  // The CLI's report is the same view.
  const std::string scene = temp_.Write("together.json", Example("arrive_together").dump());
  const testing::Process cli =
      testing::RunMotionkb({"plan", "--library", library_, scene, "--json"}, temp_);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  json printed = json::parse(cli.out);
  printed.erase("output");
  EXPECT_EQ(printed, answer["report"]);

  res = PostPlan({{"scene", Example("arrive_together")}, {"format", "glb"}});
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_EQ(res->body.substr(0, 4), "glTF");
  EXPECT_EQ(res->get_header_value("Motionkb-Characters"), "2");
}

TEST_F(ServicePlanTest, SaveAsStoresEveryCharacterForAnAuthorOnly) {
  StartWithSamples();
  const json body = {{"scene", Example("start_after")},
                     {"save_as", {{"group", "plans/start-after"}, {"prefix", "sa-"}}}};
  const std::string before = Fingerprint();
  auto res = PostPlan(body, "reader");
  ExpectFieldProblem(res, 403, "save_as");
  EXPECT_EQ(Fingerprint(), before);
  res = PostPlan(body, "author");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 201) << res->body;
  EXPECT_EQ(res->get_header_value("Location"), "/v1/groups/plans/start-after");
  const json answer = json::parse(res->body);
  ASSERT_EQ(answer["saved"].size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    const json& saved = answer["saved"][c];
    EXPECT_EQ(saved["clip"], "sa-" + saved["character"].get<std::string>());
    auto clip =
        client_->Get("/v1/clips/" + std::to_string(saved["clip_id"].get<int64_t>()), As("reader"));
    ASSERT_TRUE(clip);
    ASSERT_EQ(clip->status, 200) << clip->body;
    const json view = json::parse(clip->body);
    EXPECT_EQ(view["group"], "plans/start-after");
    EXPECT_EQ(view["frame_count"], answer["report"]["characters"][c]["frames"]);
  }
  // Saving again is refused (the names are taken), all or none.
  const std::string saved_once = Fingerprint();
  res = PostPlan(body, "author");
  ExpectFieldProblem(res, 409, "save_as");
  EXPECT_EQ(Fingerprint(), saved_once);
}

TEST_F(ServicePlanTest, BadScenesAre400NamingTheFieldAndStoreNothing) {
  StartWithSamples();
  const json good = Example("l_path");
  struct Case {
    const char* why;
    json scene;
    const char* field;
  };
  std::vector<Case> cases;
  auto add = [&](const char* why, auto change, const char* field) {
    json scene = good;
    change(scene);
    cases.push_back({why, std::move(scene), field});
  };
  add(
      "unknown field", [](json& s) { s["characters"][0]["colour"] = "red"; },
      "scene.characters[0].colour");
  add(
      "NaN-free missing coordinate", [](json& s) { s["characters"][0]["path"][0]["to"] = {0}; },
      "scene.characters[0].path[0].to");
  add(
      "zero-length stretch",
      [](json& s) {
        s["characters"][0]["path"][1]["to"] = {0, 4};
      },
      "scene.characters[0].path[1].to");
  add(
      "duplicate names", [](json& s) { s["characters"].push_back(s["characters"][0]); },
      "scene.characters[1].name");
  add(
      "unknown motion type", [](json& s) { s["characters"][0]["path"][0]["motion"] = "swim"; },
      "scene.characters[0].path[0].motion");
  add(
      "unreachable timing", [](json& s) { s["characters"][0]["path"][0]["arrive_at"] = 0.5; },
      "scene");
  const std::string before = Fingerprint();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.why);
    auto res = PostPlan({{"scene", c.scene}, {"save_as", {{"group", "plans/bad"}}}}, "author");
    ExpectFieldProblem(res, 400, c.field);
  }
  EXPECT_EQ(Fingerprint(), before);
  ExpectFieldProblem(PostPlan({{"scene", good}, {"format", "bvh"}}), 400, "format");
  ExpectFieldProblem(PostPlan({{"scene", good}, {"colour", 1}}), 400, "colour");
  ExpectFieldProblem(PostPlan(json::object()), 400, "scene");
}

}  // namespace
}  // namespace motionkb
