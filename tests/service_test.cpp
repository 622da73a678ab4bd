// The HTTP service: the real `motionkb serve` binary on a free loopback port, spoken to over
// HTTP. Every route, the role matrix, ETags and revisions, bad input of every class (always a
// 4xx, never a 5xx, and the library unchanged), limits, concurrency, shutdown, the log.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "api/service/auth.h"
#include "api/service/server.h"
#include "app/fit_steps.h"
#include "app/library_export.h"
#include "base/utf8.h"
#include "db/clip_index.h"
#include "db/frame_blob.h"
#include "db/library.h"
#include "importers/bvh_reader.h"
#include "query/transition.h"
#include "tests/service_support.h"
#include "tests/synthetic_gait.h"
#include "tests/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::MarkedBvh;
using testing::RawExchange;
using testing::ReadUntilClosed;
using testing::SendRaw;
using testing::ServerProcess;
using testing::TempDir;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    auto library = Library::Open(library_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    auto tokens = testing::AddRoleTokens(**library);
    ASSERT_TRUE(tokens.ok()) << tokens.status().ToString();
    tokens_ = std::move(tokens).value();
    // Three clips: walk_a and walk_b in locomotion/walk (style tags), idle at the top.
    Store(**library, "walk_a", "locomotion/walk", {{"style", "normal"}}, 30, 1.0);
    Store(**library, "walk_b", "locomotion/walk", {{"style", "tired"}}, 40, 2.0);
    Store(**library, "idle", "", {}, 10, 3.0);
  }

  void Store(Library& library, const std::string& name, const std::string& group,
             std::map<std::string, std::string> tags, int frames, double marker) {
    BvhReader reader;
    auto motion = reader.Parse(MarkedBvh(frames, marker), name + ".bvh");
    ASSERT_TRUE(motion.ok()) << motion.status().ToString();
    auto skeleton = library.PutSkeleton(motion->skeleton);
    ASSERT_TRUE(skeleton.ok());
    motion->clip.skeleton_id = *skeleton;
    motion->clip.name = name;
    motion->clip.group = group;
    motion->clip.tags = std::move(tags);
    ASSERT_TRUE(library.PutClip(motion->clip).ok());
  }

  void Start(std::vector<std::string> args = {}) {
    std::string error;
    if (std::find(args.begin(), args.end(), "--access-log") == args.end()) {
      args.emplace_back("--access-log");
      args.emplace_back(temp_.File("access.log"));
    }
    ASSERT_TRUE(server_.Start(library_, args, &error)) << error;
    client_ = server_.Client();
  }

  httplib::Headers As(const std::string& role) const {
    if (role == "none") return {};
    if (role == "bad") return {{"Authorization", "Bearer mkb_not-a-real-token"}};
    return {{"Authorization", "Bearer " + tokens_.at(role)}};
  }

  // The library's state as text, to prove that a failed request changed nothing.
  std::string Fingerprint() {
    OpenOptions options;
    options.read_only = true;
    options.create_if_missing = false;
    auto library = Library::Open(library_, options);
    EXPECT_TRUE(library.ok());
    if (!library.ok()) return "";
    std::string out;
    auto clips = (*library)->ListClips("");
    for (const ClipInfo& c : *clips) {
      out += c.name + "|" + c.group + "|" + std::to_string(c.frame_count) + "|" + c.content_hash +
             "|" + std::to_string(*(*library)->CurrentRevision(c.id)) + "\n";
      for (const auto& [k, v] : c.tags) out += "  " + k + "=" + v + "\n";
    }
    std::function<void(const GroupNode&)> walk = [&](const GroupNode& g) {
      out += "group " + g.path + " " + g.description + "\n";
      for (const GroupNode& child : g.children) walk(child);
    };
    auto tree = (*library)->GroupTree("");
    walk(*tree);
    auto skeletons = (*library)->ListSkeletons();
    for (const SkeletonInfo& s : *skeletons) {
      auto skeleton = (*library)->GetSkeleton(s.id);
      for (const Joint& j : skeleton->joints) {
        out += j.name + (j.limits ? " limited" : " free") + "\n";
      }
    }
    return out;
  }

  // The twelve synthetic walks of testing::StoreSyntheticWalks (tests/service_support.h).
  void StoreSyntheticWalks() {
    auto library = Library::Open(library_);
    ASSERT_TRUE(library.ok());
    const Status stored = testing::StoreSyntheticWalks(**library);
    ASSERT_TRUE(stored.ok()) << stored.ToString();
  }

  // A stored clip and its skeleton, read straight from the library file.
  struct Stored {
    Clip clip;
    Skeleton skeleton;
  };
  Stored ReadStored(const std::string& name) {
    OpenOptions options;
    options.read_only = true;
    options.create_if_missing = false;
    auto library = Library::Open(library_, options);
    EXPECT_TRUE(library.ok());
    if (!library.ok()) return {};
    auto info = (*library)->FindClip(name);
    EXPECT_TRUE(info.ok()) << name;
    if (!info.ok()) return {};
    auto clip = (*library)->ReadClip(info->id);
    auto skeleton = (*library)->GetSkeleton(info->skeleton_id);
    EXPECT_TRUE(clip.ok() && skeleton.ok());
    return {std::move(clip).value(), std::move(skeleton).value()};
  }

  httplib::Result PostBlend(const json& body, const std::string& role = "reader") {
    return client_->Post("/v1/blend", As(role), body.dump(), "application/json");
  }

  int64_t ClipId(const std::string& name) {
    auto res = client_->Get("/v1/clips/" + name, As("reader"));
    EXPECT_TRUE(res && res->status == 200);
    return res ? json::parse(res->body)["id"].get<int64_t>() : 0;
  }

  TempDir temp_;
  std::string library_;
  std::map<std::string, std::string> tokens_;
  ServerProcess server_;
  std::unique_ptr<httplib::Client> client_;
};

