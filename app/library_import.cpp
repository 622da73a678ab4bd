#include "app/library_import.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>

#include "app/skeleton_reference.h"
#include "base/file_bytes.h"
#include "base/utf8.h"
#include "importers/json_clip.h"
#include "motion/group_path.h"
#include "motion/keyframe_clip.h"
#include "motion/names.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

enum class FileKind { kUnknown, kBvh, kGltf, kCsv, kJson };

FileKind KindOf(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".bvh") return FileKind::kBvh;
  if (ext == ".gltf" || ext == ".glb") return FileKind::kGltf;
  if (ext == ".csv") return FileKind::kCsv;
  if (ext == ".json") return FileKind::kJson;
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

// What a file holds: its skeleton and clips, and for clips baked from authored keys (JSON
// keyframe documents) those keys, to be stored with them.
// A glTF file of several characters holds several skeletons: motions.skeleton and `others`;
// skeleton_of says whose each clip is.
struct FileMotions {
  ImportedMotions motions;
  std::vector<std::optional<KeyframeClip>> keys;  // parallel to motions.clips
  bool unit_detected = false;                     // a BVH file's unit came from GuessUnit
  std::vector<Skeleton> others;
  // Parallel to motions.clips: 0 for motions.skeleton, k + 1 for others[k]; empty: all 0.
  std::vector<int> skeleton_of;
};

FileMotions OneClip(Skeleton skeleton, Clip clip) {
  FileMotions out;
  out.motions.skeleton = std::move(skeleton);
  out.motions.clips.push_back(std::move(clip));
  out.keys.resize(1);
  return out;
}

Result<FileMotions> ReadJsonFile(Library& library, const std::string& path,
                                 const ImportOptions& options) {
  auto document = ReadJsonClipFile(
      path,
      [&](const std::string& reference) {
        return ResolveSkeletonReference(library, reference,
                                        SkeletonFileRoots{path, options.skeleton_dir});
      },
      options.work);
  if (!document.ok()) return document.status();
  if (document->clip) return OneClip(std::move(document->skeleton), std::move(*document->clip));
  auto baked = BakeKeyframeClip(*document->keys, document->skeleton);
  if (!baked.ok()) return Status(baked.status().code(), path + ": " + baked.status().message());
  baked->source_file = document->source_file;
  baked->content_hash = document->content_hash;
  FileMotions out = OneClip(std::move(document->skeleton), std::move(baked).value());
  out.keys[0] = std::move(*document->keys);
  return out;
}

// The file's skeleton and clips, by extension.
Result<FileMotions> ReadMotionFile(Library& library, BvhReader& reader,
                                   const ImportOptions& options, const std::string& path) {
  switch (KindOf(path)) {
    case FileKind::kBvh: {
      BvhImportOptions bvh = options.bvh;
      bvh.limits = options.work;
      auto motion = reader.ReadFile(path, bvh);
      if (!motion.ok()) return motion.status();
      FileMotions out = OneClip(std::move(motion->skeleton), std::move(motion->clip));
      out.motions.notes = std::move(motion->notes);
      out.unit_detected = motion->scale_detected;
      return out;
    }
    case FileKind::kGltf: {
      GltfImportOptions gltf = options.gltf;
      gltf.limits = options.work;
      auto characters = ReadGltfCharacters(path, gltf);
      if (!characters.ok()) return characters.status();
      FileMotions out;
      out.motions = std::move(characters->front());
      out.skeleton_of.assign(out.motions.clips.size(), 0);
      for (size_t k = 1; k < characters->size(); ++k) {
        ImportedMotions& more = (*characters)[k];
        out.others.push_back(std::move(more.skeleton));
        for (Clip& clip : more.clips) {
          out.motions.clips.push_back(std::move(clip));
          out.skeleton_of.push_back(static_cast<int>(k));
        }
      }
      out.keys.resize(out.motions.clips.size());
      return out;
    }
    case FileKind::kCsv: {
      auto text = ReadFileBytes(path);
      if (!text.ok()) return text.status();
      auto skeleton = CsvSkeleton(library, path, *text, options);
      if (!skeleton.ok()) return skeleton.status();
      CsvImportOptions csv = options.csv;
      csv.limits = options.work;
      auto motion = ParseCsvTable(*text, path, *skeleton, csv);
      if (!motion.ok()) return motion.status();
      return OneClip(std::move(motion->skeleton), std::move(motion->clip));
    }
    case FileKind::kJson:
      return ReadJsonFile(library, path, options);
    case FileKind::kUnknown:
      break;
  }
  return Status::InvalidArgument(path +
                                 ": not a motion file this build can import (expected .bvh, "
                                 ".gltf, .glb, .csv or .json)");
}

