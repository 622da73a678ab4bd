// The service and the command line on one library file: writes made by another process (a CLI
// import or rm while `motionkb serve` runs) are seen by the service's very next request; and
// both answer the same facts in the same JSON (app/json_views.h, docs/json-views.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "db/library.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::RunMotionkb;
using testing::ServerProcess;
using testing::TempDir;

class ServiceViewsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    auto library = Library::Open(library_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    auto tokens = testing::AddRoleTokens(**library);
    ASSERT_TRUE(tokens.ok()) << tokens.status().ToString();
    admin_ = {{"Authorization", "Bearer " + tokens->at("admin")}};
    // testing::StoreSyntheticWalks: synthetic-walk-N in locomotion/walk at
    // {0.8, 1.1, 1.4, 1.7}[N / 3] m/s, {-0.35, 0, 0.35}[N % 3] rad/s.
    const Status stored = testing::StoreSyntheticWalks(**library);
    ASSERT_TRUE(stored.ok()) << stored.ToString();
  }

  void Start() {
    std::string error;
    ASSERT_TRUE(server_.Start(library_, {"--open-reads", "--access-log", "off"}, &error)) << error;
    client_ = server_.Client();
  }

  // POST `path` with `body`; the parsed answer (status in *status).
  json Post(const std::string& path, const json& body, int* status) {
    auto res = client_->Post(path, body.dump(), "application/json");
    *status = res ? res->status : -1;
    if (!res) return json();
    return json::parse(res->body, nullptr, false);
  }

  // The clip names a search for `type` finds (clips only).
  std::set<std::string> Found(const std::string& type) {
    int status = 0;
    const json out =
        Post("/v1/search", {{"types", {type}}, {"level", "clips"}, {"limit", 100}}, &status);
    EXPECT_EQ(status, 200) << out;
    std::set<std::string> names;
    for (const json& hit : out["hits"]) names.insert(hit["clip"].get<std::string>());
    return names;
  }

  testing::Process Cli(std::vector<std::string> args) {
    args.emplace_back("--library");
    args.push_back(library_);
    return RunMotionkb(args, temp_);
  }

  // The CLI's --json answer, parsed (exit code in *exit_code).
  json CliJson(std::vector<std::string> args, int expected_exit = 0) {
    args.emplace_back("--json");
    const testing::Process run = Cli(std::move(args));
    EXPECT_EQ(run.exit_code, expected_exit) << run.err;
    return json::parse(run.out, nullptr, false);
  }

  TempDir temp_;
  std::string library_;
  httplib::Headers admin_;
  ServerProcess server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ServiceViewsTest, SearchAndSynthSeeImportsAndRemovalsMadeByTheCommandLine) {
  Start();
  ASSERT_EQ(Found("locomotion/walk").size(), 12u);
  EXPECT_TRUE(Found("extra").empty());

  // An import by another process: the next search finds it, with no write through HTTP.
  const std::string bvh = temp_.Write("marked.bvh", testing::MarkedBvh(20, 1.0));
  testing::Process imported = Cli({"import", bvh, "--group", "extra"});
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_EQ(Found("extra"), std::set<std::string>{"marked"});

  // A removal: the next search no longer lists it, and synthesis near its speed does not pick
  // it (it used to answer 422 "clip #N does not exist" from the stale index).
  testing::Process removed = Cli({"rm", "synthetic-walk-4"});
  ASSERT_EQ(removed.exit_code, 0) << removed.err;
  const std::set<std::string> walks = Found("locomotion/walk");
  EXPECT_EQ(walks.size(), 11u);
  EXPECT_EQ(walks.count("synthetic-walk-4"), 0u);
  int status = 0;
  const json synth = Post("/v1/blend",
                          {{"operation", "synth"},
                           {"types", {"locomotion/walk"}},
                           {"speed", 1.1},
                           {"turn_rate_deg", 0.0},
                           {"duration", 1.0}},
                          &status);
  ASSERT_EQ(status, 200) << synth;
  for (const json& source : synth["sources"]) {
    EXPECT_NE(source["clip"], "synthetic-walk-4") << source;
  }

  // Several writes between two requests: the next one answers from the last commit.
  ASSERT_EQ(Cli({"rm", "marked"}).exit_code, 0);
  ASSERT_EQ(Cli({"import", bvh, "--group", "extra/again"}).exit_code, 0);
  EXPECT_EQ(Found("extra"), std::set<std::string>{"marked"});
  EXPECT_EQ(Found("extra/again"), std::set<std::string>{"marked"});
}

