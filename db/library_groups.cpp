#include "db/library.h"
// Library: the group tree (paths, creation, removal, listing) and group descriptions.

#include <algorithm>
#include <functional>
#include <string>

#include "base/utf8.h"
#include "motion/group_path.h"
#include "motion/names.h"

namespace motionkb {

namespace {

std::string_view LastSegment(std::string_view path) {
  const size_t slash = path.rfind('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

}  // namespace

// ---------------------------------------------------------------- groups

Result<int64_t> Library::GroupId(std::string_view normalized_path, bool create) {
  auto find = db_.Prepare("SELECT id FROM groups WHERE path = ?");
  if (!find.ok()) return find.status();
  find->Bind(1, normalized_path);
  Status status;
  if (find->Step(&status)) return find->ColumnInt(0);
  if (!status.ok()) return status;
  if (!create || normalized_path.empty()) {
    return Status::NotFound("group '" + std::string(normalized_path) + "' does not exist");
  }
  auto parent = GroupId(GroupParent(normalized_path), true);
  if (!parent.ok()) return parent;
  auto insert = db_.Prepare("INSERT INTO groups (path, parent_id) VALUES (?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, normalized_path).Bind(2, *parent);
  MOTIONKB_RETURN_IF_ERROR(insert->Run());
  return db_.LastInsertRowId();
}

Status Library::CreateGroup(std::string_view path) {
  auto normalized = NormalizeGroupPath(path);
  if (!normalized.ok()) return normalized.status();
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto id = GroupId(*normalized, true);
  if (!id.ok()) return id.status();
  return savepoint->Release();
}

Status Library::RemoveGroup(std::string_view path) {
  auto normalized = NormalizeGroupPath(path);
  if (!normalized.ok()) return normalized.status();
  if (normalized->empty()) return Status::InvalidArgument("the top-level group cannot be removed");
  auto id = GroupId(*normalized, false);
  if (!id.ok()) return id.status();
  auto busy = db_.Prepare(
      "SELECT (SELECT count(*) FROM clips WHERE group_id = ?1), "
      "(SELECT count(*) FROM groups WHERE parent_id = ?1)");
  if (!busy.ok()) return busy.status();
  busy->Bind(1, *id);
  Status status;
  busy->Step(&status);
  if (!status.ok()) return status;
  if (busy->ColumnInt(0) > 0 || busy->ColumnInt(1) > 0) {
    return Status::FailedPrecondition("group '" + *normalized + "' is not empty (" +
                                      std::to_string(busy->ColumnInt(0)) + " clips, " +
                                      std::to_string(busy->ColumnInt(1)) + " subgroups)");
  }
  busy->Reset();
  auto remove = db_.Prepare("DELETE FROM groups WHERE id = ?");
  if (!remove.ok()) return remove.status();
  remove->Bind(1, *id);
  return remove->Run();
}

Result<GroupNode> Library::GroupTree(std::string_view path) {
  auto normalized = NormalizeGroupPath(path);
  if (!normalized.ok()) return normalized.status();
  auto rows = db_.Prepare(
      "SELECT g.path, g.description, count(c.id), coalesce(sum(c.frame_count), 0), "
      "coalesce(sum((c.frame_count - 1) / c.fps), 0.0) "
      "FROM groups g LEFT JOIN clips c ON c.group_id = g.id GROUP BY g.id ORDER BY g.path");
  if (!rows.ok()) return rows.status();
  // Flat nodes by path; children are linked after all are read.
  std::map<std::string, GroupNode> nodes;
  Status status;
  while (rows->Step(&status)) {
    std::string group_path = rows->ColumnText(0);
    if (!GroupIsWithin(group_path, *normalized)) continue;
    GroupNode node;
    node.path = group_path;
    node.name = std::string(LastSegment(group_path));
    node.description = rows->ColumnText(1);
    node.own_clips = node.clips = rows->ColumnInt(2);
    node.frames = rows->ColumnInt(3);
    node.seconds = rows->ColumnDouble(4);
    nodes.emplace(std::move(group_path), std::move(node));
  }
  if (!status.ok()) return status;
  if (!nodes.count(*normalized)) {
    return Status::NotFound("group '" + *normalized + "' does not exist");
  }
  // Deepest first, so each node is complete before it moves into its parent.
  std::vector<std::string> paths;
  paths.reserve(nodes.size());
  for (const auto& [p, node] : nodes) paths.push_back(p);
  std::sort(paths.begin(), paths.end(), [](const std::string& a, const std::string& b) {
    const auto depth = [](const std::string& s) { return std::count(s.begin(), s.end(), '/'); };
    const auto da = a.empty() ? -1 : depth(a);
    const auto db = b.empty() ? -1 : depth(b);
    return da != db ? da > db : a > b;
  });
  for (const std::string& p : paths) {
    if (p == *normalized) break;
    GroupNode& node = nodes.at(p);
    GroupNode& parent = nodes.at(std::string(GroupParent(p)));
    parent.clips += node.clips;
    parent.frames += node.frames;
    parent.seconds += node.seconds;
    parent.children.push_back(std::move(node));
  }
  GroupNode root = std::move(nodes.at(*normalized));
  std::function<void(GroupNode&)> sort_children = [&](GroupNode& node) {
    std::sort(node.children.begin(), node.children.end(),
              [](const GroupNode& a, const GroupNode& b) { return a.name < b.name; });
    for (GroupNode& child : node.children) sort_children(child);
  };
  sort_children(root);
  return root;
}

// ---------------------------------------------------------------- group descriptions

Status Library::SetGroupDescription(std::string_view path, std::string_view description) {
  auto normalized = NormalizeGroupPath(path);
  if (!normalized.ok()) return normalized.status();
  MOTIONKB_RETURN_IF_ERROR(CheckDescription(description, "group description"));
  auto id = GroupId(*normalized, false);
  if (!id.ok()) return id.status();
  auto update = db_.Prepare("UPDATE groups SET description = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, description).Bind(2, *id);
  return update->Run();
}

}  // namespace motionkb
