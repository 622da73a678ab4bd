#pragma once
// Helpers for the service's integration tests: a real `motionkb serve` process on a free
// loopback port, a client for it, and small BVH files.

#include <httplib.h>
#include <sys/types.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/status.h"
#include "db/library.h"

namespace motionkb::testing {

// A `motionkb serve` child process. Start() waits until it prints its port and answers
// /v1/health; the destructor kills it if it still runs.
class ServerProcess {
 public:
  ServerProcess() = default;
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // `args` follow `motionkb serve --port 0 --bind 127.0.0.1`. False (with a message in
  // `error`) when it did not come up.
  bool Start(const std::string& library, const std::vector<std::string>& args, std::string* error);
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  // A client with short timeouts, keep-alive on.
  std::unique_ptr<httplib::Client> Client() const;
  // Sends `signal` and waits for the exit; returns the exit code (-1 if killed by a signal or
  // still running after `timeout_seconds`, in which case it is killed).
  int Stop(int signal, double timeout_seconds = 20.0);
  // What the server wrote on standard error so far.
  std::string Stderr() const;
  const std::string& stderr_path() const { return stderr_path_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string stderr_path_;
};

// Stores a reader, an author and an admin token ("test-ROLE") in `library`; each role's token.
Result<std::map<std::string, std::string>> AddRoleTokens(Library& library);

// Twelve synthetic walks (tests/synthetic_gait.h) of known speed and turn rate in
// locomotion/walk, tagged style=test, analysed as they are stored: synthetic-walk-N is the
// speed {0.8, 1.1, 1.4, 1.7}[N / 3] m/s at the turn rate {-0.35, 0, 0.35}[N % 3] rad/s.
Status StoreSyntheticWalks(Library& library);

// A three-joint BVH clip: the root at x = `marker` metres (in centimetres in the file) and
// y = 0.9 m on every frame, z advancing 1 cm per frame; the spine rotates by `marker` degrees
// about Z.
std::string MarkedBvh(int frames, double marker);

// Bytes a client sends on a connection of its own, and what the server answers until it closes
// the connection. `closed` is false when it stayed silent for `guard_seconds` instead (a
// generous bound: the server's own timeouts are what the tests rely on).
struct RawExchange {
  int fd = -1;
  std::string reply;
  bool closed = false;
};
// Connects to 127.0.0.1:`port` and sends `bytes` (any bytes: no client library in between).
RawExchange SendRaw(int port, const std::string& bytes);
// Reads what the server answers until it closes, then closes the socket.
void ReadUntilClosed(RawExchange& exchange, int guard_seconds = 30);

}  // namespace motionkb::testing
