#include "bench/bench_upload.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "base/statistics.h"
#include "bench/bench_search.h"
#include "db/clip_index.h"
#include "db/library.h"

namespace motionkb {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double Millis(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A walking point: the synthetic library's one-joint skeleton, moving 4 cm per frame.
Clip UploadClip(int64_t skeleton_id, int frames, int number) {
  Clip clip;
  clip.name = "upload-" + std::to_string(number);
  clip.group = "uploads";
  clip.skeleton_id = skeleton_id;
  clip.joint_count = 1;
  clip.fps = 30.0;
  for (int f = 0; f < frames; ++f) {
    clip.root_positions.emplace_back(0.0f, 0.9f, 0.04f * static_cast<float>(f));
    clip.rotations.emplace_back(1.0f, 0.0f, 0.0f, 0.0f);
  }
  clip.tags["style"] = "bench";
  return clip;
}

// One library size: the three medians.
Result<json> MeasureSize(const std::filesystem::path& folder, int clips,
                         const BenchUploadArgs& args) {
  const std::string path = (folder / ("upload-" + std::to_string(clips) + ".mkb")).string();
  auto opened = Library::Open(path);
  if (!opened.ok()) return opened.status();
  Library& library = **opened;
  MOTIONKB_RETURN_IF_ERROR(MakeSyntheticLibrary(library, clips * 10));
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  const int64_t skeleton_id = skeletons->front().id;
  auto skeleton = library.GetSkeleton(skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  auto counts = library.Counts();
  if (!counts.ok()) return counts.status();

  std::vector<double> write_ms, load_ms;
  size_t entries = 0;
  for (int i = 0; i < args.repeat; ++i) {
    const Clip clip = UploadClip(skeleton_id, args.frames, i);
    // What POST /v1/clips does under the writer lock (Service::Impl::PostClip).
    auto start = Clock::now();
    auto transaction = library.BeginTransaction();
    if (!transaction.ok()) return transaction.status();
    auto stored = library.PutSkeleton(*skeleton);
    if (!stored.ok()) return stored.status();
    auto id = library.PutClip(clip);
    if (!id.ok()) return id.status();
    auto info = library.GetClipInfo(*id);
    if (!info.ok()) return info.status();
    MOTIONKB_RETURN_IF_ERROR(transaction->Commit());
    write_ms.push_back(Millis(start));
    // The reload that followed every write.
    start = Clock::now();
    auto index = ClipIndex::Load(library);
    if (!index.ok()) return index.status();
    load_ms.push_back(Millis(start));
    entries = index->entry_count();
  }
  std::vector<double> eager_ms(write_ms.size());
  for (size_t i = 0; i < write_ms.size(); ++i) eager_ms[i] = write_ms[i] + load_ms[i];
  return json{{"clips", counts->clips},
              {"index_entries", entries},
              {"write_ms", Median(write_ms)},
              {"index_load_ms", Median(load_ms)},
              {"upload_reload_after_each_write_ms", Median(eager_ms)},
              {"upload_lazy_index_ms", Median(write_ms)}};
}

}  // namespace

int RunUploadBenchmark(const BenchUploadArgs& args) {
  char pattern[] = "/tmp/motionkb-bench-upload-XXXXXX";
  const char* made = mkdtemp(pattern);
  if (made == nullptr) {
    std::fprintf(stderr, "motionkb: cannot make a temporary folder\n");
    return 1;
  }
  const std::filesystem::path folder(made);
  json sizes = json::array();
  int code = 0;
  for (int clips : args.clips) {
    auto measured = MeasureSize(folder, clips, args);
    if (!measured.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", measured.status().message().c_str());
      code = 1;
      break;
    }
    sizes.push_back(std::move(measured).value());
  }
  std::error_code ec;
  std::filesystem::remove_all(folder, ec);
  if (code != 0) return code;
  std::cout << json{{"benchmark", "upload"},
                    {"repeat", args.repeat},
                    {"frames_per_upload", args.frames},
                    {"note",
                     "medians in ms; write_ms (transaction, skeleton, clip and its analysis, "
                     "record, commit) is the baseline; upload_reload_after_each_write_ms is "
                     "the service before (write + ClipIndex::Load), upload_lazy_index_ms after "
                     "(the write; the next search pays index_load_ms once)"},
                    {"sizes", std::move(sizes)}}
                   .dump(2)
            << '\n';
  return 0;
}

}  // namespace motionkb