void ExpectProblem(const httplib::Result& res, int status, const std::string& detail_part = "") {
  ASSERT_TRUE(res) << "no response";
  EXPECT_EQ(res->status, status) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << res->body;
  auto body = json::parse(res->body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << res->body;
  EXPECT_EQ(body["status"], status);
  EXPECT_TRUE(body["title"].is_string());
  EXPECT_TRUE(body["detail"].is_string());
  if (!detail_part.empty()) {
    EXPECT_NE(body["detail"].get<std::string>().find(detail_part), std::string::npos)
        << "detail: " << body["detail"];
  }
}

// ExpectProblem, and the problem's "field" member names `field`.
void ExpectFieldProblem(const httplib::Result& res, int status, const std::string& field,
                        const std::string& detail_part = "") {
  ExpectProblem(res, status, detail_part);
  if (!res) return;
  const json body = json::parse(res->body, nullptr, false);
  EXPECT_EQ(body.value("field", std::string("(none)")), field) << res->body;
}

// ------------------------------------------------------------------ the spec and the routes

TEST_F(ServiceTest, OpenApiListsExactlyTheRoutesTheServiceAnswers) {
  Start();
  auto res = client_->Get("/v1/openapi.json");
  ASSERT_TRUE(res && res->status == 200);
  const json spec = json::parse(res->body);
  EXPECT_EQ(spec["openapi"].get<std::string>().substr(0, 2), "3.");
  std::set<std::pair<std::string, std::string>> documented, served;
  for (const auto& [path, item] : spec["paths"].items()) {
    for (const auto& [method, operation] : item.items()) {
      if (method == "parameters") continue;
      std::string upper = method;
      for (char& c : upper) c = static_cast<char>(std::toupper(c));
      documented.insert({upper, path});
      EXPECT_TRUE(operation.contains("responses")) << method << " " << path;
    }
  }
  std::map<std::string, std::string> roles;
  for (const RouteInfo& route : Service::Routes()) {
    served.insert({route.method, route.path});
    roles[route.method + " " + route.path] = route.role;
  }
  EXPECT_EQ(documented, served);
  // The documented role matches the enforced one.
  for (const auto& [path, item] : spec["paths"].items()) {
    for (const auto& [method, operation] : item.items()) {
      if (method == "parameters") continue;
      std::string upper = method;
      for (char& c : upper) c = static_cast<char>(std::toupper(c));
      EXPECT_EQ(operation.value("x-motionkb-role", ""), roles[upper + " " + path]) << path;
    }
  }
  // And over the wire: every documented path answers its methods (not 404/405) and refuses
  // the others with 405.
  const std::map<std::string, std::string> samples = {{"{id}", "walk_a"},
                                                      {"{path}", "locomotion/walk"}};
  for (const auto& [path, item] : spec["paths"].items()) {
    std::string url = path;
    if (url.rfind("/v1/skeletons/{id}", 0) == 0) url.replace(14, 4, "1");
    for (const auto& [from, to] : samples) {
      if (auto at = url.find(from); at != std::string::npos) url.replace(at, from.size(), to);
    }
    for (const std::string method : {"GET", "PUT", "POST", "DELETE", "PATCH"}) {
      std::string lower = method;
      for (char& c : lower) c = static_cast<char>(std::tolower(c));
      if (method == "DELETE" && item.contains(lower)) continue;  // destructive; covered below
      httplib::Request req;
      req.method = method;
      req.path = url;
      req.headers = As("admin");
      auto answer = client_->send(req);
      ASSERT_TRUE(answer) << method << " " << url;
      if (item.contains(lower)) {
        EXPECT_NE(answer->status, 404) << method << " " << url << ": " << answer->body;
        EXPECT_NE(answer->status, 405) << method << " " << url << ": " << answer->body;
        EXPECT_LT(answer->status, 500) << method << " " << url << ": " << answer->body;
      } else {
        EXPECT_EQ(answer->status, 405) << method << " " << url << ": " << answer->body;
        EXPECT_FALSE(answer->get_header_value("Allow").empty());
      }
    }
  }
  ExpectProblem(client_->Get("/v1/no-such-route", As("admin")), 404);
  ExpectProblem(client_->Get("/v2/clips", As("admin")), 404);
}

// ------------------------------------------------------------------ who may do what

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

TEST_F(ServiceTest, EachRoleAgainstEachClassOfRoute) {
  Start();
  const std::string bvh = MarkedBvh(5, 0.5);
  struct Probe {
    std::string role_needed;
    std::function<httplib::Result(const httplib::Headers&)> send;
  };
  const std::vector<Probe> probes = {
      {"none", [&](const httplib::Headers& h) { return client_->Get("/v1/health", h); }},
      {"reader", [&](const httplib::Headers& h) { return client_->Get("/v1/clips", h); }},
      {"reader", [&](const httplib::Headers& h) { return client_->Get("/v1/stats", h); }},
      {"reader",
       [&](const httplib::Headers& h) { return client_->Get("/v1/clips/walk_a/frames", h); }},
      {"author",
       [&](const httplib::Headers& h) {
         return client_->Post("/v1/clips?name=new_clip", h, bvh, "application/x-bvh");
       }},
      {"author",
       [&](const httplib::Headers& h) {
         return client_->Put("/v1/clips/walk_a", h, bvh, "application/x-bvh");  // 428 w/o If-Match
       }},
      {"admin",
       [&](const httplib::Headers& h) {
         return client_->Post("/v1/import?filename=imp.bvh", h, bvh, "application/x-bvh");
       }},
      {"admin",
       [&](const httplib::Headers& h) {
         return client_->Put("/v1/groups/x", h, "", "application/json");
       }},
      {"admin",
       [&](const httplib::Headers& h) {
         return client_->Put("/v1/skeletons/1/limits", h, "{\"joints\":{}}", "application/json");
       }},
      {"admin", [&](const httplib::Headers& h) { return client_->Delete("/v1/clips/nope", h); }},
  };
  const std::vector<std::string> callers = {"none", "bad", "reader", "author", "admin"};
  const std::map<std::string, int> rank = {
      {"none", 0}, {"bad", 0}, {"reader", 1}, {"author", 2}, {"admin", 3}};
  for (size_t i = 0; i < probes.size(); ++i) {
    for (const std::string& caller : callers) {
      auto res = probes[i].send(As(caller));
      ASSERT_TRUE(res) << i << " " << caller;
      const int needed = rank.at(probes[i].role_needed);
      SCOPED_TRACE("probe " + std::to_string(i) + " as " + caller + ": " + res->body);
      if (caller == "bad") {
        EXPECT_EQ(res->status, 401);  // a bad token is refused even where none is needed
      } else if (rank.at(caller) >= needed) {
        EXPECT_NE(res->status, 401);
        EXPECT_NE(res->status, 403);
        EXPECT_LT(res->status, 500);
      } else if (caller == "none") {
        EXPECT_EQ(res->status, 401);
        EXPECT_EQ(res->get_header_value("WWW-Authenticate"), "Bearer realm=\"motionkb\"");
      } else {
        EXPECT_EQ(res->status, 403);
      }
    }
  }
  ExpectProblem(client_->Get("/v1/clips", {{"Authorization", "Basic abc"}}), 401, "Bearer");
}

TEST_F(ServiceTest, OpenReadsNeedNoTokenButWritesStillDo) {
  Start({"--open-reads"});
  auto res = client_->Get("/v1/clips");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  ExpectProblem(client_->Post("/v1/clips?name=x", MarkedBvh(3, 1), "application/x-bvh"), 401);
}

TEST_F(ServiceTest, TokensFileAndTokenCommand) {
  // `motionkb token add` prints the token once and stores only its hash.
  const std::string tokens = temp_.File("tokens.txt");
  const std::string command = testing::MotionkbBinary() + " token add --role author --name ci" +
                              " --tokens " + tokens + " 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[256] = {};
  ASSERT_NE(fgets(buffer, sizeof buffer, pipe), nullptr);
  ASSERT_EQ(pclose(pipe), 0);
  std::string token = buffer;
  token.pop_back();
  ASSERT_EQ(token.rfind("mkb_", 0), 0u) << token;
  const std::string file = Slurp(tokens);
  EXPECT_EQ(file.find(token), std::string::npos) << "the token itself must not be stored";
  EXPECT_NE(file.find(HashToken(token)), std::string::npos);
  EXPECT_EQ(std::filesystem::status(tokens).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::none);

  Start({"--tokens", tokens});
  auto res = client_->Get("/v1/clips", {{"Authorization", "Bearer " + token}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  // Library tokens do not count when a tokens file is given.
  EXPECT_EQ(client_->Get("/v1/clips", As("admin"))->status, 401);
  EXPECT_EQ(client_->Delete("/v1/clips/idle", {{"Authorization", "Bearer " + token}})->status, 403);
  // The token never reaches the log.
  client_.reset();  // an idle keep-alive connection would hold the shutdown for its timeout
  EXPECT_EQ(server_.Stop(SIGTERM), 0);
  const std::string log = Slurp(temp_.File("access.log"));
  EXPECT_NE(log.find("GET /v1/clips 200"), std::string::npos) << log;
  EXPECT_EQ(log.find(token), std::string::npos);
  EXPECT_EQ(Slurp(library_).find(token), std::string::npos);
}

// ------------------------------------------------------------------ reads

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

TEST_F(ServiceTest, ClipListPagesWithACursorAndFilters) {
  Start();
  std::vector<std::string> names;
  std::string cursor;
  for (int page = 0; page < 5; ++page) {
    std::string url = "/v1/clips?limit=2" + (cursor.empty() ? "" : "&cursor=" + cursor);
    auto res = client_->Get(url, As("reader"));
    ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
    json body = json::parse(res->body);
    for (const json& clip : body["clips"]) names.push_back(clip["name"]);
    if (body["next_cursor"].is_null()) break;
    cursor = body["next_cursor"];
  }
  EXPECT_EQ(names, (std::vector<std::string>{"walk_a", "walk_b", "idle"}));
  auto names_of = [&](const std::string& url) {
    auto res = client_->Get(url, As("reader"));
    EXPECT_TRUE(res && res->status == 200);
    std::vector<std::string> out;
    const json body = json::parse(res->body);
    for (const json& clip : body["clips"]) out.push_back(clip["name"]);
    return out;
  };
  EXPECT_EQ(names_of("/v1/clips?group=locomotion"), (std::vector<std::string>{"walk_a", "walk_b"}));
  EXPECT_EQ(names_of("/v1/clips?tag=style=tired"), (std::vector<std::string>{"walk_b"}));
  EXPECT_EQ(names_of("/v1/clips?tag=style"), (std::vector<std::string>{"walk_a", "walk_b"}));
  EXPECT_EQ(names_of("/v1/clips?q=WALK_&tag=style=normal"), (std::vector<std::string>{"walk_a"}));
  EXPECT_TRUE(names_of("/v1/clips?group=nothing/here").empty());
  ExpectProblem(client_->Get("/v1/clips?cursor=garbage!", As("reader")), 400, "cursor");
  ExpectProblem(client_->Get("/v1/clips?limit=0", As("reader")), 400, "limit");
  ExpectProblem(client_->Get("/v1/clips?limit=100000", As("reader")), 400, "limit");
  ExpectProblem(client_->Get("/v1/clips?limit=ten", As("reader")), 400, "limit");
  ExpectProblem(client_->Get("/v1/clips?colour=red", As("reader")), 400, "colour");
}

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

// ------------------------------------------------------------------ writes

TEST_F(ServiceTest, PostedClipIsStoredAndVisibleToTheNextRequest) {
  Start();
  auto res = client_->Post("/v1/clips?name=jog&group=locomotion/jog&tag=style=light&tag=demo",
                           As("author"), MarkedBvh(12, 4.0), "application/x-bvh");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  json clip = json::parse(res->body);
  EXPECT_EQ(res->get_header_value("Location"), "/v1/clips/" + clip["id"].dump());
  EXPECT_EQ(res->get_header_value("ETag"), clip["etag"]);
  EXPECT_EQ(clip["frame_count"], 12);
  EXPECT_EQ(clip["tags"]["style"], "light");
  EXPECT_EQ(clip["tags"]["demo"], "");
  auto read = client_->Get("/v1/clips/jog", As("reader"));
  ASSERT_TRUE(read && read->status == 200);
  EXPECT_EQ(json::parse(read->body)["group"], "locomotion/jog");
  // The same name again is a conflict and changes nothing.
  const std::string before = Fingerprint();
  ExpectProblem(client_->Post("/v1/clips?name=jog", As("author"), MarkedBvh(3, 1), "text/plain"),
                409, "jog");
  EXPECT_EQ(Fingerprint(), before);
}

// Another process (here this test, through a connection of its own) holds the library's write
// lock: a write waits --writer-wait seconds for it, then answers 503 with Retry-After, naming
// the lock; once the lock is released the same write succeeds.
TEST_F(ServiceTest, AWriteLockHeldByAnotherProcessGivesA503WithRetryAfter) {
  Start({"--writer-wait", "1"});
  {
    auto other = Library::Open(library_, {.create_if_missing = false});
    ASSERT_TRUE(other.ok()) << other.status().ToString();
    auto held = (*other)->BeginTransaction();
    ASSERT_TRUE(held.ok()) << held.status().ToString();
    const std::string before = Fingerprint();
    auto res = client_->Post("/v1/clips?name=blocked", As("author"), MarkedBvh(5, 1.0),
                             "application/x-bvh");
    ExpectProblem(res, 503, "held the write lock for longer than 1000 ms");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->get_header_value("Retry-After"), "5");
    EXPECT_EQ(Fingerprint(), before);
  }  // the other connection rolls back and closes: the lock is free
  auto res =
      client_->Post("/v1/clips?name=blocked", As("author"), MarkedBvh(5, 1.0), "application/x-bvh");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "no response");
}

TEST_F(ServiceTest, RevisionsNeedTheCurrentETag) {
  Start();
  auto first = client_->Get("/v1/clips/walk_a", As("reader"));
  const std::string etag = first->get_header_value("ETag");
  const std::string before = Fingerprint();
  // Without If-Match: 428; with a stale one: 412; nothing changes.
  ExpectProblem(
      client_->Put("/v1/clips/walk_a", As("author"), MarkedBvh(20, 5), "application/x-bvh"), 428,
      "If-Match");
  httplib::Headers stale = As("author");
  stale.emplace("If-Match", "\"clip-1-r7\"");
  auto conflict = client_->Put("/v1/clips/walk_a", stale, MarkedBvh(20, 5), "application/x-bvh");
  ExpectProblem(conflict, 412, "revision 1");
  EXPECT_EQ(conflict->get_header_value("ETag"), etag);
  EXPECT_EQ(Fingerprint(), before);

  httplib::Headers current = As("author");
  current.emplace("If-Match", etag);
  auto saved = client_->Put("/v1/clips/walk_a", current, MarkedBvh(20, 5), "application/x-bvh");
  ASSERT_TRUE(saved && saved->status == 200) << (saved ? saved->body : "");
  json clip = json::parse(saved->body);
  EXPECT_EQ(clip["revision"], 2);
  EXPECT_EQ(clip["frame_count"], 20);
  EXPECT_EQ(clip["group"], "locomotion/walk");  // name, group and tags stay
  EXPECT_EQ(clip["tags"]["style"], "normal");
  EXPECT_NE(saved->get_header_value("ETag"), etag);
  // The next read sees the new frames.
  auto frames = client_->Get("/v1/clips/walk_a/frames?format=json&to=1", As("reader"));
  EXPECT_NEAR(json::parse(frames->body)["root_positions"][0][0].get<double>(), 5.0, 1e-6);
  // The old ETag is stale now.
  ExpectProblem(client_->Put("/v1/clips/walk_a", current, MarkedBvh(3, 6), "application/x-bvh"),
                412);
  auto revisions = client_->Get("/v1/clips/walk_a/revisions", As("reader"));
  json list = json::parse(revisions->body)["revisions"];
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["frame_count"], 30);
  EXPECT_TRUE(list[0]["frames_kept"].get<bool>());
  EXPECT_FALSE(list[0]["current"].get<bool>());
  EXPECT_EQ(list[1]["author"], "test-author");
  EXPECT_TRUE(list[1]["current"].get<bool>());
  // A bad body with the right ETag is a 400 naming the line, and changes nothing.
  httplib::Headers now = As("author");
  now.emplace("If-Match", saved->get_header_value("ETag"));
  const std::string after_save = Fingerprint();
  auto bad = client_->Put("/v1/clips/walk_a", now, "HIERARCHY\nROOT Hips\n{\n  OFFSET x",
                          "application/x-bvh");
  ExpectProblem(bad, 400);
  EXPECT_TRUE(json::parse(bad->body).contains("line")) << bad->body;
  EXPECT_EQ(Fingerprint(), after_save);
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

// ------------------------------------------------------------------ bad input, limits

TEST_F(ServiceTest, BadInputIsAClearFourHundredAndChangesNothing) {
  Start({"--max-json-kib", "4", "--max-upload-mib", "0.05", "--max-frames", "100"});
  const std::string before = Fingerprint();
  struct Case {
    std::string what;
    httplib::Result result;
    int status;
    std::string detail;
  };
  const std::string big_json =
      "{\"joints\": {\"Spine\": null, \"pad\": \"" + std::string(8000, 'x') + "\"}}";
  std::vector<Case> cases;
  auto add = [&](std::string what, httplib::Result r, int status, std::string detail) {
    cases.push_back({std::move(what), std::move(r), status, std::move(detail)});
  };
  add("malformed JSON",
      client_->Put("/v1/groups/g", As("admin"), "{\"description\": ", "application/json"), 400,
      "malformed JSON");
  add("wrong type",
      client_->Put("/v1/groups/g", As("admin"), R"({"description": 5})", "application/json"), 400,
      "description");
  add("unknown field",
      client_->Put("/v1/groups/g", As("admin"), R"({"descr": "x"})", "application/json"), 400,
      "descr");
  add("JSON too large",
      client_->Put("/v1/skeletons/1/limits", As("admin"), big_json, "application/json"), 413, "");
  add("wrong content type",
      client_->Put("/v1/groups/g", As("admin"), "description=x", "text/plain"), 415,
      "application/json");
  add("empty JSON clip", client_->Post("/v1/clips?name=j", As("author"), "{}", "application/json"),
      400, "format");
  add("bad BVH",
      client_->Post("/v1/clips?name=b", As("author"), "HIERARCHY\nROOT\n", "application/x-bvh"),
      400, "b.bvh:");
  add("empty body", client_->Post("/v1/clips?name=b", As("author"), "", "application/x-bvh"), 400,
      "empty");
  add("too many frames",
      client_->Post("/v1/clips?name=long", As("author"), MarkedBvh(150, 1), "application/x-bvh"),
      400, "150");
  add("upload too large",
      client_->Post("/v1/clips?name=huge", As("author"), std::string(60000, ' '),
                    "application/x-bvh"),
      413, "");
  add("bad glTF body",
      client_->Post("/v1/clips?name=g", As("author"), "glTF....", "model/gltf-binary"), 400, "");
  add("bad clip name",
      client_->Post("/v1/clips?name=%23hash", As("author"), MarkedBvh(3, 1), "application/x-bvh"),
      400, "#");
  add("bad group",
      client_->Post("/v1/clips?name=ok&group=a//b", As("author"), MarkedBvh(3, 1),
                    "application/x-bvh"),
      400, "group");
  add("bad scale",
      client_->Post("/v1/clips?name=ok&scale=-1", As("author"), MarkedBvh(3, 1),
                    "application/x-bvh"),
      400, "scale");
  add("bad up",
      client_->Post("/v1/clips?name=ok&up=x", As("author"), MarkedBvh(3, 1), "application/x-bvh"),
      400, "up");
  add("unknown clip", client_->Get("/v1/clips/ghost/revisions", As("reader")), 404, "ghost");
  add("unknown clip PUT",
      client_->Put(
          "/v1/clips/ghost",
          [&] {
            auto h = As("author");
            h.emplace("If-Match", "*");
            return h;
          }(),
          MarkedBvh(3, 1), "application/x-bvh"),
      404, "ghost");
  add("unknown group delete", client_->Delete("/v1/groups/ghost", As("admin")), 404, "ghost");
  add("top-level group", client_->Put("/v1/groups/%2F", As("admin"), "", "application/json"), 400,
      "");
  add("duplicate parameter", client_->Get("/v1/clips?limit=1&limit=2", As("reader")), 400, "limit");
  add("unknown parameter", client_->Get("/v1/stats?verbose=1", As("reader")), 400, "verbose");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    ExpectProblem(c.result, c.status, c.detail);
  }
  EXPECT_EQ(Fingerprint(), before);
  // The service is still fine.
  EXPECT_EQ(client_->Get("/v1/health")->status, 200);
}

