#pragma once
// The motionkb HTTP/JSON service (`motionkb serve`): the routes under /v1 described in
// docs/api.md and api/service/openapi.json, bearer-token roles, limits, an access log and counters.
//
// Concurrency: every worker thread reads through a read-only SQLite connection of its own
// (WAL mode lets readers run beside the writer), and each request reads inside one read
// transaction, so metadata and frames always come from the same commit. Writes go through one
// writer connection, one request at a time.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "base/work_limits.h"

namespace motionkb {

// Limits with safe defaults; every one is configurable on the command line.
struct ServiceLimits {
  size_t max_upload_bytes = 64u << 20;  // a motion file or an import request
  size_t max_json_bytes = 1u << 20;     // a JSON request (queries, limits, groups)
  WorkLimits work;  // frames, fps, joints, keys of what one request may make (base/work_limits.h)
  int default_page_size = 50;  // GET /v1/clips without ?limit=
  int max_page_size = 1000;
  int max_json_frames = 20'000;  // frames in one ?format=json response (f32 has no limit)
  std::chrono::seconds header_timeout{10};  // a request's line and headers must arrive within this
  std::chrono::seconds body_timeout{60};    // the whole request body must arrive within this
  std::chrono::seconds io_timeout{5};       // the longest gap between bytes read or written
  size_t max_header_bytes = 8u << 10;       // a request's header fields (431 over it)
  std::chrono::seconds keep_alive_timeout{5};  // an idle connection is closed after this
  int keep_alive_max_requests = 10'000;        // requests on one connection before it closes
  std::chrono::seconds writer_wait{30};        // a write waits this long for the writer (503)
  std::chrono::seconds shutdown_grace{10};     // in-flight requests get this long on SIGTERM
  int max_connections = 10'000;  // open connections in all (503 over it; RLIMIT_NOFILE caps it)
  int max_connections_per_client = 64;  // open connections from one IP address (503 over it)
};

struct ServiceOptions {
  std::string library;             // the library file; must exist
  std::string bind = "127.0.0.1";  // address to listen on
  int port = 8080;                 // 0 picks a free port
  int threads = 0;                 // worker threads; 0: max(8, 4 per core)
  std::string tokens_file;         // "" keeps tokens in the library
  bool open_reads = false;         // reads need no token
  std::string access_log = "-";    // "-" standard error, "off", or a file to append to
  ServiceLimits limits;
};

// One route: method and path template ("{id}" is one segment, "{path}" of a group may span
// several). The OpenAPI document must list exactly these.
struct RouteInfo {
  std::string method;
  std::string path;
  std::string role;  // "none", "reader", "author" or "admin"
};

class Service {
 public:
  // Opens the library (migrating it), binds the socket; does not serve yet.
  static Result<std::unique_ptr<Service>> Create(const ServiceOptions& options);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  int port() const;
  // Serves until Stop(); then waits for in-flight requests and checkpoints the WAL.
  Status Run();
  // Stops accepting; thread-safe and callable from a signal-handling thread.
  void Stop();

  // Every route this build serves.
  static std::vector<RouteInfo> Routes();

  class Impl;

 private:
  explicit Service(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// `motionkb serve`: runs a Service until SIGINT or SIGTERM, printing "listening on URL" to
// standard output once ready. Returns the process exit code.
int RunServe(const ServiceOptions& options);

// The OpenAPI 3 document served at /v1/openapi.json (api/service/openapi.json, embedded at build
// time).
std::string_view OpenApiDocument();

}  // namespace motionkb
