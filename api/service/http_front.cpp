#include "api/service/http_front.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <malloc.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

namespace motionkb {
namespace {

using Clock = std::chrono::steady_clock;

constexpr uint64_t kListenId = 0;
constexpr uint64_t kWakeId = 1;
constexpr size_t kReadChunk = 64u << 10;
// Reads per readiness event: one client streaming a large body cannot starve the others.
constexpr int kReadsPerEvent = 4;
// A buffer this large is handed back to the system when it is freed (glibc keeps freed heap
// memory otherwise; RunServe raises the trim threshold for the sake of frame responses).
constexpr size_t kTrimBytes = 8u << 20;
// After a refusal or a last answer the socket's write side is shut and what the client still
// sends is read away for this long, so that closing does not reset the connection before the
// client has read the answer.
constexpr auto kLinger = std::chrono::seconds(2);

std::string Seconds(std::chrono::milliseconds ms) {
  if (ms.count() % 1000 == 0) return std::to_string(ms.count() / 1000) + " s";
  return std::to_string(static_cast<double>(ms.count()) / 1000.0) + " s";
}

void AddressText(const sockaddr_storage& address, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (address.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &in->sin_addr, text, sizeof text);
    port = ntohs(in->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &in6->sin6_addr, text, sizeof text);
    port = ntohs(in6->sin6_port);
  }
  ip = text;
}

}  // namespace

class HttpFront::Loop {
 public:
  Loop(const FrontOptions& options, Hooks hooks) : options_(options), hooks_(std::move(hooks)) {}
  ~Loop();
  Status Bind();
  Status Run();
  void Stop();
  int port() const { return port_; }
  int listen_fd() const { return listen_fd_; }

 private:
  enum class State {
    kRead,   // reading a request (or idle between requests when `in` is empty)
    kWork,   // a worker has the request; not watched
    kWrite,  // writing an answer
    kDrain,  // the answer is out and the write side shut; reading away until EOF or kLinger
  };
  struct Conn {
    uint64_t id = 0;
    int fd = -1;
    std::string ip;
    int port = 0;
    std::string local_ip;
    int local_port = 0;
    State state = State::kRead;
    std::string in;  // received bytes not yet handed to a worker
    RequestFramer framer;
    bool limit_set = false;
    bool continue_sent = false;
    bool counted = false;  // its request counts as in flight
    std::string out;       // answer bytes not yet written
    size_t out_sent = 0;
    bool close_after_write = false;
    int served = 0;
    Clock::time_point request_start{}, head_done{}, last_read{}, last_write{}, idle_since{},
        drain_until{};
    uint32_t events = 0;  // what epoll watches for it
    bool watched = false;
  };
  struct Completion {
    uint64_t id;
    FrontAnswer answer;
    bool last;
  };

  // --- worker pool
  void StartWorkers();
  void StopWorkers();
  void Enqueue(std::function<void()> job);

  void Accept();
  void Refuse(Conn& c, int status, const std::string& detail);
  void OnEvent(uint64_t id, uint32_t events);
  void ReadFrom(Conn& c);
  void Frame(Conn& c);
  void HandOver(Conn& c);
  void Flush(Conn& c);
  void AfterWrite(Conn& c);
  void StartRequest(Conn& c) const;
  void EndRequest(Conn& c) const;
  void Watch(Conn& c, uint32_t events) const;
  void Close(uint64_t id);
  void DrainCompletions();
  void Sweep(Clock::time_point now);
  void BeginShutdown();
  void ResetFramer(Conn& c) const {
    c.framer = RequestFramer(options_.framing);
    c.limit_set = false;
    c.continue_sent = false;
  }

  FrontOptions options_;
  Hooks hooks_;
  int listen_fd_ = -1, epoll_fd_ = -1, wake_fd_ = -1, spare_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  bool stopping_ = false;                                 // loop thread's view of stop_
  Clock::time_point stop_deadline_{}, close_deadline_{};  // see FrontOptions::shutdown_wait
  uint64_t next_id_ = 2;
  std::unordered_map<uint64_t, std::unique_ptr<Conn>> conns_;
  std::unordered_map<std::string, int> per_client_;
  int busy_ = 0;  // requests on workers

  std::mutex completions_mutex_;
  std::vector<Completion> completions_;

  std::mutex jobs_mutex_;
  std::condition_variable jobs_cv_;
  std::deque<std::function<void()>> jobs_;
  bool jobs_done_ = false;
  std::vector<std::thread> workers_;
};

