// The service's own routes: GET /v1/health, /v1/openapi.json and /v1/stats.

#include <chrono>
#include <ctime>
#include <filesystem>
#include <mutex>

#include "api/service/responses.h"
#include "api/service/server_internal.h"

namespace motionkb {

using nlohmann::json;

namespace fs = std::filesystem;

Problem Service::Impl::Health(Call& call) {  // NOLINT(readability-make-member-function-const)
  SendJson(call.res,
           {{"status", "ok"},
            {"service", "motionkb"},
            {"schema_version", writer_->schema_version()},
            {"uptime_seconds",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()}});
  return {};
}

Problem Service::Impl::OpenApi(Call& call) {
  SetBody(call.res, std::string(OpenApiDocument()), "application/json");
  return {};
}

Problem Service::Impl::Stats(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto counts = snapshot->Counts();
  if (!counts.ok()) return FromStatus(counts.status());
  std::error_code ec;
  const auto file_bytes = fs::file_size(options_.library, ec);
  const auto wal_bytes = fs::file_size(options_.library + "-wal", ec);
  json by_route = json::object();
  uint64_t total = 0;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    for (const auto& [label, statuses] : counts_) {
      json entry = json::object();
      for (const auto& [status, n] : statuses) entry[std::to_string(status)] = n;
      by_route[label] = std::move(entry);
    }
    total = requests_total_;
  }
  SendJson(
      call.res,
      {{"uptime_seconds",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()},
       {"started_at",
        [&] {
          const auto t = std::chrono::system_clock::to_time_t(started_wall_);
          char text[32];
          std::tm tm{};
          gmtime_r(&t, &tm);
          std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
          return std::string(text);
        }()},
       {"library",
        {{"path", options_.library},
         {"bytes", ec ? 0 : file_bytes},
         {"wal_bytes", fs::exists(options_.library + "-wal") ? wal_bytes : 0},
         {"schema_version", writer_->schema_version()},
         {"clips", counts->clips},
         {"groups", counts->groups},
         {"skeletons", counts->skeletons},
         {"frames", counts->frames},
         {"frame_bytes", counts->frame_bytes}}},
       {"requests", {{"total", total}, {"in_flight", in_flight_.load()}, {"by_route", by_route}}}});
  return {};
}

}  // namespace motionkb
