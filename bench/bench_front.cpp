#include "bench/bench_front.h"

#include <httplib.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "api/service/server.h"
#include "bench/loopback_socket.h"
#include "db/library.h"
#include "importers/bvh_reader.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A three-joint walk of `frames` frames, its root at x = `marker` m.
std::string WalkBvh(int frames, double marker) {
  std::ostringstream text;
  text << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 90 0\n  CHANNELS 6 Xposition Yposition Zposition "
          "Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 20 0\n    CHANNELS 3 "
          "Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 60 0\n    }\n  }\n"
          "}\nMOTION\nFrames: "
       << frames << "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    text << marker * 100 << " 90 " << f * 4 << " 0 0 0 " << marker << " 0 0\n";
  }
  return text.str();
}

Status MakeLibrary(const std::string& path) {
  auto library = Library::Open(path);
  if (!library.ok()) return library.status();
  BvhReader reader;
  for (int i = 0; i < 20; ++i) {
    auto motion = reader.Parse(WalkBvh(120, i), "walk" + std::to_string(i) + ".bvh");
    if (!motion.ok()) return motion.status();
    auto skeleton = (*library)->PutSkeleton(motion->skeleton);
    if (!skeleton.ok()) return skeleton.status();
    motion->clip.skeleton_id = *skeleton;
    motion->clip.name = "walk" + std::to_string(i);
    auto stored = (*library)->PutClip(motion->clip);
    if (!stored.ok()) return stored.status();
  }
  return Status::Ok();
}

nlohmann::json Summary(std::vector<double> ms, int failures) {
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) {
    if (ms.empty()) return 0.0;
    return ms[std::min(ms.size() - 1, static_cast<size_t>(q * static_cast<double>(ms.size())))];
  };
  return {{"median_ms", at(0.5)},
          {"p99_ms", at(0.99)},
          {"max_ms", ms.empty() ? 0.0 : ms.back()},
          {"answered", ms.size()},
          {"failed", failures}};
}

// Probes on a fresh connection each, as a new client would come: health and search in turn.
nlohmann::json Probe(int port, int probes) {
  std::vector<double> health, search;
  int health_failed = 0, search_failed = 0;
  for (int i = 0; i < probes; ++i) {
    for (int kind = 0; kind < 2; ++kind) {
      httplib::Client client("127.0.0.1", port);
      client.set_keep_alive(false);
      client.set_read_timeout(30, 0);
      const auto start = Clock::now();
      auto res = kind == 0 ? client.Get("/v1/health")
                           : client.Post("/v1/search", R"({"limit": 10})", "application/json");
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      const bool ok = res && res->status == 200;
      if (kind == 0) {
        ok ? health.push_back(ms) : void(++health_failed);
      } else {
        ok ? search.push_back(ms) : void(++search_failed);
      }
    }
  }
  return {{"health", Summary(health, health_failed)}, {"search", Summary(search, search_failed)}};
}

}  // namespace

int RunSlowClientsBenchmark(const BenchSlowClientsArgs& args) {
  rlimit limit{};
  getrlimit(RLIMIT_NOFILE, &limit);
  limit.rlim_cur = limit.rlim_max;
  setrlimit(RLIMIT_NOFILE, &limit);
  if (limit.rlim_cur != RLIM_INFINITY &&
      limit.rlim_cur < static_cast<rlim_t>(args.clients) * 2 + 200) {
    std::fprintf(stderr, "motionkb: the open-file limit %llu is too low for %d clients\n",
                 static_cast<unsigned long long>(limit.rlim_cur), args.clients);
    return 1;
  }
  const fs::path dir =
      fs::temp_directory_path() / ("motionkb-bench-front-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string library = (dir / "bench.mkb").string();
  if (Status s = MakeLibrary(library); !s.ok()) {
    std::fprintf(stderr, "motionkb: %s\n", s.message().c_str());
    return 1;
  }
  ServiceOptions options;
  options.library = library;
  options.port = 0;
  options.threads = args.threads;
  options.open_reads = true;
  options.access_log = "off";
  options.limits.header_timeout = std::chrono::seconds(3600);
  options.limits.io_timeout = std::chrono::seconds(3600);
  options.limits.max_connections_per_client = args.clients + 100;
  auto service = Service::Create(options);
  if (!service.ok()) {
    std::fprintf(stderr, "motionkb: %s\n", service.status().message().c_str());
    return 1;
  }
  const int port = (*service)->port();
  std::thread server([&] { (void)(*service)->Run(); });

  nlohmann::json out = {{"clients", args.clients}, {"probes", args.probes}};
  Probe(port, 10);  // warm-up: reader connections, the index
  out["without_slow_clients"] = Probe(port, args.probes);

  std::vector<int> slow;
  for (int i = 0; i < args.clients; ++i) {
    const int fd = ConnectFromLoopback(port, "127.0.0.2");
    if (fd < 0) break;
    const std::string start = "GET /v1/health HTTP/1.1\r\nHost: x\r\n";
    (void)::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
    slow.push_back(fd);
  }
  out["slow_clients_open"] = slow.size();
  std::atomic<bool> done{false};
  std::thread drip([&] {
    // A header line from each every 2 s, spread over the 2 s.
    while (!done) {
      for (size_t i = 0; i < slow.size() && !done; ++i) {
        (void)::send(slow[i], "X-Drip: 1\r\n", 11, MSG_NOSIGNAL);
        if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  out["with_slow_clients"] = Probe(port, args.probes);
  done = true;
  drip.join();
  for (int fd : slow) ::close(fd);
  (*service)->Stop();
  server.join();
  service->reset();
  std::error_code ec;
  fs::remove_all(dir, ec);
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace motionkb
