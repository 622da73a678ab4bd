#include "db/library.h"
// Library: clip records, their frames, tags and revisions, and keyframe clips.

#include <charconv>
#include <cstring>
#include <string>
#include <unordered_map>

#include "base/content_hash.h"
#include "base/utf8.h"
#include "db/frame_blob.h"
#include "db/keyframe_blob.h"
#include "motion/group_path.h"
#include "motion/names.h"

namespace motionkb {

namespace {

std::optional<int64_t> ParseId(std::string_view text) {
  if (!text.empty() && text.front() == '#') text.remove_prefix(1);
  int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id <= 0) return std::nullopt;
  return id;
}

constexpr std::string_view kClipInfoSelect =
    "SELECT c.id, c.name, g.path, c.skeleton_id, c.joint_count, c.frame_count, c.fps, "
    "c.has_translations, c.description, c.source_file, c.content_hash, "
    "(SELECT length(data) FROM clip_frames f WHERE f.clip_id = c.id) "
    "FROM clips c JOIN groups g ON g.id = c.group_id ";

// The record's fields that both stored forms of a clip carry, its dense frames (Clip) and its
// keys (KeyframeClip): name, group, skeleton, tags, description and source.
template <class StoredClip>
void SetRecordFields(const ClipInfo& info, StoredClip& out) {
  out.name = info.name;
  out.group = info.group;
  out.skeleton_id = info.skeleton_id;
  out.tags = info.tags;
  out.description = info.description;
  out.source_file = info.source_file;
  out.content_hash = info.content_hash;
}

ClipInfo ClipInfoFromRow(const sqlite::Statement& row) {
  ClipInfo info;
  info.id = row.ColumnInt(0);
  info.name = row.ColumnText(1);
  info.group = row.ColumnText(2);
  info.skeleton_id = row.ColumnInt(3);
  info.joint_count = static_cast<int>(row.ColumnInt(4));
  info.frame_count = static_cast<int>(row.ColumnInt(5));
  info.fps = row.ColumnDouble(6);
  info.has_translations = row.ColumnInt(7) != 0;
  info.description = row.ColumnText(8);
  info.source_file = row.ColumnText(9);
  info.content_hash = row.ColumnText(10);
  info.frames_bytes = row.ColumnInt(11);
  return info;
}

// The clips `rows` (kClipInfoSelect) selects, in its order, each with its tags.
Result<std::vector<ClipInfo>> ReadClipInfos(sqlite::Database& db, sqlite::Statement& rows) {
  std::vector<ClipInfo> out;
  std::unordered_map<int64_t, size_t> index;
  int64_t lowest = std::numeric_limits<int64_t>::max();
  int64_t highest = std::numeric_limits<int64_t>::min();
  Status status;
  while (rows.Step(&status)) {
    const int64_t id = rows.ColumnInt(0);
    index[id] = out.size();
    lowest = std::min(lowest, id);
    highest = std::max(highest, id);
    out.push_back(ClipInfoFromRow(rows));
  }
  if (!status.ok()) return status;
  if (out.empty()) return out;
  auto tags = db.Prepare(
      "SELECT clip_id, key, value FROM clip_tags WHERE clip_id BETWEEN ? AND ? ORDER BY key");
  if (!tags.ok()) return tags.status();
  tags->Bind(1, lowest).Bind(2, highest);
  while (tags->Step(&status)) {
    auto it = index.find(tags->ColumnInt(0));
    if (it != index.end()) out[it->second].tags.emplace(tags->ColumnText(1), tags->ColumnText(2));
  }
  if (!status.ok()) return status;
  return out;
}

}  // namespace

// ---------------------------------------------------------------- clips

namespace {
// Every text field of a clip row follows the library's rules (motion/names.h, base/utf8.h).
Status CheckClipText(const Clip& clip) {
  MOTIONKB_RETURN_IF_ERROR(CheckClipName(clip.name));
  for (const auto& [key, value] : clip.tags) MOTIONKB_RETURN_IF_ERROR(CheckTag(key, value));
  MOTIONKB_RETURN_IF_ERROR(CheckDescription(clip.description, "clip description"));
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(clip.source_file, "clip source file"));
  return CheckUtf8(clip.content_hash, "clip content hash");
}
}  // namespace

