// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Who may do what: each role against each class of route, open
// reads, the tokens file and `motionkb token`; the access log and stats carry no token.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "api/service/auth.h"
#include "db/library.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::ServiceTest;
using testing::Slurp;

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

}  // namespace
}  // namespace motionkb
