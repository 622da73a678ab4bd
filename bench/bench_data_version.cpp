#include "bench/bench_data_version.h"

#include <httplib.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "api/service/server.h"
#include "base/statistics.h"
#include "bench/bench_search.h"
#include "db/library.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

constexpr int kBatch = 50;  // calls timed together: one call is near the clock's resolution

double Micros(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

// The median over batches of `kBatch` calls of `call`'s time per call, in microseconds;
// `between`, when set, runs before each call and is not timed (so each call is then timed
// alone). An error from either stops the measurement with it.
Result<double> MedianMicros(int calls, const std::function<Status()>& call,
                            const std::function<Status()>& between = nullptr) {
  std::vector<double> samples;
  if (!between) {
    for (int done = 0; done < calls; done += kBatch) {
      const auto start = Clock::now();
      for (int i = 0; i < kBatch; ++i) MOTIONKB_RETURN_IF_ERROR(call());
      samples.push_back(Micros(start) / kBatch);
    }
  } else {
    for (int i = 0; i < calls; ++i) {
      MOTIONKB_RETURN_IF_ERROR(between());
      const auto start = Clock::now();
      MOTIONKB_RETURN_IF_ERROR(call());
      samples.push_back(Micros(start));
    }
  }
  return Median(samples);
}

// A raw connection's sqlite3_exec of `sql`, for the baselines.
Status Exec(sqlite3* db, const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "sqlite3_exec failed";
    sqlite3_free(error);
    return Status::Internal(message);
  }
  return Status::Ok();
}

// Medians of `requests` requests of each kind on one keep-alive connection (as a busy client),
// in microseconds: a search (which checks data_version) and a health probe (which does not).
Result<json> MeasureRequests(const std::string& library, int requests) {
  ServiceOptions options;
  options.library = library;
  options.port = 0;
  options.open_reads = true;
  options.access_log = "off";
  auto service = Service::Create(options);
  if (!service.ok()) return service.status();
  std::thread server([&] { (void)(*service)->Run(); });
  httplib::Client client("127.0.0.1", (*service)->port());
  client.set_keep_alive(true);
  // Headers and body go out in two writes: without this, Nagle's algorithm and the delayed ACK
  // add 40 ms to every POST (measured: 44 ms per search, against 0.1 ms for a GET).
  client.set_tcp_nodelay(true);
  client.set_read_timeout(30, 0);
  const std::string search =
      R"({"types": ["locomotion/walk"], "speed": {"target": 1.3}, "limit": 10})";
  std::vector<double> search_us, health_us;
  Status status;
  for (int i = 0; i < requests + 10 && status.ok(); ++i) {  // the first 10: warm-up
    auto start = Clock::now();
    auto found = client.Post("/v1/search", search, "application/json");
    const double s = Micros(start);
    start = Clock::now();
    auto health = client.Get("/v1/health");
    const double h = Micros(start);
    if (!found || found->status != 200 || !health || health->status != 200) {
      status = Status::Internal("the in-process service did not answer 200");
    } else if (i >= 10) {
      search_us.push_back(s);
      health_us.push_back(h);
    }
  }
  (*service)->Stop();
  server.join();
  service->reset();
  MOTIONKB_RETURN_IF_ERROR(status);
  return json{{"requests", requests},
              {"search_request_us", Median(search_us)},
              {"health_request_us", Median(health_us)}};
}

Result<json> Measure(const fs::path& dir, const BenchDataVersionArgs& args) {
  const std::string path = (dir / "data-version.mkb").string();
  auto writer = Library::Open(path);
  if (!writer.ok()) return writer.status();
  MOTIONKB_RETURN_IF_ERROR(MakeSyntheticLibrary(**writer, args.segments));
  auto counts = (*writer)->Counts();
  if (!counts.ok()) return counts.status();
  // The watcher as the service opens it: read-only, never writing itself.
  OpenOptions watch;
  watch.create_if_missing = false;
  watch.read_only = true;
  auto watcher = Library::Open(path, watch);
  if (!watcher.ok()) return watcher.status();
  auto check = [&]() -> Status { return (*watcher)->DataVersion().status(); };
  auto unchanged = MedianMicros(args.repeat, check);
  if (!unchanged.ok()) return unchanged.status();
  // After another connection's commit (what the check exists to see); the commit not timed.
  int n = 0;
  auto commit = [&]() -> Status {
    return (*writer)->SetGroupDescription("locomotion", "bench " + std::to_string(n++));
  };
  auto changed = MedianMicros(std::max(kBatch, args.repeat / 10), check, commit);
  if (!changed.ok()) return changed.status();

  sqlite3* raw = nullptr;
  if (sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(raw);
    return Status::IoError("cannot open " + path + " with sqlite3");
  }
  auto bare = MedianMicros(args.repeat, [&] { return Exec(raw, "PRAGMA data_version"); });
  auto select = MedianMicros(args.repeat, [&] { return Exec(raw, "SELECT 1"); });
  sqlite3_close(raw);
  if (!bare.ok()) return bare.status();
  if (!select.ok()) return select.status();
  watcher->reset();

  auto requests = MeasureRequests(path, args.requests);
  if (!requests.ok()) return requests.status();
  json out = {{"clips", counts->clips},
              {"segments", args.segments},
              {"repeat", args.repeat},
              {"data_version_us", *unchanged},
              {"data_version_after_commit_us", *changed},
              {"bare_data_version_exec_us", *bare},
              {"select_1_exec_us", *select}};
  out.update(*requests);
  const double search = (*requests)["search_request_us"].get<double>();
  out["check_share_of_search"] = search > 0.0 ? *unchanged / search : 0.0;
  return out;
}

}  // namespace

int RunDataVersionBenchmark(const BenchDataVersionArgs& args) {
  const fs::path dir =
      fs::temp_directory_path() / ("motionkb-bench-data-version-" + std::to_string(getpid()));
  std::error_code ec;
  fs::create_directories(dir, ec);
  auto measured = Measure(dir, args);
  fs::remove_all(dir, ec);
  if (!measured.ok()) {
    std::fprintf(stderr, "motionkb: %s\n", measured.status().message().c_str());
    return 1;
  }
  json out = {{"benchmark", "data-version"},
              {"note",
               "medians in microseconds. data_version_us: Library::DataVersion() on a read-only "
               "watcher connection, nothing committed between calls (the per-request check of "
               "Service::Impl::Index, for search, synth and blend); data_version_after_commit_us: "
               "the same check right after another connection committed (the commit not timed; "
               "the index reload that follows is bench upload's index_load_ms). Baselines: "
               "bare_data_version_exec_us and select_1_exec_us, sqlite3_exec on a raw "
               "connection; search_request_us and health_request_us (no check), whole requests "
               "on a keep-alive connection to an in-process service"}};
  out.update(*measured);
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace motionkb