Result<int64_t> Library::InsertClipRows(const Clip& clip, int64_t group_id) {
  MOTIONKB_RETURN_IF_ERROR(CheckClipText(clip));
  auto insert = db_.Prepare(
      "INSERT INTO clips (name, group_id, skeleton_id, fps, frame_count, joint_count, "
      "has_translations, description, source_file, content_hash) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, std::string_view(clip.name))
      .Bind(2, group_id)
      .Bind(3, clip.skeleton_id)
      .Bind(4, clip.fps)
      .Bind(5, int64_t{clip.frame_count()})
      .Bind(6, int64_t{clip.joint_count})
      .Bind(7, int64_t{clip.has_translations() ? 1 : 0})
      .Bind(8, std::string_view(clip.description))
      .Bind(9, std::string_view(clip.source_file))
      .Bind(10, std::string_view(clip.content_hash));
  MOTIONKB_RETURN_IF_ERROR(insert->Run());
  const int64_t id = db_.LastInsertRowId();

  auto tag = db_.Prepare("INSERT INTO clip_tags (clip_id, key, value) VALUES (?, ?, ?)");
  if (!tag.ok()) return tag.status();
  for (const auto& [key, value] : clip.tags) {
    tag->Bind(1, id).Bind(2, std::string_view(key)).Bind(3, std::string_view(value));
    MOTIONKB_RETURN_IF_ERROR(tag->Run());
  }

  EncodeFrameBlob(clip, blob_buffer_);
  auto frames =
      db_.Prepare("INSERT INTO clip_frames (clip_id, layout_version, data) VALUES (?, ?, ?)");
  if (!frames.ok()) return frames.status();
  frames->Bind(1, id).Bind(2, int64_t{kFrameBlobVersion}).BindBlob(3, blob_buffer_);
  MOTIONKB_RETURN_IF_ERROR(frames->Run());
  MOTIONKB_RETURN_IF_ERROR(InsertRevisionRow(id, 1, clip, ""));
  return id;
}

Status Library::InsertRevisionRow(int64_t clip_id, int64_t revision, const Clip& clip,
                                  std::string_view author) {
  auto insert = db_.Prepare(
      "INSERT INTO clip_revisions (clip_id, revision, skeleton_id, fps, frame_count, "
      "joint_count, has_translations, source_file, content_hash, author) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, clip_id)
      .Bind(2, revision)
      .Bind(3, clip.skeleton_id)
      .Bind(4, clip.fps)
      .Bind(5, int64_t{clip.frame_count()})
      .Bind(6, int64_t{clip.joint_count})
      .Bind(7, int64_t{clip.has_translations() ? 1 : 0})
      .Bind(8, std::string_view(clip.source_file))
      .Bind(9, std::string_view(clip.content_hash))
      .Bind(10, author);
  return insert->Run();
}

Result<int64_t> Library::PutClip(const Clip& clip, const PutClipOptions& options) {
  MOTIONKB_RETURN_IF_ERROR(CheckClipText(clip));
  auto group = NormalizeGroupPath(clip.group);
  if (!group.ok()) return group.status();
  auto skeleton = GetSkeleton(clip.skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(*skeleton));

  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto existing = ClipInfoWhere("WHERE c.name = ?", 0, clip.name);
  if (existing.ok()) {
    if (!options.replace) {
      return Status::AlreadyExists("clip '" + clip.name + "' already exists (from '" +
                                   existing->source_file + "')");
    }
    MOTIONKB_RETURN_IF_ERROR(RemoveClip(existing->id));
  } else if (existing.status().code() != StatusCode::kNotFound) {
    return existing.status();
  }
  auto group_id = GroupId(*group, true);
  if (!group_id.ok()) return group_id.status();
  auto id = InsertClipRows(clip, *group_id);
  if (!id.ok()) return id;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeAndStore(*id, clip, *skeleton, /*fresh=*/true));
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return id;
}

Result<ClipInfo> Library::ClipInfoWhere(std::string_view where, int64_t id, std::string_view name) {
  auto row = db_.Prepare(std::string(kClipInfoSelect) + std::string(where));
  if (!row.ok()) return row.status();
  if (name.empty()) {
    row->Bind(1, id);
  } else {
    row->Bind(1, name);
  }
  Status status;
  if (!row->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound(name.empty() ? "clip #" + std::to_string(id) + " does not exist"
                                         : "clip '" + std::string(name) + "' does not exist");
  }
  ClipInfo info = ClipInfoFromRow(*row);
  row->Reset();
  auto tags = db_.Prepare("SELECT key, value FROM clip_tags WHERE clip_id = ? ORDER BY key");
  if (!tags.ok()) return tags.status();
  tags->Bind(1, info.id);
  while (tags->Step(&status)) info.tags.emplace(tags->ColumnText(0), tags->ColumnText(1));
  if (!status.ok()) return status;
  return info;
}

Result<ClipInfo> Library::FindClip(std::string_view name_or_id) {
  if (name_or_id.empty()) return Status::InvalidArgument("clip name is empty");
  if (name_or_id.front() != '#') {
    auto by_name = ClipInfoWhere("WHERE c.name = ?", 0, name_or_id);
    if (by_name.ok() || by_name.status().code() != StatusCode::kNotFound) return by_name;
  }
  if (auto id = ParseId(name_or_id)) return GetClipInfo(*id);
  return Status::NotFound("clip '" + std::string(name_or_id) + "' does not exist");
}

Result<ClipInfo> Library::GetClipInfo(int64_t id) {
  return ClipInfoWhere("WHERE c.id = ?", id, "");
}

Result<Clip> Library::ReadClip(int64_t id) {
  auto info = GetClipInfo(id);
  if (!info.ok()) return info.status();
  Clip clip;
  SetRecordFields(*info, clip);
  clip.id = info->id;
  clip.fps = info->fps;
  auto frames = db_.Prepare("SELECT layout_version, data FROM clip_frames WHERE clip_id = ?");
  if (!frames.ok()) return frames.status();
  frames->Bind(1, id);
  Status status;
  if (!frames->Step(&status)) {
    if (!status.ok()) return status;
    return Status::Corruption("clip '" + clip.name + "' has no frames stored");
  }
  MOTIONKB_RETURN_IF_ERROR(DecodeFrameBlob(frames->ColumnBlob(1), info->joint_count, clip));
  if (clip.frame_count() != info->frame_count ||
      clip.has_translations() != info->has_translations) {
    return Status::Corruption("clip '" + clip.name + "': stored frames hold " +
                              std::to_string(clip.frame_count()) + " frames; its record says " +
                              std::to_string(info->frame_count));
  }
  return clip;
}

Result<std::vector<ClipInfo>> Library::ListClips(std::string_view group) {
  auto normalized = NormalizeGroupPath(group);
  if (!normalized.ok()) return normalized.status();
  auto rows = db_.Prepare(std::string(kClipInfoSelect) +
                          "WHERE ?1 = '' OR g.path = ?1 OR substr(g.path, 1, length(?1) + 1) = "
                          "?1 || '/' ORDER BY g.path, c.name");
  if (!rows.ok()) return rows.status();
  rows->Bind(1, std::string_view(*normalized));
  return ReadClipInfos(db_, *rows);
}

Status Library::MoveClip(int64_t id, std::string_view new_group) {
  auto normalized = NormalizeGroupPath(new_group);
  if (!normalized.ok()) return normalized.status();
  auto info = GetClipInfo(id);
  if (!info.ok()) return info.status();
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto group_id = GroupId(*normalized, true);
  if (!group_id.ok()) return group_id.status();
  auto update = db_.Prepare("UPDATE clips SET group_id = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, *group_id).Bind(2, id);
  MOTIONKB_RETURN_IF_ERROR(update->Run());
  return savepoint->Release();
}

Status Library::RenameClip(int64_t id, std::string_view new_name) {
  MOTIONKB_RETURN_IF_ERROR(CheckClipName(new_name));
  auto info = GetClipInfo(id);
  if (!info.ok()) return info.status();
  auto taken = ClipInfoWhere("WHERE c.name = ?", 0, new_name);
  if (taken.ok() && taken->id != id) {
    return Status::AlreadyExists("clip '" + std::string(new_name) + "' already exists");
  }
  auto update = db_.Prepare("UPDATE clips SET name = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, new_name).Bind(2, id);
  return update->Run();
}

Status Library::RemoveClip(int64_t id) {
  auto info = GetClipInfo(id);
  if (!info.ok()) return info.status();
  auto remove = db_.Prepare("DELETE FROM clips WHERE id = ?");
  if (!remove.ok()) return remove.status();
  remove->Bind(1, id);
  return remove->Run();  // tags and frames go with it (ON DELETE CASCADE)
}

Status Library::UpdateTags(int64_t id, const std::map<std::string, std::string>& set,
                           const std::vector<std::string>& remove) {
  for (const auto& [key, value] : set) MOTIONKB_RETURN_IF_ERROR(CheckTag(key, value));
  auto info = GetClipInfo(id);
  if (!info.ok()) return info.status();
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto upsert = db_.Prepare(
      "INSERT INTO clip_tags (clip_id, key, value) VALUES (?, ?, ?) "
      "ON CONFLICT (clip_id, key) DO UPDATE SET value = excluded.value");
  if (!upsert.ok()) return upsert.status();
  for (const auto& [key, value] : set) {
    upsert->Bind(1, id).Bind(2, std::string_view(key)).Bind(3, std::string_view(value));
    MOTIONKB_RETURN_IF_ERROR(upsert->Run());
  }
  auto erase = db_.Prepare("DELETE FROM clip_tags WHERE clip_id = ? AND key = ?");
  if (!erase.ok()) return erase.status();
  for (const std::string& key : remove) {
    erase->Bind(1, id).Bind(2, std::string_view(key));
    MOTIONKB_RETURN_IF_ERROR(erase->Run());
  }
  return savepoint->Release();
}

Status Library::ReadFrameBlob(int64_t id, std::vector<uint8_t>& out) {
  auto frames = db_.Prepare("SELECT layout_version, data FROM clip_frames WHERE clip_id = ?");
  if (!frames.ok()) return frames.status();
  frames->Bind(1, id);
  Status status;
  if (!frames->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("clip #" + std::to_string(id) + " does not exist");
  }
  if (frames->ColumnInt(0) != kFrameBlobVersion) {
    return Status::Corruption("clip #" + std::to_string(id) + ": frames layout version " +
                              std::to_string(frames->ColumnInt(0)) + " is unknown");
  }
  const std::span<const uint8_t> blob = frames->ColumnBlob(1);
  if (blob.size() < kFrameBlobHeaderBytes || std::memcmp(blob.data(), "MKBF", 4) != 0) {
    return Status::Corruption("clip #" + std::to_string(id) + ": frames BLOB has no header");
  }
  out.assign(blob.begin(), blob.end());
  return Status::Ok();
}

Status Library::ReadFrameBlobBytes(int64_t id, size_t offset, std::span<uint8_t> out) {
  // clip_frames.clip_id is the rowid, so the BLOB opens directly (incremental I/O).
  sqlite3_blob* blob = nullptr;
  if (sqlite3_blob_open(db_.handle(), "main", "clip_frames", "data", id, 0, &blob) != SQLITE_OK) {
    sqlite3_blob_close(blob);
    return Status::NotFound("clip #" + std::to_string(id) + " has no stored frames");
  }
  const size_t size = static_cast<size_t>(sqlite3_blob_bytes(blob));
  Status status;
  if (offset > size || out.size() > size - offset) {
    status = Status::Corruption("clip #" + std::to_string(id) + ": frames BLOB has " +
                                std::to_string(size) + " bytes, fewer than expected");
  } else if (!out.empty() && sqlite3_blob_read(blob, out.data(), static_cast<int>(out.size()),
                                               static_cast<int>(offset)) != SQLITE_OK) {
    status = db_.Error("reading the frames of clip #" + std::to_string(id));
  }
  sqlite3_blob_close(blob);
  return status;
}

Result<std::vector<ClipInfo>> Library::QueryClips(const ClipQuery& query) {
  auto group = NormalizeGroupPath(query.group);
  if (!group.ok()) return group.status();
  std::string sql = std::string(kClipInfoSelect) +
                    "WHERE c.id > ?1 AND (?2 = '' OR g.path = ?2 OR "
                    "substr(g.path, 1, length(?2) + 1) = ?2 || '/') AND (?3 = '' OR "
                    "instr(lower(c.name), lower(?3)) > 0 OR instr(lower(c.description), "
                    "lower(?3)) > 0)";
  int next = 5;
  for (const auto& [key, value] : query.tags) {
    sql += " AND EXISTS (SELECT 1 FROM clip_tags t WHERE t.clip_id = c.id AND t.key = ?" +
           std::to_string(next++);
    if (value) sql += " AND t.value = ?" + std::to_string(next++);
    sql += ")";
  }
  sql += " ORDER BY c.id LIMIT ?4";
  auto rows = db_.Prepare(sql);
  if (!rows.ok()) return rows.status();
  rows->Bind(1, query.after_id)
      .Bind(2, std::string_view(*group))
      .Bind(3, std::string_view(query.text))
      .Bind(4, int64_t{std::max(query.limit, 0)});
  next = 5;
  for (const auto& [key, value] : query.tags) {
    rows->Bind(next++, std::string_view(key));
    if (value) rows->Bind(next++, std::string_view(*value));
  }
  return ReadClipInfos(db_, *rows);
}

// ---------------------------------------------------------------- revisions

Result<int64_t> Library::CurrentRevision(int64_t id) {
  auto row = db_.Prepare("SELECT revision FROM clips WHERE id = ?");
  if (!row.ok()) return row.status();
  row->Bind(1, id);
  Status status;
  if (!row->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("clip #" + std::to_string(id) + " does not exist");
  }
  return row->ColumnInt(0);
}

Result<int64_t> Library::ReviseClip(int64_t id, int64_t expected_revision, const Clip& clip,
                                    std::string_view author) {
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(clip.source_file, "clip source file"));
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(author, "revision author"));
  auto info = GetClipInfo(id);
  if (!info.ok()) return info.status();
  auto skeleton = GetSkeleton(clip.skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(*skeleton));
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto current = CurrentRevision(id);
  if (!current.ok()) return current.status();
  if (*current != expected_revision) {
    return Status::FailedPrecondition("clip '" + info->name + "' is at revision " +
                                      std::to_string(*current) + ", not " +
                                      std::to_string(expected_revision));
  }
  // The superseded revision keeps its frames.
  auto keep = db_.Prepare(
      "UPDATE clip_revisions SET (layout_version, data) = (SELECT layout_version, data FROM "
      "clip_frames WHERE clip_id = ?1) WHERE clip_id = ?1 AND revision = ?2");
  if (!keep.ok()) return keep.status();
  keep->Bind(1, id).Bind(2, *current);
  MOTIONKB_RETURN_IF_ERROR(keep->Run());
  const int64_t revision = *current + 1;
  auto update = db_.Prepare(
      "UPDATE clips SET skeleton_id = ?, fps = ?, frame_count = ?, joint_count = ?, "
      "has_translations = ?, source_file = ?, content_hash = ?, revision = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, clip.skeleton_id)
      .Bind(2, clip.fps)
      .Bind(3, int64_t{clip.frame_count()})
      .Bind(4, int64_t{clip.joint_count})
      .Bind(5, int64_t{clip.has_translations() ? 1 : 0})
      .Bind(6, std::string_view(clip.source_file))
      .Bind(7, std::string_view(clip.content_hash))
      .Bind(8, revision)
      .Bind(9, id);
  MOTIONKB_RETURN_IF_ERROR(update->Run());
  EncodeFrameBlob(clip, blob_buffer_);
  auto frames =
      db_.Prepare("UPDATE clip_frames SET layout_version = ?, data = ? WHERE clip_id = ?");
  if (!frames.ok()) return frames.status();
  frames->Bind(1, int64_t{kFrameBlobVersion}).BindBlob(2, blob_buffer_).Bind(3, id);
  MOTIONKB_RETURN_IF_ERROR(frames->Run());
  // Dense frames replace whatever keys the clip was authored from (ReviseKeyframeClip stores
  // the new keys after this).
  auto drop_keys = db_.Prepare("DELETE FROM clip_keys WHERE clip_id = ?");
  if (!drop_keys.ok()) return drop_keys.status();
  drop_keys->Bind(1, id);
  MOTIONKB_RETURN_IF_ERROR(drop_keys->Run());
  MOTIONKB_RETURN_IF_ERROR(InsertRevisionRow(id, revision, clip, author));
  MOTIONKB_RETURN_IF_ERROR(AnalyzeAndStore(id, clip, *skeleton));
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return revision;
}

// ---------------------------------------------------------------- keyframe clips

Status Library::PutKeyRow(int64_t clip_id, const KeyframeClip& keys) {
  std::vector<uint8_t> blob;
  EncodeKeyBlob(keys, blob);
  auto insert = db_.Prepare(
      "INSERT OR REPLACE INTO clip_keys (clip_id, layout_version, data) VALUES (?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, clip_id).Bind(2, int64_t{kKeyBlobVersion}).BindBlob(3, blob);
  return insert->Run();
}

Result<int64_t> Library::PutKeyframeClip(const KeyframeClip& keys, const PutClipOptions& options) {
  auto skeleton = GetSkeleton(keys.skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  auto baked = BakeKeyframeClip(keys, *skeleton);
  if (!baked.ok()) return baked.status();
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto id = PutClip(*baked, options);
  if (!id.ok()) return id;
  MOTIONKB_RETURN_IF_ERROR(PutKeyRow(*id, keys));
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return id;
}

Result<int64_t> Library::ReviseKeyframeClip(int64_t id, int64_t expected_revision,
                                            const KeyframeClip& keys, std::string_view author) {
  auto skeleton = GetSkeleton(keys.skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  auto baked = BakeKeyframeClip(keys, *skeleton);
  if (!baked.ok()) return baked.status();
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto revision = ReviseClip(id, expected_revision, *baked, author);
  if (!revision.ok()) return revision;
  MOTIONKB_RETURN_IF_ERROR(PutKeyRow(id, keys));
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return revision;
}

Result<KeyframeClip> Library::GetKeyframeClip(int64_t clip_id) {
  auto info = GetClipInfo(clip_id);
  if (!info.ok()) return info.status();
  auto row = db_.Prepare("SELECT layout_version, data FROM clip_keys WHERE clip_id = ?");
  if (!row.ok()) return row.status();
  row->Bind(1, clip_id);
  Status status;
  if (!row->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("clip '" + info->name +
                            "' has no keys: it is stored as dense frames only");
  }
  KeyframeClip keys;
  SetRecordFields(*info, keys);
  if (row->ColumnInt(0) != kKeyBlobVersion) {
    return Status::Corruption("clip '" + info->name + "': keys have layout version " +
                              std::to_string(row->ColumnInt(0)));
  }
  Status decoded = DecodeKeyBlob(row->ColumnBlob(1), info->joint_count, keys);
  if (!decoded.ok()) return Status::Corruption("clip '" + info->name + "': " + decoded.message());
  return keys;
}

Result<std::vector<ClipRevision>> Library::ListRevisions(int64_t id) {
  auto current = CurrentRevision(id);
  if (!current.ok()) return current.status();
  auto rows = db_.Prepare(
      "SELECT revision, skeleton_id, fps, frame_count, joint_count, has_translations, "
      "source_file, content_hash, author, created_at, data IS NOT NULL FROM clip_revisions "
      "WHERE clip_id = ? ORDER BY revision");
  if (!rows.ok()) return rows.status();
  rows->Bind(1, id);
  std::vector<ClipRevision> out;
  Status status;
  while (rows->Step(&status)) {
    ClipRevision r;
    r.revision = rows->ColumnInt(0);
    r.skeleton_id = rows->ColumnInt(1);
    r.fps = rows->ColumnDouble(2);
    r.frame_count = static_cast<int>(rows->ColumnInt(3));
    r.joint_count = static_cast<int>(rows->ColumnInt(4));
    r.has_translations = rows->ColumnInt(5) != 0;
    r.source_file = rows->ColumnText(6);
    r.content_hash = rows->ColumnText(7);
    r.author = rows->ColumnText(8);
    r.created_at = rows->ColumnText(9);
    r.current = r.revision == *current;
    r.frames_kept = r.current || rows->ColumnInt(10) != 0;
    out.push_back(std::move(r));
  }
  if (!status.ok()) return status;
  return out;
}

}  // namespace motionkb
