#include "api/library_import.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>

#include "db/group_path.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

bool IsBvh(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".bvh";
}

// Reads, names and stores one file inside the caller's transaction.
void ImportOne(Library& library, BvhReader& reader, const ImportOptions& options,
               FileReport& report) {
  std::error_code ec;
  report.bytes = static_cast<int64_t>(fs::file_size(report.path, ec));
  if (ec) {
    report.bytes = 0;
    report.error = report.path + ": " + ec.message();
    return;
  }
  if (!IsBvh(report.path)) {
    report.error = report.path + ": not a motion file this build can import (expected .bvh)";
    return;
  }
  auto motion = reader.ReadFile(report.path, options.bvh);
  if (!motion.ok()) {
    report.error = motion.status().message();
    return;
  }
  Clip& clip = motion->clip;
  std::string group = options.group;
  for (const auto& [key, value] : options.tags) clip.tags[key] = value;
  if (options.name_pattern) {
    auto match = options.name_pattern->Match(clip.name);
    if (!match) {
      report.error = report.path + ": file name '" + clip.name + "' does not match the pattern '" +
                     options.name_pattern->text() + "'";
      return;
    }
    if (!match->group.empty()) group = group.empty() ? match->group : group + "/" + match->group;
    if (match->name) clip.name = *match->name;
    for (auto& [key, value] : match->tags) clip.tags[key] = value;
  }
  auto normalized = NormalizeGroupPath(group);
  if (!normalized.ok()) {
    report.error = report.path + ": " + normalized.status().message();
    return;
  }
  clip.group = *normalized;
  report.clip_name = clip.name;
  report.group = clip.group;
  report.frames = clip.frame_count();

  if (!options.replace) {
    auto existing = library.FindClip(clip.name);
    if (existing.ok() && existing->content_hash == clip.content_hash &&
        existing->group == clip.group) {
      report.ok = true;
      report.unchanged = true;
      return;
    }
  }
  // A savepoint per file: a failure below leaves the library as it was before this file.
  auto savepoint = library.BeginSavepoint();
  if (!savepoint.ok()) {
    report.error = report.path + ": " + savepoint.status().message();
    return;
  }
  auto skeleton_id = library.PutSkeleton(motion->skeleton);
  if (!skeleton_id.ok()) {
    report.error = report.path + ": " + skeleton_id.status().message();
    return;
  }
  clip.skeleton_id = *skeleton_id;
  auto clip_id = library.PutClip(clip, {.replace = options.replace});
  if (!clip_id.ok()) {
    report.error = report.path + ": " + clip_id.status().message();
    return;
  }
  Status released = savepoint->Release();
  if (!released.ok()) {
    report.error = report.path + ": " + released.message();
    return;
  }
  report.ok = true;
}

}  // namespace

std::vector<std::string> CollectMotionFiles(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(path, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec) && IsBvh(it->path())) found.push_back(it->path().string());
      }
      if (ec) {
        files.push_back(path);  // reported as a failure when imported
        continue;
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(path);
    }
  }
  return files;
}

ImportReport ImportMotionFiles(Library& library, const std::vector<std::string>& files,
                               const ImportOptions& options, const ImportProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  ImportReport report;
  int64_t bytes_total = 0;
  for (const std::string& file : files) {
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (!ec) bytes_total += static_cast<int64_t>(size);
  }
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) {
    report.commit_status = transaction.status();
    return report;
  }
  BvhReader reader;  // one reader: its buffers are reused across files
  for (size_t i = 0; i < files.size(); ++i) {
    FileReport file;
    file.path = files[i];
    ImportOne(library, reader, options, file);
    report.bytes += file.bytes;
    if (file.ok) {
      if (file.unchanged) {
        ++report.unchanged;
      } else {
        ++report.clips;
        report.frames += file.frames;
      }
    } else {
      ++report.failed;
    }
    report.files.push_back(std::move(file));
    if (progress) progress(report.files.back(), i + 1, files.size(), report.bytes, bytes_total);
    if (!report.files.back().ok && options.stop_on_error) {
      report.stopped_early = i + 1 < files.size();
      break;
    }
  }
  report.commit_status = transaction->Commit();
  if (!report.commit_status.ok()) {
    report.clips = 0;
    report.frames = 0;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace motionkb