HttpFront::Loop::~Loop() {
  StopWorkers();
  for (auto& [id, c] : conns_) ::close(c->fd);
  for (int fd : {listen_fd_, epoll_fd_, wake_fd_, spare_fd_}) {
    if (fd >= 0) ::close(fd);
  }
}

Status HttpFront::Loop::Bind() {
  // Every connection is a descriptor: let the process have as many as its hard limit allows.
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur < limit.rlim_max) {
    limit.rlim_cur = limit.rlim_max;
    setrlimit(RLIMIT_NOFILE, &limit);
  }
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    // Room for the library's files, the log and the listening socket.
    const auto room = static_cast<int64_t>(limit.rlim_cur) - 64;
    options_.max_connections =
        static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(options_.max_connections, room)));
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(options_.port);
  const int gai = getaddrinfo(options_.bind.c_str(), service.c_str(), &hints, &found);
  if (gai != 0) return Status::IoError("cannot bind " + options_.bind + ": " + gai_strerror(gai));
  std::string why = "no address";
  for (addrinfo* ai = found; ai != nullptr && listen_fd_ < 0; ai = ai->ai_next) {
    const int fd =
        ::socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, ai->ai_protocol);
    if (fd < 0) continue;
    const int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd, ai->ai_addr, ai->ai_addrlen) == 0 && ::listen(fd, SOMAXCONN) == 0) {
      listen_fd_ = fd;
    } else {
      why = std::strerror(errno);
      ::close(fd);
    }
  }
  freeaddrinfo(found);
  if (listen_fd_ < 0) {
    return Status::IoError("cannot bind " + options_.bind + ":" + service + " (" + why + ")");
  }
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
  std::string ip;
  AddressText(address, ip, port_);
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  spare_fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (epoll_fd_ < 0 || wake_fd_ < 0)
    return Status::IoError("epoll: " + std::string(strerror(errno)));
  epoll_event event{};
  event.events = EPOLLIN;
  event.data.u64 = kListenId;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &event);
  event.data.u64 = kWakeId;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &event);
  // Workers start now, in the thread that binds (RunServe blocks signals before that, and
  // threads inherit the mask).
  StartWorkers();
  return Status::Ok();
}

void HttpFront::Loop::StartWorkers() {
  for (int i = 0; i < std::max(1, options_.threads); ++i) {
    workers_.emplace_back([this] {
      while (true) {
        std::function<void()> job;
        {
          std::unique_lock<std::mutex> lock(jobs_mutex_);
          jobs_cv_.wait(lock, [this] { return jobs_done_ || !jobs_.empty(); });
          if (jobs_.empty()) return;
          job = std::move(jobs_.front());
          jobs_.pop_front();
        }
        job();
      }
    });
  }
}

void HttpFront::Loop::StopWorkers() {
  {
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    jobs_done_ = true;
  }
  jobs_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

void HttpFront::Loop::Enqueue(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    jobs_.push_back(std::move(job));
  }
  jobs_cv_.notify_one();
}

void HttpFront::Loop::Stop() {
  stop_ = true;
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

Status HttpFront::Loop::Run() {
  std::vector<epoll_event> events(256);
  auto last_sweep = Clock::now();
  while (true) {
    if (stop_ && !stopping_) BeginShutdown();
    if (stopping_ && conns_.empty() && busy_ == 0) break;
    const int n = epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), 100);
    if (n < 0 && errno != EINTR)
      return Status::IoError("epoll_wait: " + std::string(strerror(errno)));
    for (int i = 0; i < n; ++i) {
      const uint64_t id = events[i].data.u64;
      if (id == kListenId) {
        Accept();
      } else if (id == kWakeId) {
        uint64_t count;
        [[maybe_unused]] ssize_t r = ::read(wake_fd_, &count, sizeof count);
      } else {
        OnEvent(id, events[i].events);
      }
    }
    DrainCompletions();
    const auto now = Clock::now();
    if (now - last_sweep >= std::chrono::milliseconds(50)) {
      last_sweep = now;
      Sweep(now);
    }
  }
  StopWorkers();
  return Status::Ok();
}

void HttpFront::Loop::BeginShutdown() {
  stopping_ = true;
  stop_deadline_ = Clock::now() + options_.shutdown_wait;
  close_deadline_ = stop_deadline_ + options_.shutdown_wait / 2;
  if (listen_fd_ >= 0) {
    epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
    ::close(listen_fd_);
    listen_fd_ = -1;
  }
  // Idle connections go now; requests that have begun arriving are finished.
  std::vector<uint64_t> idle;
  for (auto& [id, c] : conns_) {
    if (c->state == State::kRead && c->in.empty() && c->out_sent >= c->out.size()) {
      idle.push_back(id);
    }
  }
  for (uint64_t id : idle) Close(id);
}

