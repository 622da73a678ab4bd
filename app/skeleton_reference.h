#pragma once
// A JSON clip's skeleton reference (docs/json-clip.md, "Skeleton reference") resolved against a
// library, written once for `motionkb import` and the service's uploads (issue 13). The two
// differ only where they must: the command line may read skeleton documents beside the clip,
// the service reads no files.

#include <optional>
#include <string>

#include "base/status.h"
#include "db/library.h"
#include "motion/skeleton.h"

namespace motionkb {

// Where file references may lead: below the clip's folder, or below `skeleton_dir` (when not
// "").
struct SkeletonFileRoots {
  std::string clip_path;     // the clip document; its folder is the first root
  std::string skeleton_dir;  // import --skeleton-dir
};

// The skeleton `reference` names, in this order: "#12" (or "12") is stored record 12
// (kNotFound "no stored skeleton #12" when there is none, kInvalidArgument "'#x' is not a
// skeleton id (#12)"); then, with `files`, a skeleton document of that relative path below one
// of its roots (symbolic links followed; an absolute path, "..", a link out of the root or a
// file that is not regular is refused naming the reference); then the one stored skeleton of
// that name (kFailedPrecondition listing the ids when several have it). A name nothing has is
// kNotFound "no file 'DIR/x' and no stored skeleton named 'x'" with `files`, and without them
// kInvalidArgument "'x' is no stored skeleton's name" (saying that no files are read when the
// reference looks like one).
Result<Skeleton> ResolveSkeletonReference(Library& library, const std::string& reference,
                                          const std::optional<SkeletonFileRoots>& files);

}  // namespace motionkb
