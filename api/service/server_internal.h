#pragma once
// The service's insides, shared by its framework (server.cpp: dispatch, roles, limits, bodies,
// logging, counters, shutdown; library_access.cpp: the writer, readers and search index;
// routes.cpp: the route table) and the route handlers (handlers_*.cpp, one file per resource).

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/service/auth.h"
#include "api/service/http_front.h"
#include "api/service/problem.h"
#include "api/service/server.h"
#include "db/clip_index.h"
#include "db/library.h"

namespace motionkb {

// Read-only library connections, one per concurrent reader, re-used across requests.
class ReaderPool {
 public:
  explicit ReaderPool(std::string path) : path_(std::move(path)) {}

  class Lease {
   public:
    Lease(ReaderPool* pool, std::unique_ptr<Library> library)
        : pool_(pool), library_(std::move(library)) {}
    Lease(Lease&&) = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    Library* operator->() { return library_.get(); }
    Library& operator*() { return *library_; }

   private:
    ReaderPool* pool_;
    std::unique_ptr<Library> library_;
  };

  Result<Lease> Acquire();
  // Closes the idle connections (at shutdown, before the WAL checkpoint).
  void Close();

 private:
  std::string path_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Library>> idle_;
};

// Access log lines, buffered: written out once 64 KiB gather or half a second has passed since
// the last write-out (checked on each line), and at shutdown.
class AccessLog {
 public:
  // "-" standard error, "off" nothing, else a file appended to.
  Status Open(const std::string& target);
  ~AccessLog();
  void Write(std::string_view line);
  void Flush();
  bool enabled() const { return file_ != nullptr; }

 private:
  std::mutex mutex_;
  FILE* file_ = nullptr;
  bool owned_ = false;
  std::string buffer_;
  std::chrono::steady_clock::time_point last_flush_{};
};

// cpp-httplib's request handling (parsing, routing, the handlers, writing the answer) without its
// sockets and threads: the front (api/service/http_front.h) hands it one whole buffered request at
// a time on a worker thread, and it answers into a buffer.
class FrontedHttp : public httplib::Server {
 public:
  // Answers `request`; the answer closes the connection when httplib says so (a failed
  // content provider, "Connection: close" from the client) or when the request is the last.
  FrontAnswer Answer(const FrontRequest& request);
  // httplib's content providers stop early when svr_sock_ says the server is shutting down;
  // with the front owning the socket, it must say "serving" until the last answer is made.
  void MarkServing(int socket) { svr_sock_ = socket; }
};

class Service::Impl {
 public:
  enum class Body {
    kNone,          // no body expected (one sent is ignored)
    kJson,          // application/json, at most max_json_bytes
    kJsonOptional,  // as kJson, or no body at all
    kMotion,        // a motion file (BVH), at most max_upload_bytes
    kImport,        // multipart/form-data or one raw file; the handler reads it
  };

  struct Call {
    Call(const httplib::Request& request, httplib::Response& response,
         const httplib::ContentReader* body_reader, std::vector<std::string> captures,
         std::multimap<std::string, std::string> parameters)
        : req(request),
          res(response),
          reader(body_reader),
          params(std::move(captures)),
          query(std::move(parameters)) {}
    const httplib::Request& req;
    httplib::Response& res;
    const httplib::ContentReader* reader = nullptr;  // set when the body is not read yet
    std::vector<std::string> params;                 // path captures in template order
    TokenEntry who;                                  // the caller (role kNone: anonymous)
    std::string body;                                // read for kJson and kMotion routes
    std::multimap<std::string, std::string> query;   // decoded; "a=b=c" is a -> "b=c"
    bool body_read = false;                          // the reader was used
  };

  using Handler = Problem (Impl::*)(Call&);

  struct Route {
    std::string method;
    std::string path;
    Role role;
    Body body;
    std::vector<std::string> query;  // the query parameters it accepts
    Handler handler;
    std::vector<std::string> segments;  // path split on '/'
    std::string label;                  // "GET /v1/clips/{id}" for counters
  };

  explicit Impl(ServiceOptions options);
  Status Open();
  // Open's steps: the library connections, tokens, log and index (library_access.cpp); httplib's
  // settings and handlers; the front bound to its socket.
  Status OpenLibrary();
  void ConfigureHttp();
  Status BindFront();
  static std::vector<Route> MakeRoutes();  // routes.cpp