// Every member of `cli` is in `http` with the same value, but those in `cli_only`; `http` has
// no member `cli` lacks but those in `http_only`. Compared recursively, so a nested object
// spelled differently fails naming its path.
void ExpectSameView(const json& cli, const json& http, const std::set<std::string>& cli_only,
                    const std::set<std::string>& http_only, const std::string& path = "") {
  ASSERT_EQ(cli.type(), http.type()) << path << ": " << cli << " vs " << http;
  if (cli.is_object()) {
    for (const auto& [key, value] : cli.items()) {
      if (cli_only.count(key) != 0) continue;
      ASSERT_TRUE(http.contains(key)) << path << "." << key << " is missing from the service's";
      ExpectSameView(value, http[key], cli_only, http_only, path + "." + key);
    }
    for (const auto& [key, value] : http.items()) {
      if (http_only.count(key) != 0) continue;
      EXPECT_TRUE(cli.contains(key)) << path << "." << key << " is missing from the CLI's";
    }
  } else if (cli.is_array()) {
    ASSERT_EQ(cli.size(), http.size()) << path;
    for (size_t i = 0; i < cli.size(); ++i) {
      ExpectSameView(cli[i], http[i], cli_only, http_only, path + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_EQ(cli, http) << path;
  }
}

TEST_F(ServiceViewsTest, TheCommandLineAndTheServiceSpellEveryFactTheSame) {
  Start();
  // A group and its clips.
  const json ls = CliJson({"ls", "locomotion"});
  auto group = client_->Get("/v1/groups/locomotion");
  ASSERT_TRUE(group && group->status == 200);
  ExpectSameView(ls, json::parse(group->body), {"clip_list", "skeletons", "library_bytes"}, {});
  auto clips = client_->Get("/v1/clips?group=locomotion&limit=100");
  ASSERT_TRUE(clips && clips->status == 200);
  // (ls lists by group and name, the service pages by id.)
  const auto by_id = [](json list) {
    std::sort(list.begin(), list.end(),
              [](const json& a, const json& b) { return a["id"] < b["id"]; });
    return list;
  };
  ASSERT_EQ(ls["clip_list"].size(), 12u);
  ExpectSameView(by_id(ls["clip_list"]), by_id(json::parse(clips->body)["clips"]), {}, {"links"});

  // A search, ranked by speed and turn rate, at both levels.
  int status = 0;
  for (const char* level : {"clips", "segments"}) {
    const json cli = CliJson({"query", "search", "--type", "locomotion/walk", "--speed", "1.2",
                              "--turn-rate-deg", "5", "--level", level, "--limit", "5"});
    const json http = Post("/v1/search",
                           {{"types", {"locomotion/walk"}},
                            {"speed", {{"target", 1.2}}},
                            {"turn_rate_deg", {{"target", 5}}},
                            {"level", level},
                            {"limit", 5}},
                           &status);
    ASSERT_EQ(status, 200) << http;
    ASSERT_EQ(cli["hits"].size(), 5u) << cli;
    ExpectSameView(cli, http, {"entries", "index_seconds", "search_seconds"}, {"links"});
  }

  // A synthesis.
  const json cli_synth =
      CliJson({"synth", "--type", "locomotion/walk", "--speed", "1.25", "--turn-rate-deg", "5",
               "--duration", "2", "-o", temp_.File("synth.json")});
  const json http_synth = Post("/v1/blend",
                               {{"operation", "synth"},
                                {"types", {"locomotion/walk"}},
                                {"speed", 1.25},
                                {"turn_rate_deg", 5},
                                {"duration", 2}},
                               &status);
  ASSERT_EQ(status, 200) << http_synth;
  ASSERT_FALSE(cli_synth["sources"].empty()) << cli_synth;
  ExpectSameView(cli_synth, http_synth, {"output"}, {"operation", "clip"});

  // An import of the same file, by the same name, into two libraries.
  const std::string bvh = testing::MarkedBvh(20, 1.0);
  temp_.Write("marked.bvh", bvh);
  const testing::Process cli_import =
      RunMotionkb({"import", "marked.bvh", "--group", "extra", "--library", "other.mkb", "--json"},
                  temp_, "cd " + testing::ShellQuoted(temp_.path().string()) + " &&");
  ASSERT_EQ(cli_import.exit_code, 0) << cli_import.err;
  httplib::MultipartFormDataItems items = {{"file", bvh, "marked.bvh", "application/octet-stream"}};
  auto http_import = client_->Post("/v1/import?group=extra", admin_, items);
  ASSERT_TRUE(http_import && http_import->status == 200) << (http_import ? http_import->body : "");
  json cli_report = json::parse(cli_import.out), http_report = json::parse(http_import->body);
  EXPECT_EQ(cli_report["results"][0]["file"], "marked.bvh") << cli_report;
  cli_report.erase("seconds");
  http_report.erase("seconds");
  ExpectSameView(cli_report, http_report, {"library"}, {});
}

// The made clips' answers (app/make_transition.h, app/fit_steps.h): the CLI's --json and the
// service's POST /v1/blend for the same request, member for member. The CLI adds only
// `output`; the service only `operation`, `fps` and `clip` (the made clip itself).
TEST_F(ServiceViewsTest, TransitionAndFitStepsAnswerTheSameOnBothShells) {
  Start();
  int status = 0;
  const json cli_transition =
      CliJson({"transition", "synthetic-walk-1@40", "synthetic-walk-4@20", "--method",
               "inertialize", "--duration", "0.3", "-o", temp_.File("transition.json")});
  const json http_transition = Post("/v1/blend",
                                    {{"operation", "transition"},
                                     {"from", {{"clip", "synthetic-walk-1"}, {"frame", 40}}},
                                     {"to", {{"clip", "synthetic-walk-4"}, {"frame", 20}}},
                                     {"method", "inertialize"},
                                     {"duration", 0.3}},
                                    &status);
  ASSERT_EQ(status, 200) << http_transition;
  // Facts that could be wrong on either side: the clips and frames asked, a half-life used.
  EXPECT_EQ(cli_transition["from"], json({{"clip", "synthetic-walk-1"},
                                          {"clip_id", http_transition["from"]["clip_id"]},
                                          {"frame", 40}}))
      << cli_transition;
  EXPECT_DOUBLE_EQ(cli_transition["half_life"].get<double>(), 0.3 / 4.0) << cli_transition;
  EXPECT_FALSE(cli_transition.contains("clip_id")) << "nothing was saved: " << cli_transition;
  ExpectSameView(cli_transition, http_transition, {"output"}, {"operation", "fps", "clip"});

  const json cli_steps =
      CliJson({"fit-steps", "synthetic-walk-4", "--distance", "3", "-o", temp_.File("steps.json")});
  const json http_steps =
      Post("/v1/blend", {{"operation", "fit_steps"}, {"clip", "synthetic-walk-4"}, {"distance", 3}},
           &status);
  ASSERT_EQ(status, 200) << http_steps;
  EXPECT_EQ(cli_steps["source"]["clip"], "synthetic-walk-4") << cli_steps;
  EXPECT_GT(cli_steps["steps"].get<int>(), 0) << cli_steps;
  // end_error: the service still derives it from end_error_cm (one rounding apart) until it
  // calls the use case; the same to within that rounding.
  EXPECT_NEAR(cli_steps["end_error"].get<double>(), http_steps["end_error"].get<double>(), 1e-12);
  ExpectSameView(cli_steps, http_steps, {"output", "end_error"},
                 {"operation", "fps", "clip", "end_error"});
}

// Every member of `part` is in `whole` with the same value (numbers within a relative
// `tolerance`), but those named in `ignored`; `whole` may have more. Recursive, naming the path.
void ExpectPartOf(const json& part, const json& whole, double tolerance,
                  const std::set<std::string>& ignored, const std::string& path = "") {
  if (part.is_number() && whole.is_number()) {
    const double a = part.get<double>(), b = whole.get<double>();
    EXPECT_LE(std::abs(a - b), tolerance * std::max(std::abs(a), std::abs(b))) << path;
    return;
  }
  ASSERT_EQ(part.type(), whole.type()) << path << ": " << part << " vs " << whole;
  if (part.is_object()) {
    for (const auto& [key, value] : part.items()) {
      if (ignored.count(key) != 0) continue;
      ASSERT_TRUE(whole.contains(key)) << path << "." << key << " is missing";
      ExpectPartOf(value, whole[key], tolerance, ignored, path + "." + key);
    }
  } else if (part.is_array()) {
    ASSERT_EQ(part.size(), whole.size()) << path;
    for (size_t i = 0; i < part.size(); ++i) {
      ExpectPartOf(part[i], whole[i], tolerance, ignored, path + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_EQ(part, whole) << path;
  }
}

// `show CLIP --json` and GET /v1/clips/{id}: one view (app/clip_views.h ClipDetailJson), the
// service adding only its etag and links.
TEST_F(ServiceViewsTest, ShowAndGetClipAnswerTheSameClip) {
  Start();
  for (const char* name : {"synthetic-walk-4", "synthetic-walk-9"}) {
    const json cli = CliJson({"show", name});
    ASSERT_TRUE(cli.is_object()) << cli;
    auto res = client_->Get("/v1/clips/" + std::string(name));
    ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
    const json http = json::parse(res->body);
    // The analysis is there and measured: the comparison below compares facts, not nulls.
    ASSERT_TRUE(cli["analysis"].is_object()) << cli;
    EXPECT_EQ(cli["analysis"]["gait_class"], "walk") << cli["analysis"];
    EXPECT_FALSE(cli["analysis"]["segments"].empty()) << cli["analysis"];
    EXPECT_TRUE(cli["analysis"]["facts"]["speed"].is_number()) << cli["analysis"];
    EXPECT_EQ(cli["id"], http["id"]);
    // Whatever the service answers, the CLI answers the same, and (below) nothing more.
    ExpectPartOf(http, cli, 1e-6, {"etag", "links"});
    ASSERT_TRUE(http.contains("skeleton")) << "GET /v1/clips/{id} answers app/clip_views.h "
                                              "ClipDetailJson, skeleton and feet included";
    ExpectSameView(cli, http, {}, {"etag", "links"});
  }
  // An unknown clip fails both ways.
  EXPECT_EQ(Cli({"show", "no-such-clip", "--json"}).exit_code, 1);
  auto missing = client_->Get("/v1/clips/no-such-clip");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

// A search ranked by travel heading: the request's flag and field, the answer's member.
TEST_F(ServiceViewsTest, ASearchByTravelHeadingAnswersTheSameHits) {
  Start();
  auto search = [&](const char* field, const json& heading, int* status) {
    return Post(
        "/v1/search",
        {{"types", {"locomotion/walk"}}, {field, heading}, {"level", "segments"}, {"limit", 6}},
        status);
  };
  // The request field is named as the answer's member, travel_heading_deg; heading_deg is its
  // older spelling and asks the same, as a target and as a filter.
  const std::set<std::string> kTimes = {"index_seconds", "search_seconds"};
  int status = 0;
  const json http = search("travel_heading_deg", {{"target", 10}}, &status);
  ASSERT_EQ(status, 200) << http;
  ASSERT_EQ(http["hits"].size(), 6u) << http;
  const json alias = search("heading_deg", {{"target", 10}}, &status);
  ASSERT_EQ(status, 200) << alias;
  ExpectSameView(alias, http, kTimes, kTimes);
  const json ranged = search("travel_heading_deg", {{"min", -20}, {"max", 40}}, &status);
  ASSERT_EQ(status, 200) << ranged;
  const json ranged_alias = search("heading_deg", {{"min", -20}, {"max", 40}}, &status);
  ASSERT_EQ(status, 200) << ranged_alias;
  ExpectSameView(ranged_alias, ranged, kTimes, kTimes);
  // A filter that keeps a part of the hits, or the check above proves little.
  const json everything = Post(
      "/v1/search", {{"types", {"locomotion/walk"}}, {"level", "segments"}, {"limit", 6}}, &status);
  EXPECT_NE(ranged["hits"], everything["hits"]);
  EXPECT_NE(http["hits"], everything["hits"]);
  // Both spellings at once would ask the fact twice: refused, naming both.
  const json both = Post("/v1/search",
                         {{"types", {"locomotion/walk"}},
                          {"travel_heading_deg", {{"target", 10}}},
                          {"heading_deg", {{"target", 20}}}},
                         &status);
  EXPECT_EQ(status, 400) << both;
  EXPECT_NE(both.dump().find("'travel_heading_deg' and 'heading_deg'"), std::string::npos) << both;
  // --travel-heading-deg names the fact the hits carry (travel_heading_deg); --heading-deg is
  // its older spelling and asks the same.
  for (const char* flag : {"--travel-heading-deg", "--heading-deg"}) {
    const json cli = CliJson({"query", "search", "--type", "locomotion/walk", flag, "10", "--level",
                              "segments", "--limit", "6"});
    ExpectSameView(cli, http, {"entries", "index_seconds", "search_seconds"}, {"links"});
  }
  const json weighted =
      CliJson({"query", "search", "--type", "locomotion/walk", "--travel-heading-deg", "10",
               "--weight", "travel-heading=2", "--level", "segments", "--limit", "6"});
  EXPECT_EQ(weighted["hits"].size(), 6u) << weighted;
}

TEST_F(ServiceViewsTest, ATypeNoGroupHasNamesTheNearestGroups) {
  Start();
  const testing::Process cli =
      Cli({"query", "search", "--type", "locomotion/wlak", "--speed", "1.2"});
  EXPECT_EQ(cli.exit_code, 1) << cli.out;
  EXPECT_NE(cli.err.find("no group is of type 'locomotion/wlak'; the nearest are "
                         "'locomotion/walk', 'locomotion'"),
            std::string::npos)
      << cli.err;
  // The same in JSON, and from the service (200: the query is well formed).
  const json cli_json = CliJson({"query", "search", "--type", "wlak"}, 1);
  int status = 0;
  const json http = Post("/v1/search", {{"types", {"wlak"}}}, &status);
  ASSERT_EQ(status, 200) << http;
  EXPECT_EQ(http["matched"], 0);
  const json expected =
      json::array({{{"type", "wlak"}, {"nearest", {"locomotion/walk", "locomotion"}}}});
  EXPECT_EQ(http["unknown_types"], expected) << http;
  EXPECT_EQ(cli_json["unknown_types"], expected) << cli_json;
  // One known type among unknown ones still answers (exit 0), with the hint for the other.
  const testing::Process mixed =
      Cli({"query", "search", "--type", "walk", "--type", "rnu", "--limit", "1"});
  EXPECT_EQ(mixed.exit_code, 0) << mixed.err;
  EXPECT_NE(mixed.err.find("no group is of type 'rnu'"), std::string::npos) << mixed.err;
  EXPECT_NE(mixed.out.find("synthetic-walk-"), std::string::npos) << mixed.out;
  // A known type has no hint.
  const json known = Post("/v1/search", {{"types", {"walk"}}}, &status);
  EXPECT_EQ(known["unknown_types"], json::array()) << known;
}

}  // namespace
}  // namespace motionkb
