#include "tests/support/service_support.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "api/service/auth.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace {
// A server that closes a connection while a test still writes to it must fail that request,
// not kill the test binary with SIGPIPE.
[[maybe_unused]] const bool kIgnoreSigpipe = (::signal(SIGPIPE, SIG_IGN), true);
}  // namespace

namespace motionkb::testing {

Result<std::map<std::string, std::string>> AddRoleTokens(Library& library) {
  std::map<std::string, std::string> tokens;
  for (const char* role : {"reader", "author", "admin"}) {
    auto token = NewToken();
    if (!token.ok()) return token.status();
    auto added = library.AddToken(std::string("test-") + role, role, HashToken(*token));
    if (!added.ok()) return added.status();
    tokens[role] = *token;
  }
  return tokens;
}

Status StoreSyntheticWalks(Library& library) {
  GaitSpec spec;
  auto skeleton_id = library.PutSkeleton(SyntheticHumanoid(spec));
  if (!skeleton_id.ok()) return skeleton_id.status();
  int n = 0;
  for (double speed : {0.8, 1.1, 1.4, 1.7}) {
    for (double turn : {-0.35, 0.0, 0.35}) {
      spec.speed = speed;
      spec.cadence = 80.0 + 30.0 * speed;
      spec.turn_rate = turn;
      SyntheticGait gait = MakeGait(spec);
      gait.clip.name = "synthetic-walk-" + std::to_string(n++);
      gait.clip.group = "locomotion/walk";
      gait.clip.tags["style"] = "test";
      gait.clip.skeleton_id = *skeleton_id;
      if (auto stored = library.PutClip(gait.clip); !stored.ok()) return stored.status();
    }
  }
  return Status::Ok();
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Stop(SIGKILL, 10.0);
  if (!stderr_path_.empty()) ::unlink(stderr_path_.c_str());
}

bool ServerProcess::Start(const std::string& library, const std::vector<std::string>& args,
                          std::string* error) {
  int out[2];
  if (::pipe(out) != 0) {
    *error = "pipe failed";
    return false;
  }
  char path[] = "/tmp/motionkb-serve-stderr-XXXXXX";
  const int err_fd = ::mkstemp(path);
  stderr_path_ = path;
  std::vector<std::string> argv_text = {MotionkbBinary(), "serve",     "--library", library,
                                        "--bind",         "127.0.0.1", "--port",    "0"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    ::close(err_fd);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(out[1]);
  ::close(err_fd);
  // The first line of standard output: "listening on http://127.0.0.1:PORT".
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (line.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    pollfd p{out[0], POLLIN, 0};
    if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    char buffer[256];
    const ssize_t n = ::read(out[0], buffer, sizeof buffer);
    if (n <= 0) break;
    line.append(buffer, static_cast<size_t>(n));
  }
  ::close(out[0]);
  const size_t colon = line.rfind(':');
  if (line.rfind("listening on http://127.0.0.1:", 0) != 0 || colon == std::string::npos) {
    *error = "the server did not start: stdout '" + line + "', stderr '" + Stderr() + "'";
    Stop(SIGKILL);
    return false;
  }
  port_ = std::atoi(line.c_str() + colon + 1);
  // Ready when /v1/health answers (the socket is bound before the line is printed, so this
  // normally succeeds at once).
  auto client = Client();
  for (int attempt = 0; attempt < 200; ++attempt) {
    auto res = client->Get("/v1/health");
    if (res && res->status == 200) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  *error = "the server never answered /v1/health: " + Stderr();
  Stop(SIGKILL);
  return false;
}

std::unique_ptr<httplib::Client> ServerProcess::Client() const {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port_);
  client->set_connection_timeout(5, 0);
  client->set_read_timeout(30, 0);
  client->set_write_timeout(30, 0);
  client->set_keep_alive(true);
  return client;
}

int ServerProcess::Stop(int signal, double timeout_seconds) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, signal);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid_, &status, WNOHANG);
    if (done == pid_) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ServerProcess::Stderr() const {
  std::ifstream in(stderr_path_, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string MarkedBvh(int frames, double marker) {
  return ThreeJointBvh(frames, [marker](int f) {
    std::ostringstream line;
    line << marker * 100 << " 90 " << f << " 0 0 0 " << marker << " 0 0 0 0 0";
    return line.str();
  });
}

RawExchange SendRaw(int port, const std::string& bytes) {
  RawExchange out;
  out.fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(out.fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  EXPECT_EQ(::send(out.fd, bytes.data(), bytes.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(bytes.size()));
  return out;
}

void ReadUntilClosed(RawExchange& exchange, int guard_seconds) {
  timeval timeout{guard_seconds, 0};
  setsockopt(exchange.fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  char buffer[4096];
  while (true) {
    const ssize_t n = ::recv(exchange.fd, buffer, sizeof buffer, 0);
    if (n > 0) {
      exchange.reply.append(buffer, static_cast<size_t>(n));
      continue;
    }
    exchange.closed = n == 0 || errno == ECONNRESET;
    break;
  }
  ::close(exchange.fd);
}

}  // namespace motionkb::testing
