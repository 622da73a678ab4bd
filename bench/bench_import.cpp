#include "bench/bench_import.h"

#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/library_import.h"
#include "base/file_bytes.h"
#include "base/json_text.h"
#include "base/statistics.h"
#include "importers/bvh_reader.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The baseline: split on white space and run std::from_chars on every token, the floor
// cost of reading the numbers at all.
double FromCharsLoop(const std::vector<std::string>& texts, double* sink) {
  const auto start = Clock::now();
  double sum = 0.0;
  for (const std::string& text : texts) {
    const char* p = text.data();
    const char* end = p + text.size();
    while (p < end) {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
      float value = 0.0f;
      auto [next, ec] = std::from_chars(p, end, value);
      if (ec == std::errc()) {
        sum += value;
        p = next;
      } else {
        while (p < end && !(*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
      }
    }
  }
  *sink += sum;
  return SecondsSince(start);
}

nlohmann::json Throughput(double seconds, int64_t bytes, int64_t frames) {
  return {{"seconds", seconds},
          {"mb_per_s", bytes / seconds / 1e6},
          {"frames_per_s", frames / seconds}};
}

}  // namespace

int RunImportBenchmark(const BenchImportArgs& args) {
  const std::vector<std::string> files = CollectMotionFiles({args.dir});
  std::vector<std::string> texts;
  int64_t bytes = 0;
  for (const std::string& file : files) {
    auto text = ReadFileBytes(file);
    if (!text.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", text.status().message().c_str());
      return 1;
    }
    texts.push_back(std::move(text).value());
    bytes += static_cast<int64_t>(texts.back().size());
  }
  if (texts.empty()) {
    std::fprintf(stderr, "motionkb: no .bvh files in %s\n", args.dir.c_str());
    return 1;
  }

  double sink = 0.0;
  std::vector<double> baseline, parse, store;
  int64_t frames = 0;
  BvhReader reader;
  for (int run = 0; run < args.repeat; ++run) {
    baseline.push_back(FromCharsLoop(texts, &sink));

    int64_t run_frames = 0;
    const auto start = Clock::now();
    for (size_t i = 0; i < texts.size(); ++i) {
      auto motion = reader.Parse(texts[i], files[i]);
      if (!motion.ok()) {
        std::fprintf(stderr, "motionkb: %s\n", motion.status().message().c_str());
        return 1;
      }
      run_frames += motion->clip.frame_count();
    }
    parse.push_back(SecondsSince(start));
    frames = run_frames;

    // A fresh library file each run, in a temporary folder.
    const fs::path folder =
        fs::temp_directory_path() /
        ("motionkb-bench-" + std::to_string(::getpid()) + "-" + std::to_string(run));
    fs::create_directories(folder);
    const auto store_start = Clock::now();
    {
      auto library = Library::Open((folder / "bench.mkb").string());
      if (!library.ok()) {
        std::fprintf(stderr, "motionkb: %s\n", library.status().message().c_str());
        return 1;
      }
      const ImportReport report = ImportMotionFiles(**library, files, {});
      if (!report.ok()) {
        std::fprintf(stderr, "motionkb: import failed (%d files)\n", report.failed);
        return 1;
      }
    }
    store.push_back(SecondsSince(store_start));
    fs::remove_all(folder);
  }

  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  nlohmann::json out = {
      {"benchmark", "import"},
      {"input", {{"dir", args.dir}, {"files", files.size()}, {"bytes", bytes}, {"frames", frames}}},
      {"runs", args.repeat},
      {"statistic", "median"},
      {"baseline_from_chars_loop", Throughput(Median(baseline), bytes, frames)},
      {"parse_only", Throughput(Median(parse), bytes, frames)},
      {"parse_and_store", Throughput(Median(store), bytes, frames)},
      {"peak_rss_bytes", static_cast<int64_t>(usage.ru_maxrss) * 1024},
      {"checksum", sink}};
  std::cout << JsonText(out, 2) << '\n';
  return 0;
}

}  // namespace motionkb