// Applies options.limits to every clip to be written (not the `unchanged` ones) against its
// stored skeleton's limits (`stored`: motions.skeleton's record, then those of `others`), filling
// the report's limit fields; an error (kReject) names the clip, joint, frame and angle.
Status ApplyLimits(const ImportOptions& options, const std::vector<Skeleton>& stored,
                   const std::vector<bool>& unchanged, FileMotions& file, FileReport& report) {
  for (size_t c = 0; c < file.motions.clips.size(); ++c) {
    if (unchanged[c]) continue;
    Clip& clip = file.motions.clips[c];
    const Skeleton& skeleton = stored[file.skeleton_of.empty() ? 0 : file.skeleton_of[c]];
    Status applied = ApplyLimitsToClip(options.limits, skeleton, clip, file.keys[c], report);
    if (!applied.ok()) {
      return Status(applied.code(), "clip '" + clip.name + "': " + applied.message());
    }
  }
  return Status::Ok();
}

// "a/b" and "c" joined as "a/b/c"; empty parts left out.
std::string JoinGroups(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + "/" + b;
}

// Names the file's clips by the rule of ImportOptions::name: `name`, else a {name} capture, else
// the file's stem for a one-clip file; a several-clip file keeps its clips' names; then the
// prefix. A name the file stored and the rule replaced is said in a note.
Status NameClips(const ImportOptions& options, const std::string& stem,
                 const std::optional<NameMatch>& match, std::vector<Clip>& clips,
                 std::vector<std::string>& notes) {
  if (!options.name.empty() && clips.size() != 1) {
    return Status::InvalidArgument("the file holds " + std::to_string(clips.size()) +
                                   " clips and a name ('" + options.name +
                                   "') names one; use a prefix to tell them apart");
  }
  if (clips.size() == 1) {
    Clip& clip = clips.front();
    std::string name = stem;
    if (!options.name.empty()) {
      name = options.name;
    } else if (match && match->name) {
      name = *match->name;
    } else if (!clip.name.empty() && clip.name != stem) {
      // A JSON document's or glTF animation's own name: the file's name wins, as for BVH, so
      // that copies of one clip under several file names import as several clips.
      notes.push_back("the file names its clip '" + clip.name + "'; it is named '" + stem +
                      "' after the file (a name given to the import chooses another)");
    }
    clip.name = std::move(name);
  }
  if (!options.prefix.empty()) {
    for (Clip& clip : clips) {
      std::string prefixed = options.prefix + clip.name;
      if (Status valid = CheckClipName(prefixed); !valid.ok()) {
        return Status::InvalidArgument("the prefix '" + options.prefix + "' makes the clip name '" +
                                       clip.name + "' invalid: " + valid.message());
      }
      clip.name = std::move(prefixed);
    }
  }
  return Status::Ok();
}

// Names that came from the file system need not be UTF-8 (base/utf8.h): read as Latin-1 where
// they are not, as the library's text rule says.
void FileNamesAsUtf8(FileMotions& file) {
  file.motions.skeleton.name = Utf8FromLatin1Bytes(file.motions.skeleton.name);
  for (Skeleton& other : file.others) other.name = Utf8FromLatin1Bytes(other.name);
  for (Clip& clip : file.motions.clips) {
    clip.name = Utf8FromLatin1Bytes(clip.name);
    clip.source_file = Utf8FromLatin1Bytes(clip.source_file);
  }
}

