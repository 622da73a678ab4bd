#pragma once
// The groups and where clips sit in them, as both shells manage them (issue 13): the library's
// listing (`ls`, GET /v1/groups), making a group with a description (PUT /v1/groups/{path}),
// removing an empty group (`rm --group`, DELETE), moving and renaming a clip (`mv`) and
// removing clips (`rm`). The group's view is app/json_views.h GroupJson, written once.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "db/library.h"

namespace motionkb {

// What `ls` shows: the group tree at a path, the clips in it and below (when asked for), and
// how many skeletons the library stores.
struct LibraryListing {
  GroupNode tree;
  std::vector<ClipInfo> clips;  // empty unless asked for
  size_t skeletons = 0;
};

// The listing of `group` ("" the whole library); kNotFound for a group that does not exist.
Result<LibraryListing> ListLibrary(Library& library, std::string_view group, bool with_clips);

// `ls --json`: GroupJson(tree) with clip_list (ClipSummaryJson each) and skeletons. (The CLI
// adds library_bytes, the size of the file it opened.)
nlohmann::json LibraryListingJson(const LibraryListing& listing);

// What PutGroup did: whether the group is new, and its tree after.
struct GroupPut {
  bool created = false;
  GroupNode tree;
};

// Makes group `path` (normalised; its ancestors too) and, when `description` is given, sets
// its description, in one transaction. A group that exists keeps its clips. kInvalidArgument
// for a malformed path and for "" ("the top-level group always exists").
Result<GroupPut> PutGroup(Library& library, std::string_view path,
                          const std::optional<std::string>& description);

// Removes group `path`, which must be empty (Library::RemoveGroup: kNotFound for no such
// group, kFailedPrecondition while it holds clips or groups).
Status RemoveGroup(Library& library, std::string_view path);

// Moves the clip named `clip` (a name or #id) into `group` (created when missing) and, when
// `new_name` is not "", renames it, all or nothing; the clip's record after.
Result<ClipInfo> MoveClip(Library& library, const std::string& clip, std::string_view group,
                          const std::string& new_name);

// Removes the clips named in `names` (names or #ids), all or none: a name that is no clip is
// kNotFound "clip 'x' does not exist; nothing was removed".
Status RemoveClips(Library& library, const std::vector<std::string>& names);

}  // namespace motionkb