void HttpFront::Loop::Accept() {
  while (true) {
    sockaddr_storage address{};
    socklen_t length = sizeof address;
    const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length,
                           SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if ((errno == EMFILE || errno == ENFILE) && spare_fd_ >= 0) {
        // Out of descriptors: take the connection with the spare one and drop it at once
        // (otherwise it would wait in the backlog and wake this loop without end).
        ::close(spare_fd_);
        const int dropped = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (dropped >= 0) ::close(dropped);
        spare_fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
        continue;
      }
      return;  // EAGAIN: no more waiting
    }
    auto c = std::make_unique<Conn>();
    c->id = next_id_++;
    c->fd = fd;
    AddressText(address, c->ip, c->port);
    sockaddr_storage local{};
    socklen_t local_length = sizeof local;
    getsockname(fd, reinterpret_cast<sockaddr*>(&local), &local_length);
    AddressText(local, c->local_ip, c->local_port);
    const int yes = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    c->framer = RequestFramer(options_.framing);
    c->idle_since = c->last_write = Clock::now();
    int& from_client = per_client_[c->ip];
    ++from_client;
    Conn& conn = *c;
    conns_.emplace(c->id, std::move(c));
    if (static_cast<int>(conns_.size()) > options_.max_connections) {
      Refuse(conn, 503,
             "the service has " + std::to_string(options_.max_connections) +
                 " connections open, the most it takes (--max-connections); try again");
    } else if (from_client > options_.max_connections_per_client) {
      Refuse(conn, 503,
             "this address has " + std::to_string(options_.max_connections_per_client) +
                 " connections open, the most one client may (--max-connections-per-client)");
    } else {
      Watch(conn, EPOLLIN | EPOLLRDHUP);
    }
  }
}

void HttpFront::Loop::Watch(Conn& c, uint32_t events) const {
  if (c.watched && c.events == events) return;
  epoll_event event{};
  event.events = events;
  event.data.u64 = c.id;
  if (events == 0) {
    if (c.watched) epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c.fd, nullptr);
    c.watched = false;
  } else {
    epoll_ctl(epoll_fd_, c.watched ? EPOLL_CTL_MOD : EPOLL_CTL_ADD, c.fd, &event);
    c.watched = true;
  }
  c.events = events;
}

void HttpFront::Loop::Close(uint64_t id) {
  auto it = conns_.find(id);
  if (it == conns_.end()) return;
  Conn& c = *it->second;
  EndRequest(c);
  if (c.watched) epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c.fd, nullptr);
  ::close(c.fd);
  auto client = per_client_.find(c.ip);
  if (client != per_client_.end() && --client->second <= 0) per_client_.erase(client);
  const bool big = c.in.capacity() >= kTrimBytes || c.out.capacity() >= kTrimBytes;
  conns_.erase(it);
  if (big) malloc_trim(0);
}

void HttpFront::Loop::StartRequest(Conn& c) const {
  c.request_start = Clock::now();
  if (!c.counted && hooks_.in_flight) hooks_.in_flight(+1);
  c.counted = true;
}

void HttpFront::Loop::EndRequest(Conn& c) const {
  if (c.counted && hooks_.in_flight) hooks_.in_flight(-1);
  c.counted = false;
}

void HttpFront::Loop::Refuse(Conn& c, int status, const std::string& detail) {
  EndRequest(c);
  const bool big = c.in.capacity() >= kTrimBytes;
  std::string().swap(c.in);  // nothing more of this connection is read as a request
  if (big) malloc_trim(0);
  std::string response;
  try {
    response = hooks_.refuse(status, detail, c.ip);
  } catch (...) {
    response = "HTTP/1.1 " + std::to_string(status) + " Error\r\nContent-Length: 0\r\n\r\n";
  }
  c.out = std::move(response);
  c.out_sent = 0;
  c.close_after_write = true;
  c.state = State::kWrite;
  c.last_write = Clock::now();
  Flush(c);
}

void HttpFront::Loop::OnEvent(uint64_t id, uint32_t events) {
  auto it = conns_.find(id);
  if (it == conns_.end()) return;
  Conn& c = *it->second;
  if ((events & EPOLLERR) != 0) {
    Close(id);
    return;
  }
  if ((events & EPOLLOUT) != 0 && c.out_sent < c.out.size()) {
    Flush(c);
    if (conns_.find(id) == conns_.end()) return;
  }
  if ((events & (EPOLLIN | EPOLLRDHUP | EPOLLHUP)) != 0) {
    if (c.state == State::kRead || c.state == State::kDrain) ReadFrom(c);
  }
}