TEST_F(ServiceTest, IdleConnectionsAreClosed) {
  Start({"--keep-alive", "1"});
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(server_.port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  timeval timeout{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  const auto start = std::chrono::steady_clock::now();
  char byte;
  const ssize_t n = ::recv(fd, &byte, 1, 0);  // the server hangs up on a silent client
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::close(fd);
  EXPECT_EQ(n, 0);
  EXPECT_LT(waited, 8.0);
}

TEST_F(ServiceTest, StalledBodiesAndStalledHeadersGetA408AndAClosedConnection) {
  // Idle keep-alive connections would be kept 60 s, longer than the 30 s each read below
  // waits: a connection that closes was closed for its stalled request.
  Start({"--io-timeout", "1", "--keep-alive", "60", "--threads", "8"});
  const std::string before = Fingerprint();
  const std::string body = MarkedBvh(20, 7);
  auto head = [&](const std::string& target, const std::string& role, const std::string& type,
                  size_t length) {
    return "POST " + target + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + tokens_[role] +
           "\r\nContent-Type: " + type + "\r\nContent-Length: " + std::to_string(length) +
           "\r\n\r\n";
  };
  // Each sends its headers and part of its body (or of its headers), then stalls; all at once,
  // so that the server's one-second read timeouts run side by side. Each gets its answer and
  // the connection closed right after it (not only once the keep-alive time has passed).
  struct Stall {
    std::string what;
    RawExchange exchange;
    bool body;  // its headers arrived (else its headers stalled: a 408 all the same)
  };
  std::vector<Stall> stalls;
  stalls.push_back({"motion body",
                    SendRaw(server_.port(), head("/v1/clips?name=slow", "author",
                                                 "application/x-bvh", body.size()) +
                                                body.substr(0, 40)),
                    true});
  stalls.push_back({"JSON body",
                    SendRaw(server_.port(),
                            head("/v1/search", "reader", "application/json", 100) + "{\"types\":"),
                    true});
  stalls.push_back({"import body",
                    SendRaw(server_.port(), head("/v1/import?filename=slow.bvh", "admin",
                                                 "application/octet-stream", body.size()) +
                                                body.substr(0, 40)),
                    true});
  stalls.push_back(
      {"headers only",
       SendRaw(server_.port(),
               head("/v1/clips?name=slow", "author", "application/x-bvh", body.size()) + "\r\n"),
       true});
  stalls.push_back({"half the headers",
                    SendRaw(server_.port(), "POST /v1/search HTTP/1.1\r\nHost: x\r\n"), false});
  for (Stall& stall : stalls) {
    SCOPED_TRACE(stall.what);
    ReadUntilClosed(stall.exchange);
    EXPECT_TRUE(stall.exchange.closed) << "the server kept a stalled connection for 30 s";
    const std::string& reply = stall.exchange.reply;
    EXPECT_EQ(reply.rfind("HTTP/1.1 408", 0), 0u) << reply;
    EXPECT_NE(reply.find("application/problem+json"), std::string::npos) << reply;
    EXPECT_NE(reply.find("Connection: close"), std::string::npos) << reply;
    EXPECT_NE(reply.find(stall.body ? "request body stopped arriving: no bytes for 1 s"
                                    : "headers stopped arriving: no bytes for 1 s"),
              std::string::npos)
        << reply;
  }
  EXPECT_EQ(Fingerprint(), before);
  EXPECT_EQ(client_->Get("/v1/health")->status, 200);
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

// ------------------------------------------------------------------ sampling and blending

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

// ------------------------------------------------------------------ concurrency

// Readers never see half a clip: every version of "shared" has 10 + r frames whose root x is
// r metres, so one response's metadata, ETag and frames must all name the same r.
TEST_F(ServiceTest, ReadersNeverSeeTornClipsWhileAWriterWorks) {
  Start({"--threads", "8"});
  ASSERT_EQ(
      client_->Post("/v1/clips?name=shared", As("author"), MarkedBvh(11, 1), "text/plain")->status,
      201);
  std::atomic<bool> stop{false};
  std::atomic<int> reads{0}, errors{0}, torn{0};
  std::atomic<int> committed_revision{1};
  std::mutex message_mutex;
  std::string first_message;
  auto fail = [&](std::atomic<int>& counter, const std::string& message) {
    ++counter;
    std::lock_guard<std::mutex> lock(message_mutex);
    if (first_message.empty()) first_message = message;
  };
  auto reader = [&](int which) {
    auto client = server_.Client();
    while (!stop) {
      const int seen_before = committed_revision.load();
      if (which % 2 == 0) {
        auto res = client->Get("/v1/clips/shared/frames?format=f32", As("reader"));
        if (!res || res->status != 200) {
          fail(errors, "frames: " + (res ? res->body : std::string("no response")));
          continue;
        }
        Clip clip;
        const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(res->body.data()),
                                             res->body.size());
        if (!DecodeFrameBlob(bytes, 3, clip).ok()) {
          fail(torn, "frames do not decode");
          continue;
        }
        const int r = static_cast<int>(std::lround(clip.root_positions.front().x));
        const std::string etag = res->get_header_value("ETag");
        if (clip.frame_count() != 10 + r ||
            clip.root_positions.back().x != clip.root_positions.front().x ||
            etag.find("-r" + std::to_string(r) + "\"") == std::string::npos) {
          fail(torn, "frames of revision " + std::to_string(r) + " with " +
                         std::to_string(clip.frame_count()) + " frames, ETag " + etag);
        }
        if (r < seen_before) fail(torn, "a committed revision was not visible");
      } else {
        auto res = client->Get("/v1/clips/shared", As("reader"));
        if (!res || res->status != 200) {
          fail(errors, "clip: " + (res ? res->body : std::string("no response")));
          continue;
        }
        const json clip = json::parse(res->body);
        const int r = clip["revision"];
        if (clip["frame_count"] != 10 + r) fail(torn, "metadata of revision " + std::to_string(r));
        if (r < seen_before) fail(torn, "a committed revision was not visible");
      }
      ++reads;
    }
  };
  std::vector<std::thread> readers;
  readers.reserve(4);
  for (int i = 0; i < 4; ++i) readers.emplace_back(reader, i);
  // The writer: revisions of "shared" and imports of other clips, interleaved.
  auto writer = server_.Client();
  int writes = 0;
  std::string etag = writer->Get("/v1/clips/shared", As("reader"))->get_header_value("ETag");
  for (int r = 2; r <= 25; ++r) {
    httplib::Headers headers = As("author");
    headers.emplace("If-Match", etag);
    auto saved = writer->Put("/v1/clips/shared", headers, MarkedBvh(10 + r, r), "text/plain");
    if (!saved || saved->status != 200) {
      fail(errors, "PUT: " + (saved ? saved->body : std::string("no response")));
      break;
    }
    etag = saved->get_header_value("ETag");
    committed_revision = r;
    httplib::MultipartFormDataItems files;
    for (int f = 0; f < 4; ++f) {
      files.push_back({"file", MarkedBvh(200, f),
                       "bulk_" + std::to_string(r) + "_" + std::to_string(f) + ".bvh",
                       "application/octet-stream"});
    }
    auto imported = writer->Post("/v1/import?group=bulk", As("admin"), files);
    if (!imported || imported->status != 200) {
      fail(errors, "import: " + (imported ? imported->body : std::string("no response")));
      break;
    }
    writes += 2;
  }
  stop = true;
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(errors.load(), 0) << first_message;
  EXPECT_EQ(torn.load(), 0) << first_message;
  EXPECT_EQ(writes, 48);
  EXPECT_GT(reads.load(), 50);
  auto stats = json::parse(client_->Get("/v1/stats", As("reader"))->body);
  EXPECT_EQ(stats["library"]["clips"], 3 + 1 + 24 * 4);
  EXPECT_GE(stats["requests"]["by_route"]["PUT /v1/clips/{id}"]["200"].get<int>(), 24);
}

// ------------------------------------------------------------------ shutdown, stats, log

TEST_F(ServiceTest, SigtermFinishesTheRequestInFlightThenCheckpointsAndExitsZero) {
  Start();
  // A request whose body is half sent when the signal arrives.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(server_.port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  const std::string body = MarkedBvh(20, 7);
  const std::string head =
      "POST /v1/clips?name=late HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + tokens_["author"] +
      "\r\nContent-Type: application/x-bvh\r\n" + "Content-Length: " + std::to_string(body.size()) +
      "\r\n\r\n";
  const std::string first = head + body.substr(0, body.size() / 2);
  ASSERT_EQ(::send(fd, first.data(), first.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(first.size()));
  // Wait until a worker is inside that request (the stats request itself is the other one).
  auto stats_client = server_.Client();
  for (int i = 0; i < 1000; ++i) {
    auto stats = stats_client->Get("/v1/stats", As("reader"));
    ASSERT_TRUE(stats && stats->status == 200);
    if (json::parse(stats->body)["requests"]["in_flight"].get<int>() >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stats_client.reset();
  ::kill(server_.pid(), SIGTERM);
  // Wait until the server says it is stopping (it has seen the signal).
  for (int i = 0; i < 1000 && server_.Stderr().find("stopping") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_NE(server_.Stderr().find("stopping"), std::string::npos);
  const std::string rest = body.substr(body.size() / 2);
  ASSERT_EQ(::send(fd, rest.data(), rest.size(), MSG_NOSIGNAL), static_cast<ssize_t>(rest.size()));
  std::string response;
  char buffer[4096];
  ssize_t n;
  while ((n = ::recv(fd, buffer, sizeof buffer, 0)) > 0) response.append(buffer, n);
  ::close(fd);
  EXPECT_EQ(response.rfind("HTTP/1.1 201", 0), 0u) << response;
  EXPECT_EQ(server_.Stop(SIGTERM), 0) << server_.Stderr();
  std::error_code ec;
  const auto wal = std::filesystem::file_size(library_ + "-wal", ec);
  EXPECT_TRUE(ec || wal == 0) << "the WAL holds " << wal << " bytes after shutdown";
  // The clip was committed.
  auto library = Library::Open(library_);
  EXPECT_TRUE((*library)->FindClip("late").ok());
}

TEST_F(ServiceTest, StatsCountRequestsByRouteAndStatusAndTheLogHasNoTokens) {
  Start();
  for (int i = 0; i < 3; ++i) client_->Get("/v1/clips/walk_a", As("reader"));
  client_->Get("/v1/clips/ghost", As("reader"));
  client_->Get("/v1/clips", As("none"));
  auto res = client_->Get("/v1/stats", As("reader"));
  ASSERT_TRUE(res && res->status == 200);
  json stats = json::parse(res->body);
  EXPECT_EQ(stats["requests"]["by_route"]["GET /v1/clips/{id}"]["200"], 3);
  EXPECT_EQ(stats["requests"]["by_route"]["GET /v1/clips/{id}"]["404"], 1);
  EXPECT_EQ(stats["requests"]["by_route"]["GET /v1/clips"]["401"], 1);
  EXPECT_EQ(stats["library"]["clips"], 3);
  EXPECT_EQ(stats["library"]["skeletons"], 1);
  EXPECT_EQ(stats["library"]["frames"], 80);
  EXPECT_GT(stats["library"]["bytes"].get<int64_t>(), 0);
  EXPECT_GE(stats["uptime_seconds"].get<double>(), 0.0);
  client_.reset();
  ASSERT_EQ(server_.Stop(SIGINT), 0);
  const std::string log = Slurp(temp_.File("access.log"));
  EXPECT_NE(log.find("GET /v1/clips/walk_a 200 "), std::string::npos) << log;
  EXPECT_NE(log.find("us role=reader"), std::string::npos) << log;
  EXPECT_NE(log.find("GET /v1/clips 401 "), std::string::npos) << log;
  for (const auto& [role, token] : tokens_) EXPECT_EQ(log.find(token), std::string::npos) << role;
}

// ------------------------------------------------------------------ transition, fit_steps, save_as

TEST_F(ServiceTest, BlendTransitionIsTheLibrarysTransitionAndNamesBadFields) {
  StoreSyntheticWalks();
  Start();
  const Stored a = ReadStored("synthetic-walk-1"), b = ReadStored("synthetic-walk-7");
  const json request = {{"operation", "transition"},
                        {"from", {{"clip", "synthetic-walk-1"}, {"frame", 60}}},
                        {"to", {{"clip", "synthetic-walk-7"}, {"frame", 30}}},
                        {"duration", 0.5},
                        {"head_frames", 30},
                        {"tail_frames", 45}};
  // The library's own transition of the same clips and settings.
  TransitionOptions options;
  options.duration = 0.5;
  options.head_frames = 30;
  options.tail_frames = 45;
  TransitionInfo expected_info;
  auto expected = Transition(a.clip, 60, b.clip, 30, a.skeleton, options, &expected_info);
  ASSERT_TRUE(expected.ok()) << expected.status().ToString();

  auto res = PostBlend(request);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_EQ(out["operation"], "transition");
  EXPECT_EQ(out["method"], "crossfade");
  EXPECT_EQ(out["from"]["clip"], "synthetic-walk-1");
  EXPECT_EQ(out["to"]["frame"], 30);
  EXPECT_EQ(out["frames"], expected->frame_count());
  EXPECT_EQ(out["switch_frame"], expected_info.switch_frame);
  EXPECT_EQ(out["transition_frames"], expected_info.transition_frames);
  EXPECT_EQ(out["phase_aligned"], expected_info.phase_aligned);
  EXPECT_TRUE(out["half_life"].is_null());
  EXPECT_TRUE(out["quality"]["skate"].is_object()) << out["quality"];
  const json& roots = out["clip"]["frames"]["root_positions"];
  ASSERT_EQ(roots.size(), static_cast<size_t>(expected->frame_count()));
  for (size_t f = 0; f < roots.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(roots[f][k].get<double>(), expected->root_positions[f][k], 1e-5) << f;
    }
  }

  // Inertialization with a half life, as a BVH file.
  json inert = request;
  inert["method"] = "inertialize";
  inert["half_life"] = 0.1;
  options.method = TransitionMethod::kInertialize;
  options.half_life = 0.1;
  auto expected_inert = Transition(a.clip, 60, b.clip, 30, a.skeleton, options, &expected_info);
  ASSERT_TRUE(expected_inert.ok());
  res = PostBlend(inert);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(json::parse(res->body)["half_life"], 0.1);
  EXPECT_EQ(json::parse(res->body)["frames"], expected_inert->frame_count());
  inert["format"] = "bvh";
  res = PostBlend(inert);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(res->body.rfind("HIERARCHY", 0), 0u);
  EXPECT_EQ(res->get_header_value("Motionkb-Switch-Frame"),
            std::to_string(expected_info.switch_frame));
  EXPECT_EQ(res->get_header_value("Motionkb-Frame-Count"),
            std::to_string(expected_inert->frame_count()));
  BvhReader reader;
  auto parsed = reader.Parse(res->body, "t.bvh");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->clip.frame_count(), expected_inert->frame_count());

  // Bad fields: each a 400 naming it (a 404 for an unknown clip), nothing stored.
  const std::string before = Fingerprint();
  const std::string frames_a = std::to_string(a.clip.frame_count());
  json bad = request;
  bad["from"]["frame"] = a.clip.frame_count();
  ExpectFieldProblem(
      PostBlend(bad), 400, "from.frame",
      "frame " + frames_a + " is outside clip 'synthetic-walk-1' (" + frames_a + " frames");
  bad = request;
  bad["to"]["frame"] = -1;
  ExpectFieldProblem(PostBlend(bad), 400, "to.frame", "frame -1 is outside clip");
  bad = request;
  bad["to"]["frame"] = "30";
  ExpectFieldProblem(PostBlend(bad), 400, "to.frame");
  bad = request;
  bad["to"]["frame"] = 1.5;
  ExpectFieldProblem(PostBlend(bad), 400, "to.frame");
  bad = request;
  bad["from"]["clip"] = "no-such-walk";
  ExpectProblem(PostBlend(bad), 404, "from.clip");
  bad = request;
  bad.erase("to");
  ExpectFieldProblem(PostBlend(bad), 400, "to", "missing");
  bad = request;
  bad["from"].erase("frame");
  ExpectFieldProblem(PostBlend(bad), 400, "from.frame", "missing");
  bad = request;
  bad["from"]["time"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "from.time", "unknown field");
  bad = request;
  bad["from"] = "synthetic-walk-1@60";
  ExpectFieldProblem(PostBlend(bad), 400, "from");
  bad = request;
  bad["speed"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "speed", "unknown field");
  bad = request;
  bad["method"] = "morph";
  ExpectFieldProblem(PostBlend(bad), 400, "method", "morph");
  bad = request;
  bad["duration"] = 0;
  ExpectFieldProblem(PostBlend(bad), 400, "duration", "positive");
  bad = request;
  bad["duration"] = 1e6;
  ExpectFieldProblem(PostBlend(bad), 400, "duration");
  bad = request;
  bad["half_life"] = 0.1;  // a crossfade has no half life
  ExpectFieldProblem(PostBlend(bad), 400, "half_life", "applies to field 'method' inertialize");
  bad = request;
  bad["head_frames"] = -2;
  ExpectFieldProblem(PostBlend(bad), 400, "head_frames");
  bad = request;
  bad["tail_frames"] = "all";
  ExpectFieldProblem(PostBlend(bad), 400, "tail_frames");
  bad = request;
  bad["phase_align"] = "yes";
  ExpectFieldProblem(PostBlend(bad), 400, "phase_align");
  bad = request;
  bad["format"] = "csv";
  ExpectFieldProblem(PostBlend(bad), 400, "format");
  bad = request;
  bad["to"] = {{"clip", "walk_a"}, {"frame", 3}};  // the three-joint skeleton
  ExpectFieldProblem(PostBlend(bad), 400, "to.clip", "different skeletons");
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, BlendFitStepsEndsAtTheDistanceAndNamesBadFields) {
  StoreSyntheticWalks();
  Start();
  // synthetic-walk-4: 1.1 m/s straight ahead.
  const json request = {
      {"operation", "fit_steps"}, {"clip", "synthetic-walk-4"}, {"distance", 4.2}};
  auto res = PostBlend(request);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_EQ(out["operation"], "fit_steps");
  EXPECT_EQ(out["source"]["clip"], "synthetic-walk-4");
  const int steps = out["steps"].get<int>();
  ASSERT_GT(steps, 0);
  EXPECT_NEAR(out["step_length"].get<double>() * steps, 4.2, 1e-9);
  EXPECT_GE(out["step_length"].get<double>(), out["step_range"][0].get<double>());
  EXPECT_LE(out["step_length"].get<double>(), out["step_range"][1].get<double>());
  EXPECT_EQ(out["steps_counted"], steps);
  // Measured here from the answered frames: the pelvis (joint 0) ends 4.2 m from its start on
  // the floor, within 2 cm.
  const json& roots = out["clip"]["frames"]["root_positions"];
  ASSERT_EQ(roots.size(), out["frames"].get<size_t>());
  const double dx = roots.back()[0].get<double>() - roots.front()[0].get<double>();
  const double dz = roots.back()[2].get<double>() - roots.front()[2].get<double>();
  EXPECT_NEAR(std::hypot(dx, dz), 4.2, 0.02);
  EXPECT_LT(out["end_error_cm"].get<double>(), 2.0);
  EXPECT_NEAR(out["travelled"].get<double>(), std::hypot(dx, dz), 1e-4);
  // The library-side function gives the same fit.
  {
    OpenOptions options;
    options.read_only = true;
    auto library = Library::Open(library_, options);
    ASSERT_TRUE(library.ok());
    auto index = ClipIndex::Load(**library);
    ASSERT_TRUE(index.ok());
    auto info = (*library)->FindClip("synthetic-walk-4");
    ASSERT_TRUE(info.ok());
    FitStepsSettings settings;
    settings.distance = 4.2;
    auto fitted = FitStepsOfClip(**library, *index, *info, settings,
                                 [](std::string_view s) { return std::string(s); });
    ASSERT_TRUE(fitted.ok()) << fitted.status().ToString();
    EXPECT_EQ(fitted->result.steps, steps);
    EXPECT_EQ(fitted->result.clip.frame_count(), out["frames"].get<int>());
  }

  // A given step count, as a GLB file.
  json six = request;
  six["steps"] = 6;
  six["format"] = "glb";
  res = PostBlend(six);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(res->body.substr(0, 4), "glTF");
  EXPECT_EQ(res->get_header_value("Motionkb-Steps"), "6");
  EXPECT_LT(std::stod(res->get_header_value("Motionkb-End-Error-Cm")), 2.0);

  // A target time: arrival within half a frame, along a straight line, the result's own
  // stride and cadence reported.
  json timed = request;
  timed["time"] = 4.0;
  res = PostBlend(timed);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json t = json::parse(res->body);
  EXPECT_NEAR(t["arrival_time"].get<double>(), 4.0, 0.5 / t["fps"].get<double>());
  EXPECT_EQ(t["time"], 4.0);
  EXPECT_NEAR(t["stride"].get<double>(), 2.0 * t["step"].get<double>(), 1e-12);
  EXPECT_NEAR(t["cadence"].get<double>(), 60.0 * t["steps"].get<int>() / 4.0, 1.0);
  EXPECT_NEAR(t["measured"]["cadence"].get<double>(), t["cadence"].get<double>(), 3.0);
  EXPECT_LE(t["lateral_m"].get<double>(), 0.042);

  // A search for the cycle instead of a clip: the walks nearest 1.4 m/s are 6, 7 and 8.
  json search = {{"operation", "fit_steps"},
                 {"search", {{"types", {"locomotion/walk"}}, {"gait", "walk"}, {"speed", 1.4}}},
                 {"distance", 3.0}};
  res = PostBlend(search);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json found = json::parse(res->body);
  const std::string source = found["source"]["clip"].get<std::string>();
  EXPECT_TRUE(source == "synthetic-walk-6" || source == "synthetic-walk-7" ||
              source == "synthetic-walk-8")
      << source;
  EXPECT_NEAR(found["step_length"].get<double>() * found["steps"].get<int>(), 3.0, 1e-9);

  const std::string before = Fingerprint();
  json bad = request;
  bad.erase("distance");
  ExpectFieldProblem(PostBlend(bad), 400, "distance", "missing");
  bad = request;
  bad["distance"] = -1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "distance", "positive");
  bad = request;
  bad["distance"] = "far";
  ExpectFieldProblem(PostBlend(bad), 400, "distance");
  bad = request;
  bad["steps"] = -1;
  ExpectFieldProblem(PostBlend(bad), 400, "steps");
  bad = request;
  bad["cycle"] = 999;
  ExpectFieldProblem(PostBlend(bad), 400, "cycle", "gait cycles");
  bad = request;
  bad["min_step"] = 0.9;
  bad["max_step"] = 0.5;
  ExpectFieldProblem(PostBlend(bad), 400, "max_step");
  bad = request;
  bad["min_step"] = 0.8;
  bad["max_step"] = 0.9;
  bad["distance"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "distance", "cannot be covered in whole steps");
  bad = request;
  bad["hold_seconds"] = -1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "hold_seconds");
  bad = request;
  bad["steps"] = 1;  // a 4.2 m step
  ExpectFieldProblem(PostBlend(bad), 400, "steps", "outside the step range");
  bad = request;
  bad["time"] = -1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "time");
  bad = request;
  bad["time"] = 0.5;  // 8.4 m/s
  ExpectFieldProblem(PostBlend(bad), 400, "time", "cannot be covered");
  bad = request;
  bad["min_cadence"] = 90.0;  // without a time
  ExpectFieldProblem(PostBlend(bad), 400, "min_cadence", "applies with");
  bad = request;
  bad["clip"] = "no-such-walk";
  ExpectFieldProblem(PostBlend(bad), 404, "clip", "no-such-walk");
  bad = request;
  bad["clip"] = "walk_a";  // no feet, no gait cycle
  ExpectFieldProblem(PostBlend(bad), 400, "clip", "no gait cycle");
  bad = request;
  bad["search"] = search["search"];
  ExpectFieldProblem(PostBlend(bad), 400, "search", "not both");
  bad = request;
  bad.erase("clip");
  ExpectFieldProblem(PostBlend(bad), 400, "clip", "missing");
  bad = request;
  bad["stride"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "stride", "unknown field");
  bad = search;
  bad["search"].erase("speed");
  ExpectFieldProblem(PostBlend(bad), 400, "search.speed", "missing");
  bad = search;
  bad["search"]["gait"] = "jump";
  ExpectFieldProblem(PostBlend(bad), 400, "search.gait");
  bad = search;
  bad["search"]["tags"] = {"=x"};
  ExpectFieldProblem(PostBlend(bad), 400, "search.tags[0]");
  bad = search;
  bad["search"]["style"] = "test";
  ExpectFieldProblem(PostBlend(bad), 400, "search.style", "unknown field");
  bad = search;
  bad["search"]["types"] = {"locomotion/run"};
  ExpectFieldProblem(PostBlend(bad), 422, "search");
  bad = search;
  bad["cycle"] = 0;
  ExpectFieldProblem(PostBlend(bad), 400, "cycle");
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, BlendSaveAsStoresTheResultForAuthorsOnly) {
  StoreSyntheticWalks();
  Start();
  const json synth = {
      {"operation", "synth"},
      {"types", {"locomotion/walk"}},
      {"tags", {"style=test"}},
      {"speed", 1.25},
      {"duration", 2.0},
      {"save_as", {{"name", "synth-1.25"}, {"group", "made/synth"}, {"tags", {{"take", "1"}}}}}};
  const json transition = {{"operation", "transition"},
                           {"from", {{"clip", "synthetic-walk-1"}, {"frame", 60}}},
                           {"to", {{"clip", "synthetic-walk-7"}, {"frame", 30}}},
                           {"save_as", {{"name", "walk-1-to-7"}}}};
  const json fit = {{"operation", "fit_steps"},
                    {"clip", "synthetic-walk-4"},
                    {"distance", 3.3},
                    {"save_as", {{"name", "walk-3.3m"}, {"group", "made/steps"}}}};
  // Storing needs the author role: a reader's token is refused, an anonymous call too; a plain
  // blend (no save_as) stays a read.
  const std::string before = Fingerprint();
  for (const json& request : {synth, transition, fit}) {
    SCOPED_TRACE(request["operation"].get<std::string>());
    ExpectFieldProblem(PostBlend(request, "reader"), 403, "save_as", "author");
    ExpectProblem(PostBlend(request, "none"), 401);
    json plain = request;
    plain.erase("save_as");
    auto res = PostBlend(plain, "reader");
    EXPECT_TRUE(res && res->status == 200) << (res ? res->body : "");
  }
  EXPECT_EQ(Fingerprint(), before);

  // Author and admin store; the answer is a 201 with the new clip's id and Location.
  struct Case {
    json request;
    std::string role, name, group;
  };
  for (const Case& c : {Case{synth, "author", "synth-1.25", "made/synth"},
                        Case{transition, "admin", "walk-1-to-7", ""},
                        Case{fit, "author", "walk-3.3m", "made/steps"}}) {
    SCOPED_TRACE(c.name);
    auto res = PostBlend(c.request, c.role);
    ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
    const json out = json::parse(res->body);
    const int64_t id = out["clip_id"].get<int64_t>();
    EXPECT_EQ(res->get_header_value("Location"), "/v1/clips/" + std::to_string(id));
    EXPECT_FALSE(out.contains("clip")) << "a stored result is fetched from its Location";
    auto stored = client_->Get(res->get_header_value("Location"), As("reader"));
    ASSERT_TRUE(stored && stored->status == 200);
    const json info = json::parse(stored->body);
    EXPECT_EQ(info["name"], c.name);
    EXPECT_EQ(info["group"], c.group);
    EXPECT_EQ(info["frame_count"], out["frames"]);
    EXPECT_EQ(info["id"], id);
    EXPECT_EQ(ClipId(c.name), id);
  }
  const json saved = json::parse(client_->Get("/v1/clips/synth-1.25", As("reader"))->body);
  EXPECT_EQ(saved["tags"]["take"], "1");
  EXPECT_EQ(saved["tags"]["synthesized"], "speed");
  // The stored transition is the one the service answers without save_as.
  {
    json plain = transition;
    plain.erase("save_as");
    const json answered = json::parse(PostBlend(plain)->body);
    const json frames =
        json::parse(client_->Get("/v1/clips/walk-1-to-7/frames?format=json", As("reader"))->body);
    ASSERT_EQ(frames["root_positions"].size(), answered["clip"]["frames"]["root_positions"].size());
    EXPECT_NEAR(frames["root_positions"].back()[2].get<double>(),
                answered["clip"]["frames"]["root_positions"].back()[2].get<double>(), 1e-5);
  }

  // Bad save_as fields are 400s naming them; a taken name is a 409; nothing is stored.
  const std::string after = Fingerprint();
  auto with_save = [&](const json& save) {
    json request = fit;
    request["save_as"] = save;
    return PostBlend(request, "author");
  };
  ExpectFieldProblem(with_save({{"name", ""}}), 400, "save_as.name", "empty");
  ExpectFieldProblem(with_save({{"name", "#3"}}), 400, "save_as.name", "'#'");
  ExpectFieldProblem(with_save({{"name", 3}}), 400, "save_as.name");
  ExpectFieldProblem(with_save({{"group", "made"}}), 400, "save_as.name", "missing");
  ExpectFieldProblem(with_save({{"name", "x"}, {"group", "made//steps"}}), 400, "save_as.group",
                     "empty segment");
  ExpectFieldProblem(with_save({{"name", "x"}, {"group", "../up"}}), 400, "save_as.group");
  ExpectFieldProblem(with_save({{"name", "x"}, {"tags", {{"bad key", "v"}}}}), 400,
                     "save_as.tags.bad key");
  ExpectFieldProblem(with_save({{"name", "x"}, {"tags", {{"k", 3}}}}), 400, "save_as.tags.k");
  ExpectFieldProblem(with_save({{"name", "x"}, {"tags", {"k=v"}}}), 400, "save_as.tags");
  ExpectFieldProblem(with_save({{"name", "x"}, {"replace", true}}), 400, "save_as.replace",
                     "unknown field");
  ExpectFieldProblem(with_save("x"), 400, "save_as");
  ExpectFieldProblem(with_save({{"name", "walk-3.3m"}}), 409, "save_as.name", "already exists");
  ExpectFieldProblem(with_save({{"name", "synthetic-walk-0"}}), 409, "save_as.name");
  // A bad operation field fails before anything is stored.
  json bad = fit;
  bad["distance"] = -2.0;
  ExpectFieldProblem(PostBlend(bad, "author"), 400, "distance");
  EXPECT_EQ(Fingerprint(), after);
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

// The whole body must arrive within --body-timeout even when each byte comes well inside the
// socket's --io-timeout: a body trickled a byte every 50 ms gets a 408 once a second has
// passed, and nothing is stored. The loop is bounded by the body's length (far more than a
// second of bytes); no timing is asserted.
TEST_F(ServiceTest, TrickledBodiesGetA408AfterTheBodyTimeout) {
  Start({"--body-timeout", "1", "--io-timeout", "5", "--keep-alive", "60"});
  const std::string before = Fingerprint();
  const std::string body = MarkedBvh(40, 5);  // well over a second of bytes at 20 a second
  ASSERT_GT(body.size(), 200u);
  struct Route {
    std::string target, role, detail;
  };
  for (const Route& route :
       {Route{"/v1/clips?name=trickle", "author", "the request body did not arrive within 1 s"},
        Route{"/v1/import?filename=trickle.bvh", "admin",
              "the request body did not arrive within 1 s"}}) {
    SCOPED_TRACE(route.target);
    const std::string head =
        "POST " + route.target + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
        tokens_[route.role] +
        "\r\nContent-Type: application/x-bvh\r\nContent-Length: " + std::to_string(body.size()) +
        "\r\n\r\n";
    RawExchange exchange = SendRaw(server_.port(), head);
    size_t sent = 0;
    bool answered = false;
    while (sent < body.size() && !answered) {
      if (::send(exchange.fd, body.data() + sent, 1, MSG_NOSIGNAL) != 1) break;
      ++sent;
      pollfd p{exchange.fd, POLLIN, 0};
      answered = ::poll(&p, 1, 50) > 0;  // the gap between bytes, cut short by an answer
    }
    ReadUntilClosed(exchange);
    EXPECT_LT(sent, body.size()) << "the whole body went through";
    const std::string& reply = exchange.reply;
    EXPECT_EQ(reply.rfind("HTTP/1.1 408", 0), 0u) << reply;
    EXPECT_NE(reply.find("application/problem+json"), std::string::npos) << reply;
    EXPECT_NE(reply.find(route.detail), std::string::npos) << reply;
    EXPECT_TRUE(exchange.closed);
  }
  EXPECT_EQ(Fingerprint(), before);
  EXPECT_EQ(client_->Get("/v1/clips/trickle", As("reader"))->status, 404);
}

// ------------------------------------------------------------------ joint limits on store

// The spine's (joint 1's) angle about Z in degrees on frame `f` of a GET frames answer: the
// fixture's clips (MarkedBvh) turn it about Z only.
double SpineZDegrees(const json& frames, int f) {
  const json& q = frames["rotations"][f][1];
  double z = q[2].get<double>(), w = q[3].get<double>();
  if (w < 0.0) z = -z, w = -w;
  return 2.0 * std::atan2(z, w) * 180.0 / 3.14159265358979323846;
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

namespace motionkb {
namespace {

// The status code of a raw exchange's first answer ("HTTP/1.1 400 ..." -> 400), 0 for none.
int RawStatus(const RawExchange& exchange) {
  if (exchange.reply.compare(0, 9, "HTTP/1.1 ") != 0) return 0;
  return std::atoi(exchange.reply.c_str() + 9);
}

// One request on its own connection, bytes as given (no client library to encode them).
RawExchange Exchange(int port, const std::string& request_line, const std::string& headers = "",
                     const std::string& body = "") {
  std::string bytes = request_line + "\r\nHost: x\r\nConnection: close\r\n" + headers;
  if (!body.empty()) bytes += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  bytes += "\r\n" + body;
  RawExchange exchange = SendRaw(port, bytes);
  ReadUntilClosed(exchange);
  return exchange;
}

TEST_F(ServiceTest, InvalidUtf8InEveryPartOfARequestIsAFourHundredAndTheServiceGoesOn) {
  Start();
  const std::string before = Fingerprint();
  const std::string admin = "Authorization: Bearer " + tokens_.at("admin") + "\r\n";
  const std::string json_type = "Content-Type: application/json\r\n";
  struct Case {
    std::string line, headers, body;
    int status;
  };
  const std::vector<Case> cases = {
      {"GET /%FF HTTP/1.1", "", "", 400},
      {"GET /v1/health%FF HTTP/1.1", "", "", 400},
      {"GET /v1/clips/%FF HTTP/1.1", admin, "", 400},
      {"GET /\xFF HTTP/1.1", "", "", 400},
      {"GET /v1/clips?group=%FF HTTP/1.1", admin, "", 400},
      {"GET /v1/clips?q=caf%E9 HTTP/1.1", admin, "", 400},
      {"GET /v1/clips?%FF=1 HTTP/1.1", admin, "", 400},
      {"PUT /v1/groups/g%FF HTTP/1.1", admin, "", 400},
      {"POST /v1/clips?name=bad%FF HTTP/1.1", admin + "Content-Type: application/x-bvh\r\n",
       MarkedBvh(5, 1.0), 400},
      {"POST /v1/clips?name=ok&tag=style%3D%FF HTTP/1.1",
       admin + "Content-Type: application/x-bvh\r\n", MarkedBvh(5, 1.0), 400},
      {"POST /v1/clips?name=ok&description=%FF HTTP/1.1",
       admin + "Content-Type: application/x-bvh\r\n", MarkedBvh(5, 1.0), 400},
      {"POST /v1/search HTTP/1.1", admin + json_type, "{\"text\": \"\xFF\"}", 400},
      {"POST /v1/search HTTP/1.1", admin + json_type, "{\"text\": \"\\udcff\"}", 400},
      {"POST /v1/search HTTP/1.1", admin + json_type, "{\"speed\": 1e309}", 400},
      {"POST /v1/sample HTTP/1.1", admin + json_type, "{\"clip\": \"walk_a\", \"time\": -1e999}",
       400},
      {"GET /v1/health HTTP/1.1", "Authorization: Bearer \xFF\xFE\r\n", "", 401},
      {"GET /v1/clips HTTP/1.1", "Authorization: Bearer \xFF\r\n", "", 401},
      {"GET /v1/groups HTTP/1.1", admin + "X-Note: caf\xE9\r\nIf-None-Match: \"\xFF\"\r\n", "",
       200},
      {"POST /v1/search HTTP/1.1", admin + "Content-Type: application/\xFFjson\r\n", "{}", 415},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(QuoteForMessage(c.line + " " + c.headers));
    RawExchange exchange = Exchange(server_.port(), c.line, c.headers, c.body);
    EXPECT_EQ(RawStatus(exchange), c.status) << exchange.reply;
    EXPECT_LT(RawStatus(exchange), 500) << exchange.reply;
    const size_t body = exchange.reply.find("\r\n\r\n");
    if (RawStatus(exchange) >= 400 && body != std::string::npos) {
      // The problem itself is valid UTF-8 JSON.
      EXPECT_TRUE(json::accept(exchange.reply.substr(body + 4))) << exchange.reply;
    }
  }
  // Alive, and every read still answers for everyone.
  for (const char* path : {"/v1/health", "/v1/clips", "/v1/skeletons", "/v1/groups"}) {
    auto res = client_->Get(path, As("reader"));
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 200) << path;
  }
  auto search = client_->Post("/v1/search", As("reader"), "{}", "application/json");
  ASSERT_TRUE(search);
  EXPECT_EQ(search->status, 200);
  EXPECT_EQ(Fingerprint(), before);
  EXPECT_EQ(::kill(server_.pid(), 0), 0);
}

TEST_F(ServiceTest, ClipNamesThatArePathsAndHugeKeyframeRatesAreRefused) {
  Start();
  const std::string before = Fingerprint();
  for (const std::string name : {"..%2F..%2Fx", "%2Fetc%2Fpasswd", "a%5Cb", "..", "%23"}) {
    auto res = client_->Post("/v1/clips?name=" + name, As("author"), MarkedBvh(5, 1.0),
                             "application/x-bvh");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << name << ": " << res->body;
    EXPECT_NE(res->body.find("clip name"), std::string::npos) << res->body;
  }
  // 454,545 fps: a few hundred bytes that once stored a million frames.
  json keys = {
      {"format", "motionkb-clip"},
      {"version", 1},
      {"name", "tiny"},
      {"fps", 454545},
      {"skeleton",
       {{"name", "two"},
        {"joints",
         {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.9, 0}}},
          {{"name", "Spine"}, {"parent", "Hips"}, {"offset", {0, 0.1, 0}}}}}}},
      {"keys",
       {{"duration", 2.2},
        {"root",
         {{{"t", 0}, {"position", {0, 0.9, 0}}}, {{"t", 2.2}, {"position", {1, 0.9, 0}}}}}}}};
  auto res = client_->Post("/v1/clips", As("author"), keys.dump(), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400) << res->body;
  EXPECT_NE(res->body.find("--max-fps"), std::string::npos) << res->body;
  std::string overflow = keys.dump();
  overflow.replace(overflow.find("\"fps\":454545"), 12, "\"fps\":1e309");
  res = client_->Post("/v1/clips", As("author"), overflow, "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400) << res->body;
  EXPECT_EQ(Fingerprint(), before);
}

}  // namespace
}  // namespace motionkb
