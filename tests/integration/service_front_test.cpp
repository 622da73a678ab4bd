// The service's front (api/service/http_front.h) against the real `motionkb serve`: slow and
// dripping clients cost no worker (others are answered while a thousand are open), the header and
// body deadlines, the per-address cap, framing errors answered at once (Content-Length -1, a 9 KB
// header, a huge chunked body stopped at the limit without keeping the memory), idle
// keep-alive connections closed, pipelined requests answered in order, 100-continue.

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "api/service/auth.h"
#include "bench/loopback_socket.h"
#include "db/library.h"
#include "importers/bvh_reader.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::MarkedBvh;
using testing::ServerProcess;
using testing::TempDir;

bool SendAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n <= 0) return false;
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

// Everything the server sends until it closes the connection; `closed` is false when it sent
// nothing for `guard_seconds` instead (a generous bound: the server's own deadlines are what
// the tests rely on). Closes `fd`.
struct Reply {
  std::string bytes;
  bool closed = false;
};
Reply ReadUntilClosed(int fd, int guard_seconds = 30) {
  Reply out;
  timeval timeout{guard_seconds, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  char buffer[4096];
  while (true) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n > 0) {
      out.bytes.append(buffer, static_cast<size_t>(n));
      continue;
    }
    out.closed = n == 0 || errno == ECONNRESET;
    break;
  }
  ::close(fd);
  return out;
}

// The problem's "detail" of an answer (after its head).
std::string Detail(const std::string& reply) {
  const size_t body = reply.find("\r\n\r\n");
  if (body == std::string::npos) return "";
  const json problem = json::parse(reply.substr(body + 4), nullptr, false);
  return problem.is_object() ? problem.value("detail", "") : "";
}

// Resident and peak memory of a process, in KiB (from /proc/PID/status).
int64_t StatusKib(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoll(line.substr(field.size() + 1));
  }
  return -1;
}

// Raises this process's open-file limit to `want` (within the hard limit); false if it cannot.
bool RaiseFileLimit(rlim_t want) {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return false;
  if (limit.rlim_cur >= want) return true;
  if (limit.rlim_max < want) return false;
  limit.rlim_cur = want;
  return setrlimit(RLIMIT_NOFILE, &limit) == 0;
}

class ServiceFrontTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    auto library = Library::Open(library_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    for (const char* role : {"reader", "author"}) {
      auto token = NewToken();
      ASSERT_TRUE(token.ok());
      ASSERT_TRUE((*library)->AddToken(std::string("test-") + role, role, HashToken(*token)).ok());
      tokens_[role] = *token;
    }
    BvhReader reader;
    auto motion = reader.Parse(MarkedBvh(30, 1.0), "walk.bvh");
    ASSERT_TRUE(motion.ok());
    auto skeleton = (*library)->PutSkeleton(motion->skeleton);
    ASSERT_TRUE(skeleton.ok());
    motion->clip.skeleton_id = *skeleton;
    motion->clip.name = "walk";
    ASSERT_TRUE((*library)->PutClip(motion->clip).ok());
  }

  void Start(std::vector<std::string> args) {
    args.emplace_back("--access-log");
    args.emplace_back("off");
    std::string error;
    ASSERT_TRUE(server_.Start(library_, args, &error)) << error;
  }

  httplib::Headers As(const std::string& role) const {
    return {{"Authorization", "Bearer " + tokens_.at(role)}};
  }

  // A health and a search request from 127.0.0.1 on fresh connections: both answered 200.
  void ExpectOthersAnswered() {
    auto client = server_.Client();
    client->set_read_timeout(20, 0);
    auto health = client->Get("/v1/health");
    ASSERT_TRUE(health) << "health unanswered: " << httplib::to_string(health.error());
    EXPECT_EQ(health->status, 200);
    auto search = client->Post("/v1/search", As("reader"), R"({"limit": 5})", "application/json");
    ASSERT_TRUE(search) << "search unanswered: " << httplib::to_string(search.error());
    EXPECT_EQ(search->status, 200) << search->body;
  }

  int InFlight() {
    auto client = server_.Client();
    auto stats = client->Get("/v1/stats", As("reader"));
    if (!stats || stats->status != 200) return -1;
    return json::parse(stats->body)["requests"]["in_flight"].get<int>();
  }

  std::string PostHead(const std::string& target, const std::string& role, const std::string& type,
                       const std::string& framing) {
    return "POST " + target + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + tokens_[role] +
           "\r\nContent-Type: " + type + "\r\n" + framing + "\r\n";
  }

  TempDir temp_;
  std::string library_;
  std::map<std::string, std::string> tokens_;
  ServerProcess server_;
};

