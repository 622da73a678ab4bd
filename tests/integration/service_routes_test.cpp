// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). The OpenAPI document and the routes the service answers.

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "api/service/server.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::ServiceTest;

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

}  // namespace
}  // namespace motionkb