// Gives the file's named clips their tags (the options', then the name pattern's) and group
// (`group`, else the clip's own), listing them in the report; `unchanged` marks those the
// library already holds with the same content and group (never with options.replace). Authored
// keys carry the clip's final name, group and tags too.
Status PlaceClips(Library& library, const ImportOptions& options, const std::string& group,
                  const std::optional<NameMatch>& match, FileMotions& file, FileReport& report,
                  std::vector<bool>& unchanged) {
  std::vector<Clip>& clips = file.motions.clips;
  unchanged.assign(clips.size(), false);
  for (size_t c = 0; c < clips.size(); ++c) {
    Clip& clip = clips[c];
    for (const auto& [key, value] : options.tags) clip.tags[key] = value;
    if (match) {
      for (auto& [key, value] : match->tags) clip.tags[key] = value;
    }
    auto normalized = NormalizeGroupPath(group.empty() ? clip.group : group);
    if (!normalized.ok()) return normalized.status();
    clip.group = *normalized;
    report.clips.push_back(clip.name);
    report.frames += clip.frame_count();
    if (!options.replace) {
      auto existing = library.FindClip(clip.name);
      unchanged[c] = existing.ok() && existing->content_hash == clip.content_hash &&
                     existing->group == clip.group;
    }
  }
  for (size_t c = 0; c < clips.size(); ++c) {
    if (!file.keys[c]) continue;
    const Clip& clip = clips[c];
    KeyframeClip& keys = *file.keys[c];
    keys.name = clip.name;
    keys.group = clip.group;
    keys.tags = clip.tags;
    keys.description = clip.description;
    keys.source_file = clip.source_file;
    keys.content_hash = clip.content_hash;
  }
  return Status::Ok();
}

// Stores the file's skeletons and its clips that are not `unchanged`, the joint limits applied,
// in a savepoint of its own: on an error the library is as it was before this file.
Status StoreFile(Library& library, const ImportOptions& options, const std::vector<bool>& unchanged,
                 FileMotions& file, FileReport& report) {
  auto savepoint = library.BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  // Each skeleton's record; the stored record's limits rule (a skeleton stored before may have
  // had limits set).
  std::vector<Skeleton> stored;
  for (size_t k = 0; k <= file.others.size(); ++k) {
    auto skeleton_id = library.PutSkeleton(k == 0 ? file.motions.skeleton : file.others[k - 1]);
    if (!skeleton_id.ok()) return skeleton_id.status();
    auto record = library.GetSkeleton(*skeleton_id);
    if (!record.ok()) return record.status();
    stored.push_back(std::move(record).value());
  }
  MOTIONKB_RETURN_IF_ERROR(ApplyLimits(options, stored, unchanged, file, report));
  for (size_t c = 0; c < file.motions.clips.size(); ++c) {
    if (unchanged[c]) continue;
    Clip& clip = file.motions.clips[c];
    const int64_t skeleton_id = stored[file.skeleton_of.empty() ? 0 : file.skeleton_of[c]].id;
    clip.skeleton_id = skeleton_id;
    Result<int64_t> clip_id = int64_t{0};
    if (file.keys[c]) {
      file.keys[c]->skeleton_id = skeleton_id;
      clip_id = library.PutKeyframeClip(*file.keys[c], {.replace = options.replace});
    } else {
      clip_id = library.PutClip(clip, {.replace = options.replace});
    }
    if (!clip_id.ok()) return clip_id.status();
    ++report.written;
  }
  return savepoint->Release();
}

// Reads, names and stores one file inside the caller's transaction.
void ImportOne(Library& library, BvhReader& reader, const ImportOptions& options,
               const MotionFile& found, FileReport& report) {
  std::error_code ec;
  report.bytes = static_cast<int64_t>(fs::file_size(report.path, ec));
  if (ec) {
    report.bytes = 0;
    report.error = report.path + ": " + ec.message();
    return;
  }
  if (KindOf(report.path) == FileKind::kJson && report.path.ends_with(".skeleton.json")) {
    // Named with the clips that refer to it (import data/*.json): not a clip, nothing to store.
    report.ok = true;
    report.skipped =
        "a skeleton document, not a clip (clip documents that name it use it; motionkb "
        "limits --from applies its limits)";
    report.notes.push_back(report.skipped);
    return;
  }
  auto file = ReadMotionFile(library, reader, options, report.path);
  if (!file.ok()) {
    report.error = file.status().message();
    return;
  }
  ImportedMotions* motions = &file->motions;
  report.notes = motions->notes;
  report.unit_scale = motions->skeleton.unit_scale;
  report.unit = UnitName(report.unit_scale);
  report.unit_detected = file->unit_detected;
  FileNamesAsUtf8(*file);
  const std::string stem = Utf8FromLatin1Bytes(fs::path(report.path).stem().string());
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
  if (options.group_from_path) group = JoinGroups(group, Utf8FromLatin1Bytes(found.folder));
  if (match) group = JoinGroups(group, match->group);
  if (Status named = NameClips(options, stem, match, motions->clips, report.notes); !named.ok()) {
    report.error = report.path + ": " + named.message();
    return;
  }
  std::vector<bool> unchanged;
  if (Status placed = PlaceClips(library, options, group, match, *file, report, unchanged);
      !placed.ok()) {
    report.error = report.path + ": " + placed.message();
    return;
  }
  report.clip_name = motions->clips.front().name;
  report.group = motions->clips.front().group;
  if (std::all_of(unchanged.begin(), unchanged.end(), [](bool u) { return u; })) {
    report.ok = true;
    report.unchanged = true;
    return;
  }
  if (Status stored = StoreFile(library, options, unchanged, *file, report); !stored.ok()) {
    report.error = report.path + ": " + stored.message();
    return;
  }
  report.ok = true;
}

}  // namespace

