#include "api/library_import.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>

#include "db/group_path.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

enum class FileKind { kUnknown, kBvh, kGltf, kCsv };

FileKind KindOf(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".bvh") return FileKind::kBvh;
  if (ext == ".gltf" || ext == ".glb") return FileKind::kGltf;
  if (ext == ".csv") return FileKind::kCsv;
  return FileKind::kUnknown;
}

// The stored skeleton a CSV table animates: the named clip's, or the one stored skeleton
// that has every joint the table names.
Result<Skeleton> CsvSkeleton(Library& library, const std::string& path, const std::string& text,
                             const ImportOptions& options) {
  if (!options.csv_skeleton.empty()) {
    auto clip = library.FindClip(options.csv_skeleton);
    if (!clip.ok()) return Status::NotFound(path + ": " + clip.status().message());
    return library.GetSkeleton(clip->skeleton_id);
  }
  auto names = CsvJointNames(text, path);
  if (!names.ok()) return names.status();
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  std::vector<Skeleton> fitting;
  for (const SkeletonInfo& info : *skeletons) {
    auto skeleton = library.GetSkeleton(info.id);
    if (!skeleton.ok()) return skeleton.status();
    const bool fits = std::all_of(names->begin(), names->end(), [&](const std::string& name) {
      return skeleton->FindJoint(name) >= 0;
    });
    if (fits) fitting.push_back(std::move(skeleton).value());
  }
  if (fitting.size() == 1) return std::move(fitting.front());
  if (fitting.empty()) {
    return Status::NotFound(path + ": no stored skeleton has the joints this table names ('" +
                            names->front() + "', ...); import a clip of that skeleton first");
  }
  std::string ids;
  for (const Skeleton& skeleton : fitting)
    ids += (ids.empty() ? "#" : ", #") + std::to_string(skeleton.id);
  return Status::FailedPrecondition(path + ": " + std::to_string(fitting.size()) +
                                    " stored skeletons (" + ids +
                                    ") have this table's joints; name a clip of the right one "
                                    "(--skeleton CLIP)");
}

// The file's skeleton and clips, by extension.
Result<ImportedMotions> ReadMotionFile(Library& library, BvhReader& reader,
                                       const ImportOptions& options, const std::string& path) {
  switch (KindOf(path)) {
    case FileKind::kBvh: {
      auto motion = reader.ReadFile(path, options.bvh);
      if (!motion.ok()) return motion.status();
      ImportedMotions out;
      out.skeleton = std::move(motion->skeleton);
      out.clips.push_back(std::move(motion->clip));
      return out;
    }
    case FileKind::kGltf:
      return ReadGltfFile(path, options.gltf);
    case FileKind::kCsv: {
      auto text = ReadTextFile(path);
      if (!text.ok()) return text.status();
      auto skeleton = CsvSkeleton(library, path, *text, options);
      if (!skeleton.ok()) return skeleton.status();
      auto motion = ParseCsvTable(*text, path, *skeleton, options.csv);
      if (!motion.ok()) return motion.status();
      ImportedMotions out;
      out.skeleton = std::move(motion->skeleton);
      out.clips.push_back(std::move(motion->clip));
      return out;
    }
    case FileKind::kUnknown:
      break;
  }
  return Status::InvalidArgument(path +
                                 ": not a motion file this build can import (expected .bvh, "
                                 ".gltf, .glb or .csv)");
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
  auto motions = ReadMotionFile(library, reader, options, report.path);
  if (!motions.ok()) {
    report.error = motions.status().message();
    return;
  }
  report.notes = motions->notes;
  const std::string stem = fs::path(report.path).stem().string();
  std::optional<NameMatch> match;
  if (options.name_pattern) {
    match = options.name_pattern->Match(stem);
    if (!match) {
      report.error = report.path + ": file name '" + stem + "' does not match the pattern '" +
                     options.name_pattern->text() + "'";
      return;
    }
  }
  std::string group = options.group;
  if (match && !match->group.empty()) {
    group = group.empty() ? match->group : group + "/" + match->group;
  }
  std::vector<bool> unchanged(motions->clips.size(), false);
  for (size_t c = 0; c < motions->clips.size(); ++c) {
    Clip& clip = motions->clips[c];
    for (const auto& [key, value] : options.tags) clip.tags[key] = value;
    if (match) {
      // {name} names the clip of a one-clip file; several clips keep their own names.
      if (match->name && motions->clips.size() == 1) clip.name = *match->name;
      for (auto& [key, value] : match->tags) clip.tags[key] = value;
    }
    auto normalized = NormalizeGroupPath(group.empty() ? clip.group : group);
    if (!normalized.ok()) {
      report.error = report.path + ": " + normalized.status().message();
      return;
    }
    clip.group = *normalized;
    report.clips.push_back(clip.name);
    report.frames += clip.frame_count();
    if (!options.replace) {
      auto existing = library.FindClip(clip.name);
      unchanged[c] = existing.ok() && existing->content_hash == clip.content_hash &&
                     existing->group == clip.group;
    }
  }
  report.clip_name = motions->clips.front().name;
  report.group = motions->clips.front().group;
  if (std::all_of(unchanged.begin(), unchanged.end(), [](bool u) { return u; })) {
    report.ok = true;
    report.unchanged = true;
    return;
  }
  // A savepoint per file: a failure below leaves the library as it was before this file.
  auto savepoint = library.BeginSavepoint();
  if (!savepoint.ok()) {
    report.error = report.path + ": " + savepoint.status().message();
    return;
  }
  auto skeleton_id = library.PutSkeleton(motions->skeleton);
  if (!skeleton_id.ok()) {
    report.error = report.path + ": " + skeleton_id.status().message();
    return;
  }
  for (size_t c = 0; c < motions->clips.size(); ++c) {
    if (unchanged[c]) continue;
    Clip& clip = motions->clips[c];
    clip.skeleton_id = *skeleton_id;
    auto clip_id = library.PutClip(clip, {.replace = options.replace});
    if (!clip_id.ok()) {
      report.error = report.path + ": " + clip_id.status().message();
      return;
    }
    ++report.written;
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
        const FileKind kind = KindOf(it->path());
        if (it->is_regular_file(ec) && (kind == FileKind::kBvh || kind == FileKind::kGltf)) {
          found.push_back(it->path().string());
        }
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
        report.clips += file.written;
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