void HttpFront::Loop::ReadFrom(Conn& c) {
  const uint64_t id = c.id;
  char buffer[kReadChunk];
  for (int i = 0; i < kReadsPerEvent; ++i) {
    const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, 0);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      Close(id);  // the client hung up (a partial request has no one to answer)
      return;
    }
    if (n < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (c.state == State::kDrain) continue;  // read away
    const auto now = Clock::now();
    if (c.in.empty()) StartRequest(c);
    c.last_read = now;
    c.in.append(buffer, static_cast<size_t>(n));
    Frame(c);
    if (conns_.find(id) == conns_.end() || c.state != State::kRead) return;
  }
}

void HttpFront::Loop::Frame(Conn& c) {
  const FramingResult* r = &c.framer.Advance(c.in);
  if (r->head_complete && !c.limit_set) {
    c.limit_set = true;
    c.head_done = Clock::now();
    if (r->state == FramingResult::State::kIncomplete ||
        r->state == FramingResult::State::kComplete) {
      // The route's own limit (a JSON route takes far less than an upload): re-framed from
      // the body's start with it.
      const uint64_t limit = hooks_.body_limit ? hooks_.body_limit(r->method, r->target)
                                               : options_.framing.max_body_bytes;
      FramingLimits limits = options_.framing;
      limits.max_body_bytes = std::min(limit, options_.framing.max_body_bytes);
      c.framer = RequestFramer(limits);
      r = &c.framer.Advance(c.in);
    }
  }
  switch (r->state) {
    case FramingResult::State::kError:
      Refuse(c, r->status, r->error);
      return;
    case FramingResult::State::kComplete:
      HandOver(c);
      return;
    case FramingResult::State::kIncomplete:
      if (r->head_complete && r->expect_continue && !c.continue_sent) {
        c.continue_sent = true;
        c.out.append("HTTP/1.1 100 Continue\r\n\r\n");
        c.last_write = Clock::now();
        Flush(c);
      }
      return;
  }
}

void HttpFront::Loop::HandOver(Conn& c) {
  const FramingResult& r = c.framer.result();
  FrontRequest request;
  if (r.request_bytes == c.in.size()) {
    request.bytes = std::move(c.in);
    c.in.clear();
  } else {
    request.bytes = c.in.substr(0, r.request_bytes);
    c.in.erase(0, r.request_bytes);  // the next, pipelined request's first bytes
  }
  if (r.expect_end > r.expect_begin) {
    request.bytes.erase(r.expect_begin, r.expect_end - r.expect_begin);
  }
  request.remote_ip = c.ip;
  request.remote_port = c.port;
  request.local_ip = c.local_ip;
  request.local_port = c.local_port;
  ++c.served;
  request.last = stopping_ || c.served >= options_.keep_alive_max_requests;
  ResetFramer(c);
  c.state = State::kWork;
  Watch(c, 0);
  ++busy_;
  const uint64_t id = c.id;
  Enqueue([this, id, request = std::move(request)]() {
    Completion done{id, {}, request.last};
    try {
      done.answer = hooks_.handle(request);
    } catch (...) {
      done.answer.bytes =
          "HTTP/1.1 500 Internal Server Error\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
      done.answer.close = true;
    }
    {
      std::lock_guard<std::mutex> lock(completions_mutex_);
      completions_.push_back(std::move(done));
    }
    const uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
  });
}

void HttpFront::Loop::DrainCompletions() {
  std::vector<Completion> done;
  {
    std::lock_guard<std::mutex> lock(completions_mutex_);
    done.swap(completions_);
  }
  for (Completion& d : done) {
    --busy_;
    auto it = conns_.find(d.id);
    if (it == conns_.end()) continue;
    Conn& c = *it->second;
    EndRequest(c);
    c.out.append(d.answer.bytes);
    c.close_after_write = d.answer.close || d.last || stopping_;
    c.state = State::kWrite;
    c.last_write = Clock::now();
    Flush(c);
  }
}

void HttpFront::Loop::Flush(Conn& c) {
  const uint64_t id = c.id;
  while (c.out_sent < c.out.size()) {
    const ssize_t n =
        ::send(c.fd, c.out.data() + c.out_sent, c.out.size() - c.out_sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      Close(id);
      return;
    }
    c.out_sent += static_cast<size_t>(n);
    c.last_write = Clock::now();
  }
  if (c.out_sent < c.out.size()) {
    Watch(c, (c.state == State::kRead ? EPOLLIN | EPOLLRDHUP : 0) | EPOLLOUT);
    return;
  }
  if (c.out.capacity() >= kTrimBytes) {
    std::string().swap(c.out);
    malloc_trim(0);
  } else {
    c.out.clear();
  }
  c.out_sent = 0;
  if (c.state == State::kWrite) {
    AfterWrite(c);
  } else if (c.state == State::kRead) {
    Watch(c, EPOLLIN | EPOLLRDHUP);
  }
}

