#pragma once
// Importing motion files into a library: the one path the command line (and later the
// service) uses. Each file is all-or-nothing; the whole run is one transaction, so other
// readers see either none of it or all the files that succeeded.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "db/library.h"
#include "importers/bvh_reader.h"
#include "importers/name_pattern.h"

namespace motionkb {

struct ImportOptions {
  std::string group;                        // group for every clip; a {group} capture goes below it
  std::optional<NamePattern> name_pattern;  // group, name and tags from the file name
  std::map<std::string, std::string> tags;  // added to every clip (pattern tags win)
  BvhImportOptions bvh;
  bool stop_on_error = false;  // stop at the first failed file (earlier files are kept)
  bool replace = false;        // replace clips of the same name instead of failing
};

struct FileReport {
  std::string path;
  int64_t bytes = 0;
  bool ok = false;
  bool unchanged = false;  // the same name and content were already stored: nothing written
  std::string clip_name;
  std::string group;
  int frames = 0;
  std::string error;  // the first error line when !ok
};

struct ImportReport {
  std::vector<FileReport> files;
  int clips = 0;  // clips written
  int unchanged = 0;
  int failed = 0;
  int64_t frames = 0;
  int64_t bytes = 0;
  double seconds = 0.0;
  bool stopped_early = false;  // stop_on_error ended the run
  Status commit_status;        // a failed commit stores nothing at all
  bool ok() const { return failed == 0 && commit_status.ok(); }
};

// Called after each file: its report, files done and total, bytes done and total.
using ImportProgress = std::function<void(const FileReport& file, size_t done, size_t total,
                                          int64_t bytes_done, int64_t bytes_total)>;

// The motion files named by `paths`: files as given, folders searched recursively for
// *.bvh (any case), sorted by path. Paths that do not exist are listed so that the import
// reports them as failures.
std::vector<std::string> CollectMotionFiles(const std::vector<std::string>& paths);

ImportReport ImportMotionFiles(Library& library, const std::vector<std::string>& files,
                               const ImportOptions& options,
                               const ImportProgress& progress = nullptr);

}  // namespace motionkb