namespace {

// Why a folder search passes over a file of this kind.
std::string SkipReason(FileKind kind) {
  switch (kind) {
    case FileKind::kCsv:
    case FileKind::kJson:
      return "a CSV or JSON file found in a folder: imported only when named (motion folders "
             "hold other JSON and CSV)";
    case FileKind::kUnknown:
      return "not a motion file (.bvh, .gltf, .glb)";
    case FileKind::kBvh:
    case FileKind::kGltf:
      break;
  }
  return "";
}

}  // namespace

MotionFileList FindMotionFiles(const std::vector<std::string>& paths) {
  MotionFileList out;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!fs::is_directory(path, ec)) {
      out.files.push_back({.path = path, .in_folder = false, .folder = ""});
      continue;
    }
    MotionFileList found;
    for (auto it = fs::recursive_directory_iterator(path, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      std::error_code type_ec;
      if (!it->is_regular_file(type_ec)) continue;  // folders, devices, dangling links
      const FileKind kind = KindOf(it->path());
      if (kind == FileKind::kBvh || kind == FileKind::kGltf) {
        const fs::path folder = it->path().parent_path().lexically_relative(path);
        found.files.push_back({.path = it->path().string(),
                               .in_folder = true,
                               .folder = folder == "." ? "" : folder.generic_string()});
      } else {
        found.skipped.push_back({it->path().string(), SkipReason(kind)});
      }
    }
    if (ec) {
      out.files.push_back(
          {.path = path, .in_folder = false, .folder = ""});  // reported as a failure when imported
      continue;
    }
    std::sort(found.files.begin(), found.files.end(),
              [](const MotionFile& a, const MotionFile& b) { return a.path < b.path; });
    std::sort(found.skipped.begin(), found.skipped.end(),
              [](const SkippedFile& a, const SkippedFile& b) { return a.path < b.path; });
    out.files.insert(out.files.end(), found.files.begin(), found.files.end());
    out.skipped.insert(out.skipped.end(), found.skipped.begin(), found.skipped.end());
  }
  return out;
}

std::vector<std::string> CollectMotionFiles(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (MotionFile& file : FindMotionFiles(paths).files) files.push_back(std::move(file.path));
  return files;
}

Status ValidateImport(const ImportOptions& options, const std::vector<MotionFile>& files) {
  if (!options.name.empty()) {
    if (Status valid = CheckClipName(options.name); !valid.ok()) {
      return Status::InvalidArgument("the name given: " + valid.message());
    }
    if (files.size() != 1) {
      return Status::InvalidArgument(
          "a name ('" + options.name + "') names the clip of one file, and this import has " +
          std::to_string(files.size()) + " files; use a prefix to tell them apart");
    }
    if (files.front().in_folder) {
      return Status::InvalidArgument("a name ('" + options.name +
                                     "') names the clip of one file, and " + files.front().path +
                                     " was found in a folder; use a prefix for folders");
    }
  }
  if (!options.prefix.empty()) {
    // The prefix is the start of every name: it must be a valid start of one ("#" names ids).
    if (Status valid = CheckClipName(options.prefix + "x"); !valid.ok()) {
      return Status::InvalidArgument("the prefix '" + options.prefix +
                                     "' cannot start a clip name: " + valid.message());
    }
  }
  return Status::Ok();
}

