#pragma once
// Importing motion files into a library: the one path the command line and the
// service use. The extension picks the reader: .bvh, .gltf/.glb (every animation becomes a
// clip), .csv (a joint-angle table of a stored skeleton) or .json (docs/json-clip.md: dense
// frames, or keys stored as an authored keyframe clip). Every clip is checked against its
// stored skeleton's joint limits (ImportOptions::limits). Each file is all-or-nothing, all
// its clips inside one savepoint; the whole run is one transaction, so other readers see
// either none of it or all the files that succeeded.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "db/library.h"
#include "importers/bvh_reader.h"
#include "importers/csv_table.h"
#include "importers/gltf_reader.h"
#include "importers/name_pattern.h"
#include "motion/joint_limits.h"
#include "motion/keyframe_clip.h"

namespace motionkb {

struct ImportOptions {
  // Group for every clip; a {group} capture goes below it. When both are empty, a clip keeps
  // the group its file names (glTF extras), else the top level.
  std::string group;
  std::optional<NamePattern> name_pattern;  // group, name and tags from the file name
  std::map<std::string, std::string> tags;  // added to every clip (pattern tags win)
  BvhImportOptions bvh;
  GltfImportOptions gltf;
  CsvImportOptions csv;
  // The skeleton CSV tables animate: that of this clip (a name or #id). "" picks the one
  // stored skeleton that has every joint the table names.
  std::string csv_skeleton;
  bool stop_on_error = false;  // stop at the first failed file (earlier files are kept)
  bool replace = false;        // replace clips of the same name instead of failing
  // Clips whose angles leave the stored skeleton's joint limits: kept and reported (the
  // default), clamped into range, or the file rejected (nothing of it stored).
  LimitPolicy limits = LimitPolicy::kReport;
  // The work one file may ask for (frames, fps, joints, keys): given to every reader,
  // replacing bvh.limits and gltf.limits (base/work_limits.h).
  WorkLimits work;
  // Besides the clip document's own folder, the one folder a skeleton reference may name a
  // file in ("" none): `import --skeleton-dir`.
  std::string skeleton_dir;
  // Clip names (docs/library-format.md, "Naming on import"): a file that holds one clip names
  // it after the file's stem (a {name} capture of name_pattern, or `name`, win), whatever name
  // the file stores; a file with several clips (glTF animations) keeps their stored names.
  // `name` is the clip name of an import of one file that holds one clip (`import --name`).
  std::string name;
  // Put before every clip name the rule gives (`import --prefix cmu_`: walk.bvh is cmu_walk).
  std::string prefix;
  // Keep a folder import's sub-folders: a file found in DIR/a/b/ goes to the group a/b below
  // `group`, and a {group} capture below that (`import --group-from-path`).
  bool group_from_path = false;
};

// One file to import, and where it was found.
struct MotionFile {
  std::string path;
  bool in_folder = false;  // found by searching a folder named to the import
  std::string folder;      // its folder relative to that one ("" at its top; generic '/')
};

// A file an import did not read, and why ("not a motion file", ...).
struct SkippedFile {
  std::string path;
  std::string reason;
};

// The files a folder search found and those it passed over.
struct MotionFileList {
  std::vector<MotionFile> files;
  std::vector<SkippedFile> skipped;
};

// What the options ask of these files that no file can satisfy: a name for several files or
// a folder (use a prefix), a name or prefix that cannot make a valid clip name. Checked by
// ImportMotionFiles before anything is read; front ends call it to refuse the request early.
Status ValidateImport(const ImportOptions& options, const std::vector<MotionFile>& files);

struct FileReport {
  std::string path;
  int64_t bytes = 0;
  bool ok = false;
  bool unchanged = false;          // the same name and content were already stored: nothing written
  std::string clip_name;           // the first clip's
  std::vector<std::string> clips;  // every clip the file holds (glTF: one per animation)
  std::string group;               // the first clip's
  int frames = 0;                  // over all its clips
  std::vector<std::string> notes;  // what the reader chose or ignored (glTF skins, tracks)
  // The source's length unit (the skeleton's unit_scale, metres per unit) and its name ("cm",
  // "CMU unit": importers/bvh_reader.h UnitName); unit_detected when a BVH file's unit was
  // chosen from its rest pose (GuessUnit) rather than given (--scale). glTF files are metres
  // (or what their extras say), JSON documents what their unit_scale says. With several
  // skeletons (a glTF file of several characters), the first's.
  std::string unit;
  float unit_scale = 1.0f;
  bool unit_detected = false;
  int written = 0;    // clips stored; the others were unchanged
  std::string error;  // the first error line when !ok
  // Joint angles outside the skeleton's limits, over the file's clips (before any clamping):
  // their count, and the first described ("clip 'walk': joint 'LeftLeg' frame 12: ...").
  int64_t limit_violations = 0;
  std::string first_violation;
  bool clamped = false;  // LimitPolicy::kClamp rewrote them
  // Why the file was read but holds nothing to store (a skeleton document); "" otherwise.
  // Such a file is ok and counted in ImportReport::skipped.
  std::string skipped;
};

// The joint-limit policy applied to one clip as import applies it, for every path that saves
// clips (import, the service's clip saves). `clip` holds the frames (a keyframe clip's baked
// against `stored`), `keys` the clip's keys or nullopt. Adds the clip's violations, the first
// one described, the clamped flag and notes to `report`; `limits` (optional) gets the check's
// own report. Under clamp a keyframe clip's keys are clamped and re-baked into `clip`
// (KeyframeClip::clamp_to_limits); keys that then do not bake are dropped (a note says so) and
// the clamped frames stand. Under reject the policy's error, `clip` and `keys` unchanged.
Status ApplyLimitsToClip(LimitPolicy policy, const Skeleton& stored, Clip& clip,
                         std::optional<KeyframeClip>& keys, FileReport& report,
                         LimitReport* limits = nullptr);

struct ImportReport {
  std::vector<FileReport> files;
  int clips = 0;  // clips written (a glTF file may write several)
  int unchanged = 0;
  int failed = 0;
  // Files not stored and not failed: those a folder search passed over (not motion files,
  // JSON and CSV files that were not named) and files that hold no clip (skeleton documents).
  std::vector<SkippedFile> skipped;
  int64_t frames = 0;
  int64_t bytes = 0;       // of every file named or found, failed ones included
  int64_t bytes_read = 0;  // of the files read whole: imported, unchanged or skipped on reading
  double seconds = 0.0;
  // stop_on_error ended the run, or an error after which SQLite rolled the run back (disk
  // full, an I/O error: commit_status says which and where)
  bool stopped_early = false;
  Status commit_status;  // not OK: nothing of the run was stored (a failed commit, a rollback)
  bool ok() const { return failed == 0 && commit_status.ok(); }
  // The rate of reading, over the files read whole; nullopt when there were none (a run of
  // refused files reads a few bytes of each: its rate would say nothing).
  std::optional<double> megabytes_per_second() const {
    if (bytes_read <= 0 || seconds <= 0.0) return std::nullopt;
    return static_cast<double>(bytes_read) / seconds / 1e6;
  }
};

// Called after each file: its report, files done and total, bytes done and total.
using ImportProgress = std::function<void(const FileReport& file, size_t done, size_t total,
                                          int64_t bytes_done, int64_t bytes_total)>;

// The motion files named by `paths`: files as given, folders searched recursively for
// *.bvh, *.gltf and *.glb (any case; CSV tables and JSON clips only when named: motion folders
// hold other JSON), sorted by path. Paths that do not
// exist are listed so that the import reports them as failures.
std::vector<std::string> CollectMotionFiles(const std::vector<std::string>& paths);
// The same files with the folder each was found in, and the files of the folders passed over
// with the reason.
MotionFileList FindMotionFiles(const std::vector<std::string>& paths);

// Imports `files` (a *.skeleton.json among them is skipped with a note: not a clip).
ImportReport ImportMotionFiles(Library& library, const std::vector<std::string>& files,
                               const ImportOptions& options,
                               const ImportProgress& progress = nullptr);
// The files of a folder search: their folders are groups under group_from_path, and the files
// it passed over are counted in the report's `skipped`. A run that ValidateImport refuses
// reads nothing: commit_status says why.
ImportReport ImportMotionFiles(Library& library, const MotionFileList& files,
                               const ImportOptions& options,
                               const ImportProgress& progress = nullptr);

}  // namespace motionkb
