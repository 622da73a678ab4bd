// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Limits and bad requests: bad input is a clear 400 that changes
// nothing, idle, stalled and trickled connections, invalid UTF-8 in every part of a request, and
// SIGTERM mid-request.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/service/auth.h"
#include "base/utf8.h"
#include "db/library.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::RawExchange;
using testing::ReadUntilClosed;
using testing::SendRaw;
using testing::ServiceTest;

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

}  // namespace
}  // namespace motionkb
