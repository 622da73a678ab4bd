#include "api/service/server.h"

#include <malloc.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <iostream>
#include <map>
#include <thread>

#include "api/service/server_internal.h"
#include "base/utf8.h"

namespace motionkb {
namespace {

using Clock = std::chrono::steady_clock;

// Per-thread state of the request a worker is handling (httplib runs one request at a time on
// each worker thread, from the pre-routing handler to the logger).
struct RequestState {
  Clock::time_point start{};
  const Service::Impl::Route* route = nullptr;
  Role role = Role::kNone;
  bool active = false;
};
thread_local RequestState t_request;

std::vector<std::string> SplitPath(std::string_view path) {
  std::vector<std::string> out;
  size_t pos = 0;
  if (!path.empty() && path.front() == '/') pos = 1;
  while (pos <= path.size()) {
    const size_t slash = std::min(path.find('/', pos), path.size());
    out.emplace_back(path.substr(pos, slash - pos));
    pos = slash + 1;
  }
  return out;
}

// Matches `segments` against a route's template; captures go to `params`. The group path
// parameter ("{path}" as the last segment of /v1/groups/...) takes every remaining segment.
bool MatchRoute(const Service::Impl::Route& route, const std::vector<std::string>& segments,
                std::vector<std::string>& params) {
  params.clear();
  const auto& tmpl = route.segments;
  for (size_t i = 0; i < tmpl.size(); ++i) {
    const std::string& t = tmpl[i];
    const bool capture = t.size() > 2 && t.front() == '{' && t.back() == '}';
    if (capture && t == "{path}" && i + 1 == tmpl.size()) {
      if (segments.size() <= i) return false;
      std::string rest;
      for (size_t j = i; j < segments.size(); ++j) rest += (j > i ? "/" : "") + segments[j];
      if (rest.empty()) return false;
      params.push_back(std::move(rest));
      return true;
    }
    if (i >= segments.size()) return false;
    if (capture) {
      if (segments[i].empty()) return false;
      params.push_back(segments[i]);
    } else if (t != segments[i]) {
      return false;
    }
  }
  return segments.size() == tmpl.size();
}

std::string IsoTime(std::chrono::system_clock::time_point when) {
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(when.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(millis / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[96];
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(millis % 1000));
  return text;
}

// Log-safe text: control characters and spaces become %XX.
std::string LogSafe(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (unsigned char c : text) {
    if (c <= 0x20 || c == 0x7f || c == '%') {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::optional<uint64_t> ParseU64(std::string_view text) {
  uint64_t v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string PercentDecode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out += ' ';
    } else if (text[i] == '%' && i + 2 < text.size() && HexValue(text[i + 1]) >= 0 &&
               HexValue(text[i + 2]) >= 0) {
      out += static_cast<char>(HexValue(text[i + 1]) * 16 + HexValue(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

// The query string of a request target, decoded. Only the first '=' separates a key from its
// value, so "tag=style=tired" is the tag "style=tired".
std::multimap<std::string, std::string> ParseQuery(std::string_view target) {
  std::multimap<std::string, std::string> out;
  const size_t question = target.find('?');
  if (question == std::string_view::npos) return out;
  std::string_view rest = target.substr(question + 1);
  while (!rest.empty()) {
    const size_t amp = std::min(rest.find('&'), rest.size());
    const std::string_view item = rest.substr(0, amp);
    rest.remove_prefix(std::min(amp + 1, rest.size()));
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    out.emplace(PercentDecode(item.substr(0, eq)),
                eq == std::string_view::npos ? std::string() : PercentDecode(item.substr(eq + 1)));
  }
  return out;
}

// True when the request carries a body (a positive Content-Length, or chunked).
bool HasBody(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return true;
  const std::string& length = req.get_header_value("Content-Length");
  return !length.empty() && length != "0";
}

// httplib 0.11 keeps a connection open whatever the response's Connection header says (only
// the request's counts). A content provider that fails once it has written the whole body makes
// it drop the connection right after the answer: a client that stalled or sent a body nobody
// reads cannot hold a worker, or have the rest of its body taken for its next request.
void CloseAfterAnswer(httplib::Response& res) {
  if (res.body.empty()) return;  // (httplib wants a provider to have bytes to write)
  auto body = std::make_shared<std::string>(std::move(res.body));
  res.body.clear();
  std::string type = res.get_header_value("Content-Type");
  res.headers.erase("Content-Type");
  res.set_content_provider(
      body->size(), type, [body](size_t offset, size_t length, httplib::DataSink& sink) {
        sink.write(body->data() + offset, length);
        return false;  // all written: now "fail", so that httplib closes the connection
      });
}

}  // namespace

std::string MediaType(std::string_view header) {
  std::string out(header.substr(0, header.find(';')));
  while (!out.empty() && (out.back() == ' ' || out.back() == '\t')) out.pop_back();
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

Status AccessLog::Open(const std::string& target) {
  if (target == "off" || target.empty()) return Status::Ok();
  if (target == "-") {
    file_ = stderr;
    return Status::Ok();
  }
  file_ = std::fopen(target.c_str(), "ae");
  if (file_ == nullptr) return Status::IoError(target + ": " + std::strerror(errno));
  owned_ = true;
  return Status::Ok();
}

AccessLog::~AccessLog() {
  Flush();
  if (owned_ && file_ != nullptr) std::fclose(file_);
}

void AccessLog::Write(std::string_view line) {
  if (file_ == nullptr) return;
  std::lock_guard<std::mutex> lock(mutex_);
  buffer_.append(line);
  buffer_ += '\n';
  const auto now = Clock::now();
  if (buffer_.size() > (64u << 10) || now - last_flush_ > std::chrono::milliseconds(500)) {
    std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
    std::fflush(file_);
    buffer_.clear();
    last_flush_ = now;
  }
}

void AccessLog::Flush() {
  if (file_ == nullptr) return;
  std::lock_guard<std::mutex> lock(mutex_);
  std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  std::fflush(file_);
  buffer_.clear();
  last_flush_ = Clock::now();
}

// ------------------------------------------------------------------ service

Service::Impl::Impl(ServiceOptions options)
    : options_(std::move(options)), readers_(options_.library), routes_(MakeRoutes()) {
  for (Route& route : routes_) {
    route.segments = SplitPath(route.path);
    route.label = route.method + " " + route.path;
  }
}

// Opens the library (OpenLibrary, api/service/library_access.cpp), then readies httplib, then
// binds the listener.
Status Service::Impl::Open() {
  MOTIONKB_RETURN_IF_ERROR(OpenLibrary());
  ConfigureHttp();
  return BindFront();
}

// httplib's settings and handlers: what it writes and reads, and which requests reach Dispatch.
void Service::Impl::ConfigureHttp() {
  const ServiceLimits& limits = options_.limits;
  // The front (api/service/http_front.h) owns the sockets and the worker threads and frames
  // requests; httplib parses, routes and answers each whole request it is handed. The settings
  // below only shape what httplib writes (the Keep-Alive header) and reads (the body limit).
  http_.set_payload_max_length(std::max(limits.max_upload_bytes, limits.max_json_bytes));
  http_.set_keep_alive_timeout(limits.keep_alive_timeout.count());
  http_.set_keep_alive_max_count(static_cast<size_t>(std::max(1, limits.keep_alive_max_requests)));

  // GET and HEAD are answered here, before httplib's regex routing; other methods go through
  // the catch-all handlers below so that bodies can be streamed with a limit.
  http_.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    t_request = {Clock::now(), nullptr, Role::kNone, true};
    if (req.method == "GET" || req.method == "HEAD") {
      Dispatch(req, res, nullptr);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  auto with_reader = [this](const httplib::Request& req, httplib::Response& res,
                            const httplib::ContentReader& reader) { Dispatch(req, res, &reader); };
  auto without_reader = [this](const httplib::Request& req, httplib::Response& res) {
    Dispatch(req, res, nullptr);
  };
  http_.Post(".*", with_reader);
  http_.Put(".*", with_reader);
  http_.Patch(".*", with_reader);
  http_.Delete(".*", with_reader);
  http_.Post(".*", without_reader);
  http_.Put(".*", without_reader);
  http_.Patch(".*", without_reader);
  http_.Delete(".*", without_reader);
  http_.Options(".*", without_reader);
  // Errors httplib produces itself (a malformed or stalled request line or headers, a body over
  // the limit): what follows on the connection cannot be trusted, so it is closed after them.
  http_.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request& req,
                                                                  httplib::Response& res) {
    if (!res.body.empty() || res.content_provider_) {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    res.set_header("Connection", "close");
    WriteProblem(res,
                 MakeProblem(res.status, res.status == 413
                                             ? "the request body is larger than the service accepts"
                                             : "the request could not be read as HTTP"),
                 req.path);
    return httplib::Server::HandlerResponse::Handled;
  }));
  // A handler that throws (any library's exception) answers 500 with an id that the log names;
  // the service goes on.
  http_.set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, const std::exception_ptr& error) {
        std::string what = "unknown exception";
        try {
          if (error) std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        WriteInternalError(res, what, req.method, req.path);
      });
  // An answer that says "Connection: close" closes the connection once it is written.
  http_.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.get_header_value("Connection") == "close") CloseAfterAnswer(res);
  });
  http_.set_logger(
      [this](const httplib::Request& req, const httplib::Response& res) { OnResponse(req, res); });
}

// The front (api/service/http_front.h) on its socket, its worker threads and hooks.
Status Service::Impl::BindFront() {
  const ServiceLimits& limits = options_.limits;
  int threads = options_.threads;
  if (threads <= 0) {
    threads = std::max(8, 4 * static_cast<int>(std::thread::hardware_concurrency()));
  }
  FrontOptions front;
  front.bind = options_.bind;
  front.port = options_.port;
  front.threads = threads;
  front.framing.max_header_bytes = limits.max_header_bytes;
  front.framing.max_body_bytes = std::max(limits.max_upload_bytes, limits.max_json_bytes);
  front.header_timeout = limits.header_timeout;
  front.body_timeout = limits.body_timeout;
  front.io_timeout = limits.io_timeout;
  front.keep_alive_timeout = limits.keep_alive_timeout;
  front.keep_alive_max_requests = std::max(1, limits.keep_alive_max_requests);
  front.max_connections = limits.max_connections;
  front.max_connections_per_client = limits.max_connections_per_client;
  // Within the grace RunServe gives before it exits without the requests still running.
  front.shutdown_wait =
      std::chrono::duration_cast<std::chrono::milliseconds>(limits.shutdown_grace) / 2;
  HttpFront::Hooks hooks;
  hooks.body_limit = [this](std::string_view method, std::string_view target) {
    return BodyLimit(method, target);
  };
  hooks.handle = [this](const FrontRequest& request) { return http_.Answer(request); };
  hooks.refuse = [this](int status, const std::string& detail, const std::string& peer) {
    return Refusal(status, detail, peer);
  };
  hooks.in_flight = [this](int delta) { in_flight_ += delta; };
  auto bound = HttpFront::Bind(front, std::move(hooks));
  if (!bound.ok()) return bound.status();
  front_ = std::move(bound).value();
  port_ = front_->port();
  http_.MarkServing(front_->listen_fd());
  started_ = Clock::now();
  started_wall_ = std::chrono::system_clock::now();
  return Status::Ok();
}

void Service::Impl::Dispatch(const httplib::Request& req, httplib::Response& res,
                             const httplib::ContentReader* reader) {
  const std::string_view method = req.method == "HEAD" ? std::string_view("GET") : req.method;
  // The library's text rule (base/utf8.h) starts at the request line: a path that is not UTF-8
  // names nothing that can exist.
  if (Status path_text = CheckUtf8(req.path, "the request path"); !path_text.ok()) {
    WriteProblem(res, BadRequest(path_text.message(), "path"), QuoteForMessage(req.path));
    return;
  }
  const std::vector<std::string> segments = SplitPath(req.path);
  const Route* route = nullptr;
  std::vector<std::string> params;
  std::string allow;
  for (const Route& candidate : routes_) {
    std::vector<std::string> captured;
    if (!MatchRoute(candidate, segments, captured)) continue;
    if (candidate.method == method) {
      route = &candidate;
      params = std::move(captured);
      break;
    }
    if (allow.find(candidate.method) == std::string::npos) {
      allow += (allow.empty() ? "" : ", ") + candidate.method;
    }
  }
  if (route == nullptr) {
    if (allow.empty()) {
      WriteProblem(res, MakeProblem(404, "no route " + req.path + " (see /v1/openapi.json)"),
                   req.path);
    } else {
      res.set_header("Allow", allow);
      WriteProblem(res,
                   MakeProblem(405, req.method + " is not allowed on " + req.path +
                                        " (allowed: " + allow + ")"),
                   req.path);
    }
    return;
  }
  t_request.route = route;
  Call call(req, res, reader, std::move(params), ParseQuery(req.target));
  if (!HasBody(req)) call.reader = nullptr;
  Problem problem = Prepare(call, *route);
  if (!problem) problem = (this->*(route->handler))(call);
  if (call.reader != nullptr && !call.body_read) {
    // A body nobody read would be taken for the next request on this connection: read small
    // ones away, and close the connection after large ones.
    auto length = ParseU64(req.get_header_value("Content-Length"));
    if (length && *length <= (64u << 10)) {
      (*call.reader)([](const char*, size_t) { return true; });
    } else {
      res.set_header("Connection", "close");
    }
  }
  if (problem) {
    if (problem.status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"motionkb\"");
    // Busy (another process holds the write lock) or an I/O error: worth retrying later.
    if (problem.status == 503 && !res.has_header("Retry-After")) res.set_header("Retry-After", "5");
    WriteProblem(res, problem, req.path);
  }
  t_request.role = call.who.role;
}

Problem Service::Impl::Prepare(Call& call, const Route& route) {
  // Query parameters: only the documented ones, each once (tag may repeat).
  for (const auto& [key, value] : call.query) {
    if (Status text = CheckUtf8(key, "a query parameter name"); !text.ok()) {
      return BadRequest(text.message(), "query");
    }
    if (Status text = CheckUtf8(value, "query parameter '" + key + "'"); !text.ok()) {
      return BadRequest(text.message(), key);
    }
    bool known = false;
    for (const std::string& name : route.query) known = known || key == name;
    if (!known) {
      std::string names;
      for (const std::string& name : route.query) names += (names.empty() ? "" : ", ") + name;
      return BadRequest(
          "unknown query parameter '" + key + "'" +
              (names.empty() ? " (this route takes none)" : " (known: " + names + ")"),
          key);
    }
    if (key != "tag" && call.query.count(key) > 1) {
      return BadRequest("query parameter '" + key + "' is given more than once", key);
    }
  }
  Problem problem = Authenticate(call, route.role);
  if (problem) return problem;
  return ReadBody(call, route);
}

Problem Service::Impl::Authenticate(Call& call, Role needed) const {
  const std::string& header = call.req.get_header_value("Authorization");
  if (!header.empty()) {
    constexpr std::string_view kBearer = "Bearer ";
    if (header.size() <= kBearer.size() || header.compare(0, kBearer.size(), kBearer) != 0) {
      return MakeProblem(401, "the Authorization header must be 'Bearer TOKEN'");
    }
    std::string_view token = std::string_view(header).substr(kBearer.size());
    while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
    call.who = tokens_->Verify(token);
    if (call.who.role == Role::kNone) return MakeProblem(401, "the bearer token is not valid");
  }
  if (needed == Role::kReader && options_.open_reads) needed = Role::kNone;
  if (needed == Role::kNone) return {};
  if (call.who.role == Role::kNone) {
    return MakeProblem(401, "this route needs a bearer token with role " +
                                std::string(RoleName(needed)) + " or higher");
  }
  if (call.who.role < needed) {
    Problem p = MakeProblem(403, "token '" + call.who.name + "' has role " +
                                     std::string(RoleName(call.who.role)) + "; this route needs " +
                                     std::string(RoleName(needed)));
    p.extra["role"] = std::string(RoleName(call.who.role));
    p.extra["required_role"] = std::string(RoleName(needed));
    return p;
  }
  return {};
}

Problem Service::Impl::ReadBody(Call& call, const Route& route) {
  if (route.body == Body::kNone || route.body == Body::kImport) return {};
  const bool json = route.body == Body::kJson || route.body == Body::kJsonOptional;
  const size_t limit = json ? options_.limits.max_json_bytes : options_.limits.max_upload_bytes;
  const std::string& length_header = call.req.get_header_value("Content-Length");
  const bool has_body = call.reader != nullptr;
  if (!has_body) {
    if (route.body == Body::kJsonOptional) return {};
    return BadRequest(json ? "the request body is empty; expected a JSON object"
                           : "the request body is empty; expected a motion file");
  }
  if (!length_header.empty()) {
    auto length = ParseU64(length_header);
    if (length && *length > limit) {
      call.res.set_header("Connection", "close");
      return MakeProblem(413, "the request body has " + length_header +
                                  " bytes; this route takes " + std::to_string(limit) + " at most");
    }
  }
  const std::string media = MediaType(call.req.get_header_value("Content-Type"));
  if (json && media != "application/json") {
    call.res.set_header("Connection", "close");
    return MakeProblem(415, "expected Content-Type application/json, found '" + media + "'");
  }
  if (!json && media != "application/x-bvh" && media != "text/plain" &&
      media != "application/octet-stream" && media != "model/gltf-binary" &&
      media != "model/gltf+json" && media != "application/json") {
    call.res.set_header("Connection", "close");
    Problem p =
        MakeProblem(415,
                    "expected a BVH file (Content-Type application/x-bvh, text/plain or "
                    "application/octet-stream), a GLB file (model/gltf-binary), a glTF file "
                    "with embedded buffers (model/gltf+json) or a JSON clip "
                    "(application/json), found '" +
                        media + "'");
    return p;
  }
  call.body_read = true;
  // The front (api/service/http_front.h) has the whole body in memory by now, within
  // --body-timeout: only the route's own size limit is left to check.
  bool too_large = false;
  const bool read = (*call.reader)([&](const char* data, size_t length) {
    if (call.body.size() + length > limit) {
      too_large = true;
      return false;
    }
    call.body.append(data, length);
    return true;
  });
  call.reader = nullptr;
  if (too_large) {
    call.res.set_header("Connection", "close");
    return MakeProblem(413, "the request body is larger than " + std::to_string(limit) +
                                " bytes, the most this route takes");
  }
  if (!read) return BodyReadFailed(call.res);
  return {};
}

Problem Service::Impl::BodyReadFailed(httplib::Response& res) const {
  res.set_header("Connection", "close");
  // (A stalled or trickled body never gets here: the front answers it 408 before the request
  // reaches a worker.)
  return BadRequest("the request body could not be read (a bad chunked or multipart encoding)");
}

void Service::Impl::OnResponse(const httplib::Request& req, const httplib::Response& res) {
  const bool known_start = t_request.active;
  const auto micros =
      known_start
          ? std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t_request.start)
                .count()
          : 0;
  static const std::string kUnmatched = "unmatched";  // (a literal here would be copied)
  const std::string& label = t_request.route != nullptr ? t_request.route->label : kUnmatched;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++counts_[label][res.status];
    ++requests_total_;
  }
  if (log_.enabled()) {
    std::string line = IsoTime(std::chrono::system_clock::now());
    line += ' ';
    line += LogSafe(req.method);
    line += ' ';
    line += LogSafe(req.path);
    line += ' ';
    line += std::to_string(res.status);
    line += ' ';
    line += std::to_string(micros);
    line += "us role=";
    line += RoleName(t_request.role);
    line += " bytes=";
    line += std::to_string(res.body.size() + res.content_length_);
    log_.Write(line);
  }
  t_request = {};
}

uint64_t Service::Impl::BodyLimit(std::string_view method, std::string_view target) const {
  // Bodies of routes that take none (and of unknown routes) are read away when small.
  constexpr uint64_t kNoBodyLimit = 64u << 10;
  const std::string_view matched = method == "HEAD" ? std::string_view("GET") : method;
  const std::vector<std::string> segments =
      SplitPath(PercentDecode(target.substr(0, target.find('?'))));
  std::vector<std::string> params;
  for (const Route& route : routes_) {
    if (route.method != matched || !MatchRoute(route, segments, params)) continue;
    switch (route.body) {
      case Body::kNone:
        return kNoBodyLimit;
      case Body::kJson:
      case Body::kJsonOptional:
        return options_.limits.max_json_bytes;
      case Body::kMotion:
      case Body::kImport:
        return options_.limits.max_upload_bytes;
    }
  }
  return kNoBodyLimit;
}

namespace {

// A problem as the bytes of a whole answer that closes the connection (for answers made
// outside httplib: the front's refusals, a request whose handling threw).
std::string ClosingProblemAnswer(const httplib::Response& res) {
  return "HTTP/1.1 " + std::to_string(res.status) + " " + std::string(StatusTitle(res.status)) +
         "\r\nContent-Type: application/problem+json\r\nContent-Length: " +
         std::to_string(res.body.size()) + "\r\nConnection: close\r\n\r\n" + res.body;
}

}  // namespace

std::string Service::Impl::Refusal(int status, const std::string& detail, const std::string& peer) {
  httplib::Response res;
  WriteProblem(res, MakeProblem(status, detail), "");
  std::string out = ClosingProblemAnswer(res);
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++counts_["unmatched"][status];
    ++requests_total_;
  }
  if (log_.enabled()) {
    log_.Write(IsoTime(std::chrono::system_clock::now()) + " - - " + std::to_string(status) +
               " 0us role=none bytes=" + std::to_string(res.body.size()) +
               " refused=" + LogSafe(peer));
  }
  return out;
}

namespace {

// One buffered request to read, and the answer collected.
class BufferedStream final : public httplib::Stream {
 public:
  explicit BufferedStream(const FrontRequest& request) : request_(request) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  // 0 at the request's end: httplib takes it for a closed connection.
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, request_.bytes.size() - read_);
    std::memcpy(ptr, request_.bytes.data() + read_, n);
    read_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    out.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = request_.remote_ip;
    port = request_.remote_port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = request_.local_ip;
    port = request_.local_port;
  }
  // No socket. (httplib 0.11 answers 500 to a request on a socket numbered FD_SETSIZE or
  // more, its select() limit, which the front's connections pass; it uses the number for
  // nothing else.)
  socket_t socket() const override { return INVALID_SOCKET; }

