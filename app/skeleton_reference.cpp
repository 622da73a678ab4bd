#include "app/skeleton_reference.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <system_error>
#include <vector>

#include "importers/json_clip.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

// "#12" or "12": the stored record; nullopt for a reference that is no id.
std::optional<Result<Skeleton>> ById(Library& library, const std::string& reference) {
  const bool digits =
      !reference.empty() && std::all_of(reference.begin(), reference.end(),
                                        [](unsigned char c) { return std::isdigit(c) != 0; });
  if (!digits && !(reference.size() > 1 && reference[0] == '#')) return std::nullopt;
  const std::string number = digits ? reference : reference.substr(1);
  int64_t id = 0;
  const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), id);
  if (ec != std::errc() || end != number.data() + number.size() || id <= 0) {
    return Result<Skeleton>(
        Status::InvalidArgument("'" + reference + "' is not a skeleton id (#12)"));
  }
  auto skeleton = library.GetSkeleton(id);
  if (!skeleton.ok() && skeleton.status().code() == StatusCode::kNotFound) {
    return Result<Skeleton>(Status::NotFound("no stored skeleton #" + std::to_string(id)));
  }
  return skeleton;
}

// A skeleton document below one of the roots; nullopt when no root has the file.
std::optional<Result<Skeleton>> FromFile(const std::string& reference,
                                         const SkeletonFileRoots& files) {
  const fs::path relative(reference);
  bool climbs = false;
  for (const fs::path& part : relative) climbs = climbs || part == "..";
  if (relative.is_absolute() || climbs) {
    return Result<Skeleton>(Status::InvalidArgument(
        "skeleton reference '" + reference + "': a file reference is a path below the clip's " +
        "folder" + (files.skeleton_dir.empty() ? "" : " or " + files.skeleton_dir) +
        " (no absolute paths, no '..')"));
  }
  fs::path folder = fs::path(files.clip_path).parent_path();
  if (folder.empty()) folder = ".";
  std::vector<fs::path> roots = {folder};
  if (!files.skeleton_dir.empty()) roots.emplace_back(files.skeleton_dir);
  for (const fs::path& root : roots) {
    std::error_code ec;
    const fs::path candidate = root / relative;
    if (!fs::exists(candidate, ec)) continue;
    // Symbolic links may not lead out of the folder either.
    const fs::path real = fs::weakly_canonical(candidate, ec);
    const fs::path real_root = fs::weakly_canonical(root, ec);
    if (ec) continue;
    const auto [root_end, real_it] =
        std::mismatch(real_root.begin(), real_root.end(), real.begin(), real.end());
    if (root_end != real_root.end()) {
      return Result<Skeleton>(Status::InvalidArgument("skeleton reference '" + reference +
                                                      "' leads to " + real.string() + ", outside " +
                                                      real_root.string()));
    }
    if (!fs::is_regular_file(real, ec)) {
      return Result<Skeleton>(Status::InvalidArgument(
          "skeleton reference '" + reference + "': " + real.string() + " is not a regular file"));
    }
    return ReadJsonSkeletonFile(real.string());
  }
  return std::nullopt;
}

// What a name no stored skeleton has is called, as the caller's user can act on it.
Status NoSuchName(const std::string& reference, const std::optional<SkeletonFileRoots>& files) {
  if (files) {
    fs::path folder = fs::path(files->clip_path).parent_path();
    if (folder.empty()) folder = ".";
    return Status::NotFound("no file '" + (folder / reference).string() +
                            "' and no stored skeleton named '" + reference + "'");
  }
  const bool file_like =
      reference.find_first_of("/\\") != std::string::npos || reference.ends_with(".json");
  return Status::InvalidArgument(
      "'" + reference + "' is no stored skeleton's name" +
      (file_like ? " (the service reads no skeleton files: send the skeleton inline, or "
                   "refer to a stored one as \"#id\" or by name)"
                 : ""));
}

}  // namespace

Result<Skeleton> ResolveSkeletonReference(Library& library, const std::string& reference,
                                          const std::optional<SkeletonFileRoots>& files) {
  if (auto stored = ById(library, reference)) return std::move(*stored);
  if (files) {
    if (auto document = FromFile(reference, *files)) return std::move(*document);
  }
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  std::vector<int64_t> named;
  for (const SkeletonInfo& info : *skeletons) {
    if (info.name == reference) named.push_back(info.id);
  }
  if (named.size() == 1) return library.GetSkeleton(named.front());
  if (named.empty()) return NoSuchName(reference, files);
  std::string ids;
  for (int64_t id : named) ids += (ids.empty() ? "#" : ", #") + std::to_string(id);
  return Status::FailedPrecondition(std::to_string(named.size()) + " stored skeletons (" + ids +
                                    ") are named '" + reference + "'; refer to one by its id");
}

}  // namespace motionkb