void HttpFront::Loop::AfterWrite(Conn& c) {
  if (c.close_after_write) {
    // Shut the write side and read away what the client still sends, so that it reads the
    // answer before the connection closes (closing with unread bytes would reset it).
    ::shutdown(c.fd, SHUT_WR);
    c.state = State::kDrain;
    c.drain_until = Clock::now() + kLinger;
    std::string().swap(c.in);
    Watch(c, EPOLLIN | EPOLLRDHUP);
    return;
  }
  c.state = State::kRead;
  c.idle_since = Clock::now();
  Watch(c, EPOLLIN | EPOLLRDHUP);
  if (!c.in.empty()) {  // a pipelined request already buffered
    StartRequest(c);
    c.last_read = c.idle_since;
    Frame(c);
  }
}

void HttpFront::Loop::Sweep(Clock::time_point now) {
  std::vector<std::pair<uint64_t, int>> refuse;  // 408s and, at shutdown, 503s
  std::vector<uint64_t> close;
  const bool late = stopping_ && now > stop_deadline_;
  for (auto& [id, cp] : conns_) {
    Conn& c = *cp;
    if (stopping_ && now > close_deadline_ && c.state != State::kWork) {
      close.push_back(id);
      continue;
    }
    switch (c.state) {
      case State::kRead:
        if (c.out_sent < c.out.size() && now - c.last_write > options_.io_timeout) {
          close.push_back(id);
        } else if (c.in.empty()) {
          if (stopping_ || now - c.idle_since > options_.keep_alive_timeout) close.push_back(id);
        } else if (late) {
          refuse.emplace_back(id, 5);
        } else if (!c.framer.result().head_complete) {
          if (now - c.request_start > options_.header_timeout) refuse.emplace_back(id, 1);
          if (now - c.last_read > options_.io_timeout) refuse.emplace_back(id, 2);
        } else {
          if (now - c.head_done > options_.body_timeout) refuse.emplace_back(id, 3);
          if (now - c.last_read > options_.io_timeout) refuse.emplace_back(id, 4);
        }
        break;
      case State::kWrite:
        if (now - c.last_write > options_.io_timeout) close.push_back(id);
        break;
      case State::kDrain:
        if (now > c.drain_until) close.push_back(id);
        break;
      case State::kWork:
        break;
    }
  }
  for (uint64_t id : close) Close(id);
  for (auto [id, why] : refuse) {
    auto it = conns_.find(id);
    if (it == conns_.end() || it->second->state != State::kRead) continue;
    switch (why) {
      case 1:
        Refuse(*it->second, 408,
               "the request's headers did not arrive within " + Seconds(options_.header_timeout) +
                   " (--header-timeout)");
        break;
      case 2:
        Refuse(*it->second, 408,
               "the request's headers stopped arriving: no bytes for " +
                   Seconds(options_.io_timeout) + " (--io-timeout)");
        break;
      case 3:
        Refuse(*it->second, 408,
               "the request body did not arrive within " + Seconds(options_.body_timeout) +
                   " (--body-timeout)");
        break;
      case 4:
        Refuse(*it->second, 408,
               "the request body stopped arriving: no bytes for " + Seconds(options_.io_timeout) +
                   " (--io-timeout)");
        break;
      default:
        Refuse(*it->second, 503,
               "the service is shutting down; the request did not arrive in time");
        break;
    }
  }
}

// ------------------------------------------------------------------ public face

HttpFront::HttpFront(std::unique_ptr<Loop> loop) : loop_(std::move(loop)) {}
HttpFront::~HttpFront() = default;

Result<std::unique_ptr<HttpFront>> HttpFront::Bind(const FrontOptions& options, Hooks hooks) {
  auto loop = std::make_unique<Loop>(options, std::move(hooks));
  MOTIONKB_RETURN_IF_ERROR(loop->Bind());
  return std::unique_ptr<HttpFront>(new HttpFront(std::move(loop)));
}

int HttpFront::port() const { return loop_->port(); }
int HttpFront::listen_fd() const { return loop_->listen_fd(); }
Status HttpFront::Run() { return loop_->Run(); }
void HttpFront::Stop() { loop_->Stop(); }

}  // namespace motionkb