  std::string out;

 private:
  const FrontRequest& request_;
  size_t read_ = 0;
};

}  // namespace

FrontAnswer FrontedHttp::Answer(const FrontRequest& request) {
  std::string what;
  try {
    BufferedStream stream(request);
    bool closed = false;
    const bool keep = process_request(stream, request.last, closed, nullptr);
    return {std::move(stream.out), !keep || closed || request.last};
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
    what = "unknown exception";
  }
  // Outside the handlers (whose exceptions httplib's handler answers): a 500 with an id the
  // log names, and the service goes on.
  const std::string_view head(request.bytes);
  const std::string_view line = head.substr(0, std::min(head.find("\r\n"), size_t{200}));
  httplib::Response res;
  WriteInternalError(res, what, "", line);
  return {ClosingProblemAnswer(res), true};
}

// ------------------------------------------------------------------ public face

Service::Service(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Service::~Service() = default;

Result<std::unique_ptr<Service>> Service::Create(const ServiceOptions& options) {
  auto impl = std::make_unique<Impl>(options);
  MOTIONKB_RETURN_IF_ERROR(impl->Open());
  return std::unique_ptr<Service>(new Service(std::move(impl)));
}

int Service::port() const { return impl_->port_; }

Status Service::Run() {
  Status served = impl_->front_->Run();
  // Run returns once Stop() closed the socket and every request begun was answered.
  if (!served.ok()) std::fprintf(stderr, "motionkb: %s\n", served.message().c_str());
  impl_->log_.Flush();
  impl_->readers_.Close();
  std::lock_guard<std::timed_mutex> lock(impl_->writer_mutex_);
  return impl_->writer_->Checkpoint();
}

void Service::Stop() { impl_->front_->Stop(); }

std::vector<RouteInfo> Service::Routes() {
  std::vector<RouteInfo> out;
  for (const Impl::Route& route : Impl::MakeRoutes()) {
    out.push_back({route.method, route.path, std::string(RoleName(route.role))});
  }
  return out;
}

// ------------------------------------------------------------------ motionkb serve

int RunServe(const ServiceOptions& options) {
  // Signals go to one thread that waits for them; every other thread (the workers httplib
  // starts inherit this mask) has them blocked.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a client that hangs up mid-response must not kill the service
  // Responses of a few hundred KB (frames) would otherwise be mmap'ed and unmapped each time,
  // page-faulting on every request: keep such buffers in the heap and do not trim it.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);

  auto service = Service::Create(options);
  if (!service.ok()) {
    std::fprintf(stderr, "motionkb: %s\n", service.status().message().c_str());
    return 1;
  }
  std::mutex mutex;
  std::condition_variable stopped_cv;
  bool stopped = false;
  std::thread watcher([&] {
    const timespec tick{0, 200'000'000};
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stopped) return;
      }
      const int sig = sigtimedwait(&signals, nullptr, &tick);
      if (sig != SIGINT && sig != SIGTERM) continue;
      std::fprintf(stderr, "motionkb: %s: stopping (finishing requests in flight)\n",
                   sig == SIGINT ? "SIGINT" : "SIGTERM");
      (*service)->Stop();
      std::unique_lock<std::mutex> lock(mutex);
      if (!stopped_cv.wait_for(lock, options.limits.shutdown_grace, [&] { return stopped; })) {
        std::fprintf(stderr,
                     "motionkb: requests still running after %lld s; exiting without them "
                     "(their writes are rolled back)\n",
                     static_cast<long long>(options.limits.shutdown_grace.count()));
        std::fflush(stderr);
        std::_Exit(1);
      }
      return;
    }
  });
  std::printf("listening on http://%s:%d\n", options.bind.c_str(), (*service)->port());
  std::fflush(stdout);
  Status status = (*service)->Run();
  {
    std::lock_guard<std::mutex> lock(mutex);
    stopped = true;
  }
  stopped_cv.notify_all();
  watcher.join();
  service->reset();
  if (!status.ok()) {
    std::fprintf(stderr, "motionkb: checkpoint at shutdown failed: %s\n", status.message().c_str());
    return 1;
  }
  std::fprintf(stderr, "motionkb: stopped\n");
  return 0;
}

}  // namespace motionkb