TEST_F(ServiceFrontTest, AThousandDrippingClientsFromOneAddressLeaveOthersAnswered) {
  constexpr int kSlow = 1000;
  if (!RaiseFileLimit(kSlow + 200)) {
    GTEST_SKIP() << "the open-file hard limit is below " << kSlow + 200
                 << "; this test needs a descriptor per slow connection";
  }
  Start({"--threads", "4", "--max-connections-per-client", "5000", "--header-timeout", "120",
         "--body-timeout", "120", "--io-timeout", "60"});
  // Each slow client sends part of its head (half of them a whole head and part of a body,
  // with a valid token), then drips a byte at a time.
  std::vector<int> slow;
  const std::string body_head =
      PostHead("/v1/clips?name=slow", "author", "application/x-bvh", "Content-Length: 100000\r\n");
  for (int i = 0; i < kSlow; ++i) {
    const int fd = ConnectFromLoopback(server_.port(), "127.0.0.2");
    ASSERT_GE(fd, 0) << "connection " << i << ": " << std::strerror(errno);
    slow.push_back(fd);
    const std::string start =
        i % 2 == 0 ? "GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Slow: " : body_head + "HIER";
    ASSERT_TRUE(SendAll(fd, start));
  }
  std::atomic<bool> done{false};
  std::thread drip([&] {
    while (!done) {
      for (int fd : slow) {
        if (done) break;
        SendAll(fd, "a");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  // Every slow request has begun and none was answered: all are held open at once.
  int in_flight = -1;
  for (int i = 0; i < 500 && in_flight < kSlow; ++i) {
    in_flight = InFlight();
    if (in_flight < kSlow) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GE(in_flight, kSlow);
  for (int round = 0; round < 5; ++round) ExpectOthersAnswered();
  done = true;
  drip.join();
  for (int fd : slow) {
    pollfd p{fd, POLLIN, 0};
    EXPECT_EQ(::poll(&p, 1, 0), 0) << "a slow client was answered or closed";
    ::close(fd);
  }
}

TEST_F(ServiceFrontTest, MoreSlowBodiesThanWorkersLeaveOthersAnswered) {
  Start({"--threads", "2", "--body-timeout", "120", "--io-timeout", "60"});
  std::vector<int> slow;
  for (int i = 0; i < 20; ++i) {
    const int fd = ConnectFromLoopback(server_.port(), "127.0.0.4");
    ASSERT_GE(fd, 0);
    slow.push_back(fd);
    ASSERT_TRUE(SendAll(fd, PostHead("/v1/clips?name=slow" + std::to_string(i), "author",
                                     "application/x-bvh", "Content-Length: 5000\r\n") +
                                "HIERARCHY\n"));
  }
  ExpectOthersAnswered();
  for (int fd : slow) ::close(fd);
}

TEST_F(ServiceFrontTest, HeadersDrippingPastTheHeaderDeadlineGetA408AndAClose) {
  Start({"--header-timeout", "1", "--io-timeout", "30", "--keep-alive", "60"});
  const int fd = ConnectFromLoopback(server_.port());
  ASSERT_GE(fd, 0);
  const std::string head =
      "GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Drip: " + std::string(400, 'd') + "\r\n\r\n";
  size_t sent = 0;
  bool answered = false;
  while (sent < head.size() && !answered) {
    if (!SendAll(fd, head.substr(sent, 1))) break;
    ++sent;
    pollfd p{fd, POLLIN, 0};
    answered = ::poll(&p, 1, 20) > 0;  // the gap between bytes, cut short by an answer
  }
  EXPECT_LT(sent, head.size()) << "the whole head went through";
  const Reply reply = ReadUntilClosed(fd);
  EXPECT_TRUE(reply.closed);
  EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 408", 0), 0u) << reply.bytes;
  EXPECT_NE(reply.bytes.find("application/problem+json"), std::string::npos);
  EXPECT_NE(Detail(reply.bytes).find("did not arrive within 1 s (--header-timeout)"),
            std::string::npos)
      << reply.bytes;
}

TEST_F(ServiceFrontTest, ConnectionsOverThePerAddressCapGetA503) {
  Start({"--max-connections-per-client", "3"});
  std::vector<int> held;
  for (int i = 0; i < 3; ++i) {
    held.push_back(ConnectFromLoopback(server_.port(), "127.0.0.3"));
    ASSERT_GE(held.back(), 0);
    ASSERT_TRUE(SendAll(held.back(), "GET /v1/health HTTP/1.1\r\n"));
  }
  // In flight: the three held requests (and the stats request asking).
  for (int i = 0; i < 500 && InFlight() < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int over = ConnectFromLoopback(server_.port(), "127.0.0.3");
  ASSERT_GE(over, 0);
  const Reply refused = ReadUntilClosed(over);
  EXPECT_TRUE(refused.closed);
  EXPECT_EQ(refused.bytes.rfind("HTTP/1.1 503", 0), 0u) << refused.bytes;
  EXPECT_NE(Detail(refused.bytes).find("--max-connections-per-client"), std::string::npos)
      << refused.bytes;
  // Another address is not affected, and the held connections still work.
  ExpectOthersAnswered();
  ASSERT_TRUE(SendAll(held[0], "Host: x\r\nConnection: close\r\n\r\n"));
  const Reply answered = ReadUntilClosed(held[0]);
  EXPECT_EQ(answered.bytes.rfind("HTTP/1.1 200", 0), 0u) << answered.bytes;
  for (size_t i = 1; i < held.size(); ++i) ::close(held[i]);
}

TEST_F(ServiceFrontTest, FramingErrorsAreAnsweredAtOnce) {
  // Long deadlines: an answer within the guard below came from the framing, not a timeout.
  Start({"--header-timeout", "300", "--io-timeout", "300", "--body-timeout", "300"});
  struct Case {
    std::string what, bytes;
    int status;
    std::string detail;
  };
  const std::vector<Case> cases = {
      {"Content-Length -1",
       PostHead("/v1/search", "reader", "application/json", "Content-Length: -1\r\n"), 400,
       "Content-Length '-1' is not a non-negative integer"},
      {"9 KB header",
       "GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(9000, 'b') + "\r\n\r\n", 431,
       "header fields are larger than 8192 bytes"},
      {"9 KB header, not yet ended",
       "GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(9000, 'b'), 431, ""},
      {"both framings",
       PostHead("/v1/search", "reader", "application/json",
                "Content-Length: 2\r\nTransfer-Encoding: chunked\r\n"),
       400, "both Content-Length and Transfer-Encoding"},
      {"unsupported transfer coding",
       PostHead("/v1/search", "reader", "application/json", "Transfer-Encoding: gzip\r\n"), 400,
       "chunked"},
      {"JSON body over the route's limit",
       PostHead("/v1/search", "reader", "application/json", "Content-Length: 2000000\r\n"), 413,
       "this route takes 1048576 at most"},
      {"bare LF", "GET /v1/health HTTP/1.1\nHost: x\r\n\r\n", 400, "LF without CR"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const int fd = ConnectFromLoopback(server_.port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(SendAll(fd, c.bytes));
    const Reply reply = ReadUntilClosed(fd, 20);
    EXPECT_TRUE(reply.closed) << "no answer within 20 s";
    EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 " + std::to_string(c.status), 0), 0u) << reply.bytes;
    EXPECT_NE(reply.bytes.find("Connection: close"), std::string::npos) << reply.bytes;
    EXPECT_NE(Detail(reply.bytes).find(c.detail), std::string::npos) << reply.bytes;
  }
  auto client = server_.Client();
  auto stats = client->Get("/v1/stats", As("reader"));
  ASSERT_TRUE(stats);
  EXPECT_EQ(json::parse(stats->body)["requests"]["by_route"]["unmatched"]["431"], 2) << stats->body;
}

// Sends a chunked body of up to `total` bytes in 1 MiB chunks, stopping once the server
// answers or stops reading; returns the reply and counts the bytes sent.
Reply SendChunked(int fd, const std::string& head, size_t total, size_t& sent) {
  sent = 0;
  if (!SendAll(fd, head)) return {};
  const std::string data(1u << 20, 'x');
  char size_line[32];
  std::snprintf(size_line, sizeof size_line, "%zx\r\n", data.size());
  const std::string chunk = size_line + data + "\r\n";
  while (sent < total) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0) break;  // answered
    if (!SendAll(fd, chunk)) break;
    sent += data.size();
  }
  return ReadUntilClosed(fd);
}

TEST_F(ServiceFrontTest, AHugeChunkedBodyIsRefusedAtTheLimitAndItsMemoryGivenBack) {
  Start({"--threads", "2"});
  const pid_t pid = server_.pid();
  const int64_t rss_before = StatusKib(pid, "VmRSS");
  ASSERT_GT(rss_before, 0);
  constexpr size_t kTotal = 200u << 20;
  {
    SCOPED_TRACE("an upload (64 MiB limit)");
    const int fd = ConnectFromLoopback(server_.port());
    size_t sent = 0;
    const Reply reply = SendChunked(fd,
                                    PostHead("/v1/clips?name=huge", "author", "application/x-bvh",
                                             "Transfer-Encoding: chunked\r\n"),
                                    kTotal, sent);
    EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 413", 0), 0u) << reply.bytes.substr(0, 200);
    EXPECT_NE(Detail(reply.bytes).find("larger than 67108864 bytes"), std::string::npos);
    // The server stopped reading at the limit (what it had not read filled the socket buffers).
    EXPECT_LT(sent, size_t{100} << 20);
  }
  {
    SCOPED_TRACE("a JSON request (1 MiB limit)");
    const int fd = ConnectFromLoopback(server_.port());
    size_t sent = 0;
    const Reply reply = SendChunked(
        fd, PostHead("/v1/search", "reader", "application/json", "Transfer-Encoding: chunked\r\n"),
        kTotal, sent);
    EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 413", 0), 0u) << reply.bytes.substr(0, 200);
    EXPECT_NE(Detail(reply.bytes).find("larger than 1048576 bytes"), std::string::npos);
    EXPECT_LT(sent, size_t{40} << 20);
  }
  ExpectOthersAnswered();
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the memory bounds need glibc's allocator (AddressSanitizer keeps freed memory "
                  "in its quarantine)";
#endif
  const int64_t rss_after = StatusKib(pid, "VmRSS");
  const int64_t peak = StatusKib(pid, "VmHWM");
  // The buffered 64 MiB went back to the system; the peak stayed well under the 200 MB sent.
  EXPECT_LT(rss_after - rss_before, 32 * 1024) << "VmRSS " << rss_before << " -> " << rss_after;
  EXPECT_LT(peak - rss_before, 150 * 1024) << "VmHWM " << peak;
}

TEST_F(ServiceFrontTest, IdleKeepAliveConnectionsAreClosedAfterTheirAnswer) {
  Start({"--keep-alive", "1"});
  const int fd = ConnectFromLoopback(server_.port());
  ASSERT_TRUE(SendAll(fd, "GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n"));
  const Reply reply = ReadUntilClosed(fd, 20);
  EXPECT_TRUE(reply.closed) << "the idle connection was kept 20 s";
  EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 200", 0), 0u) << reply.bytes;
  EXPECT_NE(reply.bytes.find("Keep-Alive: timeout=1"), std::string::npos) << reply.bytes;
}

TEST_F(ServiceFrontTest, PipelinedRequestsAreAnsweredInOrder) {
  Start({});
  const int fd = ConnectFromLoopback(server_.port());
  const std::string search = R"({"limit": 1})";
  ASSERT_TRUE(SendAll(fd,
                      "GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n"
                      "GET /v1/clips/nope HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                          tokens_["reader"] + "\r\n\r\n" +
                          PostHead("/v1/search", "reader", "application/json",
                                   "Content-Length: " + std::to_string(search.size()) + "\r\n") +
                          search +
                          "GET /v1/clips/walk HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
                          "Authorization: Bearer " +
                          tokens_["reader"] + "\r\n\r\n"));
  const Reply reply = ReadUntilClosed(fd);
  EXPECT_TRUE(reply.closed);
  std::vector<std::string> statuses;
  for (size_t at = reply.bytes.find("HTTP/1.1 "); at != std::string::npos;
       at = reply.bytes.find("HTTP/1.1 ", at + 1)) {
    statuses.push_back(reply.bytes.substr(at + 9, 3));
  }
  EXPECT_EQ(statuses, (std::vector<std::string>{"200", "404", "200", "200"})) << reply.bytes;
  EXPECT_NE(reply.bytes.find("\"name\":\"walk\""), std::string::npos);
}

TEST_F(ServiceFrontTest, ExpectContinueIsAnsweredBeforeTheBodyIsSent) {
  Start({});
  const int fd = ConnectFromLoopback(server_.port());
  const std::string search = R"({"limit": 1})";
  ASSERT_TRUE(SendAll(fd, PostHead("/v1/search", "reader", "application/json",
                                   "Content-Length: " + std::to_string(search.size()) +
                                       "\r\nExpect: 100-continue\r\nConnection: close\r\n")));
  std::string interim;
  timeval timeout{20, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  char buffer[256];
  while (interim.find("\r\n\r\n") == std::string::npos) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    ASSERT_GT(n, 0) << "no 100 Continue";
    interim.append(buffer, static_cast<size_t>(n));
  }
  EXPECT_EQ(interim, "HTTP/1.1 100 Continue\r\n\r\n");
  ASSERT_TRUE(SendAll(fd, search));
  const Reply reply = ReadUntilClosed(fd);
  EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 200", 0), 0u) << reply.bytes;
  // Only one interim answer: httplib never saw the Expect header.
  EXPECT_EQ(reply.bytes.find("100 Continue"), std::string::npos) << reply.bytes;
}

TEST_F(ServiceFrontTest, ShutdownAnswersRequestsStillArrivingWithA503AndExitsCleanly) {
  // Stalled requests would be kept for minutes; SIGTERM gives them half the 4 s grace.
  Start({"--shutdown-grace", "4", "--header-timeout", "300", "--body-timeout", "300",
         "--io-timeout", "300"});
  const int head = ConnectFromLoopback(server_.port());
  ASSERT_TRUE(SendAll(head, "GET /v1/health HTTP/1.1\r\nX-Half: "));
  const int body = ConnectFromLoopback(server_.port());
  ASSERT_TRUE(SendAll(body, PostHead("/v1/clips?name=late", "author", "application/x-bvh",
                                     "Content-Length: 5000\r\n") +
                                "HIER"));
  for (int i = 0; i < 500 && InFlight() < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(server_.pid(), SIGTERM), 0);
  for (int fd : {head, body}) {
    const Reply reply = ReadUntilClosed(fd, 20);
    EXPECT_TRUE(reply.closed);
    EXPECT_EQ(reply.bytes.rfind("HTTP/1.1 503", 0), 0u) << reply.bytes;
    EXPECT_NE(Detail(reply.bytes).find("shutting down"), std::string::npos) << reply.bytes;
  }
  EXPECT_EQ(server_.Stop(SIGTERM, 20), 0) << server_.Stderr();
  EXPECT_EQ(server_.Stderr().find("exiting without them"), std::string::npos) << server_.Stderr();
}

}  // namespace
}  // namespace motionkb
