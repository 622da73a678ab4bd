#include "app/manage_groups.h"

#include "app/json_views.h"
#include "motion/group_path.h"

namespace motionkb {

using nlohmann::json;

Result<LibraryListing> ListLibrary(Library& library, std::string_view group, bool with_clips) {
  LibraryListing out;
  auto tree = library.GroupTree(group);
  if (!tree.ok()) return tree.status();
  out.tree = std::move(tree).value();
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  out.skeletons = skeletons->size();
  if (with_clips) {
    auto clips = library.ListClips(group);
    if (!clips.ok()) return clips.status();
    out.clips = std::move(clips).value();
  }
  return out;
}

json LibraryListingJson(const LibraryListing& listing) {
  json out = GroupJson(listing.tree);
  json clips = json::array();
  for (const ClipInfo& clip : listing.clips) clips.push_back(ClipSummaryJson(clip));
  out["clip_list"] = std::move(clips);
  out["skeletons"] = listing.skeletons;
  return out;
}

Result<GroupPut> PutGroup(Library& library, std::string_view path,
                          const std::optional<std::string>& description) {
  auto normalized = NormalizeGroupPath(path);
  if (!normalized.ok()) return normalized.status();
  if (normalized->empty()) return Status::InvalidArgument("the top-level group always exists");
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  auto before = library.GroupTree(*normalized);
  if (!before.ok() && before.status().code() != StatusCode::kNotFound) return before.status();
  MOTIONKB_RETURN_IF_ERROR(library.CreateGroup(*normalized));
  if (description) {
    MOTIONKB_RETURN_IF_ERROR(library.SetGroupDescription(*normalized, *description));
  }
  auto tree = library.GroupTree(*normalized);
  if (!tree.ok()) return tree.status();
  MOTIONKB_RETURN_IF_ERROR(transaction->Commit());
  return GroupPut{!before.ok(), std::move(tree).value()};
}

Status RemoveGroup(Library& library, std::string_view path) { return library.RemoveGroup(path); }

Result<ClipInfo> MoveClip(Library& library, const std::string& clip, std::string_view group,
                          const std::string& new_name) {
  auto info = library.FindClip(clip);
  if (!info.ok()) return info.status();
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  MOTIONKB_RETURN_IF_ERROR(library.MoveClip(info->id, group));
  if (!new_name.empty()) MOTIONKB_RETURN_IF_ERROR(library.RenameClip(info->id, new_name));
  auto after = library.GetClipInfo(info->id);
  if (!after.ok()) return after.status();
  MOTIONKB_RETURN_IF_ERROR(transaction->Commit());
  return after;
}

Status RemoveClips(Library& library, const std::vector<std::string>& names) {
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  for (const std::string& name : names) {
    auto info = library.FindClip(name);
    if (!info.ok())
      return Status(info.status().code(), info.status().message() + "; nothing was removed");
    MOTIONKB_RETURN_IF_ERROR(library.RemoveClip(info->id));
  }
  return transaction->Commit();
}

}  // namespace motionkb
