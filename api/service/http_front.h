#pragma once
// The service's event-driven front: one thread owns the listening socket and every client
// connection (non-blocking, epoll), buffers each request until it is whole (its framing is
// api/service/http_framing.h), and only then hands it to a pool of worker threads; it writes the
// answers back. A client that sends slowly, or not at all, costs a buffer and a file
// descriptor, never a worker: cpp-httplib's own server gives each connection a worker thread
// for as long as it is open, so as many dripping clients as workers stopped all service.
//
// Deadlines (each a 408 and a closed connection): the whole head within header_timeout of its
// first byte, the body within body_timeout of the head, and no gap of io_timeout between bytes;
// an idle keep-alive connection is closed after keep_alive_timeout; an answer that cannot be
// written with io_timeout of progress is dropped. Caps: max_connections in all and
// max_connections_per_client from one address (over either: a 503 and close).

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "api/service/http_framing.h"
#include "base/status.h"

namespace motionkb {

struct FrontOptions {
  std::string bind = "127.0.0.1";
  int port = 0;     // 0 picks a free one
  int threads = 8;  // workers
  FramingLimits framing;
  std::chrono::milliseconds header_timeout{10'000};
  std::chrono::milliseconds body_timeout{60'000};
  std::chrono::milliseconds io_timeout{5'000};
  std::chrono::milliseconds keep_alive_timeout{5'000};
  int keep_alive_max_requests = 10'000;
  int max_connections = 10'000;         // capped to what RLIMIT_NOFILE allows
  int max_connections_per_client = 64;  // per remote IP address
  // After Stop(), requests still arriving get this long before a 503, and the connections
  // left (answers being written, lingering closes) half as long again; then Run() returns as
  // soon as the workers are done.
  std::chrono::milliseconds shutdown_wait{5'000};
};

// One whole request, as the client sent it (less an "Expect: 100-continue" line, which the front
// answered).
struct FrontRequest {
  std::string bytes;
  std::string remote_ip, local_ip;
  int remote_port = 0, local_port = 0;
  bool last = false;  // the connection closes after this answer (keep-alive count, shutdown)
};

struct FrontAnswer {
  std::string bytes;   // the whole HTTP response
  bool close = false;  // close the connection once it is written
};

class HttpFront {
 public:
  struct Hooks {
    // The most body bytes a request for `method` and `target` may have (loop thread).
    std::function<uint64_t(std::string_view method, std::string_view target)> body_limit;
    // Answers a request (worker threads, several at once). An exception is answered 500.
    std::function<FrontAnswer(const FrontRequest&)> handle;
    // The whole response for a request the front refuses itself (loop thread): `status` is
    // 400, 408, 413, 414, 417, 431, 503 or 505. The connection is closed after it.
    std::function<std::string(int status, const std::string& detail, const std::string& peer)>
        refuse;
    // +1 when a request's first byte arrives, -1 once it is answered or dropped (optional).
    std::function<void(int delta)> in_flight;
  };

  // Binds and listens (raising the soft RLIMIT_NOFILE to the hard one); serves from Run().
  static Result<std::unique_ptr<HttpFront>> Bind(const FrontOptions& options, Hooks hooks);
  ~HttpFront();
  HttpFront(const HttpFront&) = delete;
  HttpFront& operator=(const HttpFront&) = delete;

  int port() const;
  int listen_fd() const;
  // Serves until Stop(); then stops accepting, closes idle connections, finishes the requests
  // on workers and those that have begun arriving (within their deadlines and
  // shutdown_wait), and returns.
  Status Run();
  // Thread-safe.
  void Stop();

  class Loop;

 private:
  explicit HttpFront(std::unique_ptr<Loop> loop);
  std::unique_ptr<Loop> loop_;
};

}  // namespace motionkb