  // --- framework (server.cpp)
  void Dispatch(const httplib::Request& req, httplib::Response& res,
                const httplib::ContentReader* reader);
  Problem Prepare(Call& call, const Route& route);
  Problem Authenticate(Call& call, Role needed) const;
  Problem ReadBody(Call& call, const Route& route);
  // The answer when a body reader gave up on a body the front had framed (a bad multipart
  // encoding): 400, and the connection is closed.
  Problem BodyReadFailed(httplib::Response& res) const;
  void OnResponse(const httplib::Request& req, const httplib::Response& res);
  // The front's questions: the body limit of the route `target` names, and the whole answer for
  // a request it refuses itself (counted and logged like the others).
  uint64_t BodyLimit(std::string_view method, std::string_view target) const;
  std::string Refusal(int status, const std::string& detail, const std::string& peer);
  // Waits for the writer connection; 503 after limits.writer_wait.
  Problem LockWriter(std::unique_lock<std::timed_mutex>& lock, httplib::Response& res);
  // A reader connection inside a read transaction: one snapshot of the library for the whole
  // request (or until the Snapshot is destroyed).
  struct Snapshot {
    std::optional<ReaderPool::Lease> lease;
    std::optional<Library::Transaction> transaction;  // ends before the lease returns
    Library* operator->() { return &**lease; }
    Library& operator*() { return **lease; }
  };
  Problem ReadSnapshot(Snapshot& snapshot);
  // ReadSnapshot, then the clip named by `id` (a name or #id, as FindClip takes) in it.
  Problem ReadClipSnapshot(Snapshot& snapshot, const std::string& id,
                           std::optional<ClipInfo>& info);

  // --- handlers (handlers_*.cpp)
  Problem Health(Call& call);  // NOLINT(readability-make-member-function-const): a route handler
  Problem OpenApi(Call& call);
  Problem Stats(Call& call);
  Problem ListGroups(Call& call);
  Problem GetGroup(Call& call);
  Problem PutGroup(Call& call);
  Problem DeleteGroup(Call& call);
  Problem ListSkeletons(Call& call);
  Problem GetSkeleton(Call& call);
  Problem PutLimits(Call& call);
  Problem PatchSkeleton(Call& call);
  Problem ListClips(Call& call);
  Problem GetClip(Call& call);
  Problem PostClip(Call& call);
  Problem PutClip(Call& call);
  Problem DeleteClip(Call& call);
  Problem GetFrames(Call& call);
  Problem ListRevisions(Call& call);
  Problem ExportClip(Call& call);
  Problem Import(Call& call);
  Problem SearchClips(Call& call);
  Problem SamplePoses(Call& call);
  Problem Blend(Call& call);
  Problem Synth(Call& call, const nlohmann::json& body);  // POST /v1/blend operation synth
  Problem Plan(Call& call);                               // POST /v1/plan (handlers_plan.cpp)

  // The search index, replaced as a whole after committed writes (readers keep the one they
  // took): ReloadIndex, called after each, marks it stale, and the next Index() loads it
  // (through a reader connection) before answering. Call ReloadIndex with the writer lock held.
  // Writes by other connections (a CLI import or rm, another service on the same file) are
  // seen too: every Index() asks the watcher connection for SQLite's data_version and loads
  // the index again when it changed, so the request that follows a commit anywhere sees it.
  std::shared_ptr<const ClipIndex> Index();
  Status ReloadIndex();
  // Commits a write and reloads the index: its answer can then be sent.
  Problem CommitAndReload(Library::Transaction& transaction);

  ServiceOptions options_;
  FrontedHttp http_;
  std::unique_ptr<HttpFront> front_;
  int port_ = 0;
  std::unique_ptr<Library> writer_;
  std::timed_mutex writer_mutex_;
  ReaderPool readers_;
  std::unique_ptr<TokenVerifier> tokens_;
  AccessLog log_;
  std::vector<Route> routes_;
  std::chrono::steady_clock::time_point started_;
  std::chrono::system_clock::time_point started_wall_;

  std::mutex index_mutex_;
  std::shared_ptr<const ClipIndex> index_;
  bool index_stale_ = false;  // a write committed since index_ was loaded
  // A read-only connection of its own, used only (under index_mutex_) for data_version:
  // values of different connections do not compare, so one connection must ask every time.
  std::unique_ptr<Library> watcher_;
  int64_t index_data_version_ = 0;  // watcher_'s data_version read before index_ was loaded

  std::mutex stats_mutex_;
  std::map<std::string, std::map<int, uint64_t>> counts_;  // route label -> status -> count
  uint64_t requests_total_ = 0;
  std::atomic<int> in_flight_{0};
};

// Shared helpers for handlers (ETags: responses.cpp; MediaType: server.cpp).
std::string ClipETag(int64_t id, int64_t revision);
// True when an If-Match / If-None-Match header value lists `etag` (or is "*").
bool ETagListMatches(std::string_view header, std::string_view etag);
// The media type of a Content-Type header, lowercased, without parameters.
std::string MediaType(std::string_view header);

}  // namespace motionkb