ImportReport ImportMotionFiles(Library& library, const std::vector<std::string>& files,
                               const ImportOptions& options, const ImportProgress& progress) {
  MotionFileList list;
  for (const std::string& file : files)
    list.files.push_back({.path = file, .in_folder = false, .folder = ""});
  return ImportMotionFiles(library, list, options, progress);
}

ImportReport ImportMotionFiles(Library& library, const MotionFileList& list,
                               const ImportOptions& options, const ImportProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<MotionFile>& files = list.files;
  ImportReport report;
  report.skipped = list.skipped;
  if (Status valid = ValidateImport(options, files); !valid.ok()) {
    report.commit_status = valid;
    return report;
  }
  int64_t bytes_total = 0;
  for (const MotionFile& file : files) {
    std::error_code ec;
    const auto size = fs::file_size(file.path, ec);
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
    file.path = files[i].path;
    ImportOne(library, reader, options, files[i], file);
    report.bytes += file.bytes;
    if (file.ok) report.bytes_read += file.bytes;
    if (file.ok && !file.skipped.empty()) {
      report.skipped.push_back({file.path, file.skipped});
    } else if (file.ok) {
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
    // Disk full, an I/O error: SQLite rolled the run's transaction back (or may have), so the
    // files before this one are gone too, and the run cannot go on storing: it stops here.
    if (Status broken = transaction->status(); !broken.ok()) {
      report.stopped_early = i + 1 < files.size();
      report.commit_status =
          Status(broken.code(), "the run stopped at file " + std::to_string(i + 1) + " of " +
                                    std::to_string(files.size()) + " (" + files[i].path +
                                    "): " + broken.message() +
                                    "; SQLite rolled back the run's transaction");
      (void)transaction->Commit();  // rolls back: the transaction is broken
      break;
    }
    if (!report.files.back().ok && options.stop_on_error) {
      report.stopped_early = i + 1 < files.size();
      break;
    }
  }
  if (report.commit_status.ok()) report.commit_status = transaction->Commit();
  if (!report.commit_status.ok()) {
    report.clips = 0;
    report.frames = 0;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

Status ApplyLimitsToClip(LimitPolicy policy, const Skeleton& stored, Clip& clip,
                         std::optional<KeyframeClip>& keys, FileReport& report,
                         LimitReport* limits_out) {
  LimitReport limits;
  Status applied = ApplyLimitPolicy(policy, stored, &clip, &limits);
  if (limits_out != nullptr) *limits_out = limits;
  if (!applied.ok() || limits.ok()) return applied;
  if (report.limit_violations == 0 && !limits.listed.empty()) {
    report.first_violation =
        "clip '" + clip.name + "': " + DescribeViolation(stored, limits.listed.front());
  }
  report.limit_violations += limits.violations;
  if (policy != LimitPolicy::kClamp) return Status::Ok();
  report.clamped = true;
  if (!keys) return Status::Ok();
  // Keyframe clips keep their keys: the keys are clamped, and the bake clamps whatever the
  // curves between them still overshoot (KeyframeClip::clamp_to_limits), so the stored keys
  // re-bake to the stored frames.
  KeyframeClip clamped_keys = *keys;
  const int changed = ClampKeysToLimits(stored, clamped_keys);
  auto baked = BakeKeyframeClip(clamped_keys, stored);
  if (baked.ok()) {
    clip.rotations = std::move(baked->rotations);
    clip.root_positions = std::move(baked->root_positions);
    *keys = std::move(clamped_keys);
    report.notes.push_back("clip '" + clip.name + "': " + std::to_string(changed) +
                           " keys clamped into their joint limits; baked frames are clamped too");
  } else {
    // The clamped keys make no curve (say two of them now a half turn apart): the clamped
    // frames are stored without keys.
    keys.reset();
    report.notes.push_back("clip '" + clip.name +
                           "': clamped into its joint limits, but its clamped keys do not bake (" +
                           baked.status().message() +
                           "), so it is stored as dense frames without its keys");
  }
  return Status::Ok();
}

}  // namespace motionkb
