#include "db/library.h"
// Library: the integrity check and the repair of stored text that is not UTF-8.

#include <string>
#include <vector>

#include "base/utf8.h"
#include "db/frame_blob.h"
#include "db/keyframe_blob.h"
#include "motion/group_path.h"

namespace motionkb {

// ---------------------------------------------------------------- check

namespace {

// Every text column the UTF-8 rule covers, with an SQL expression that names the row.
struct TextColumn {
  std::string_view table, column, row, what;
};
constexpr TextColumn kTextColumns[] = {
    {"clips", "name", "'clip #' || id", "name"},
    {"clips", "description", "'clip #' || id", "description"},
    {"clips", "source_file", "'clip #' || id", "source file"},
    {"clip_tags", "key", "'clip #' || clip_id", "tag key"},
    {"clip_tags", "value", "'clip #' || clip_id || ' tag ' || key", "value"},
    {"groups", "path", "'group #' || id", "path"},
    {"groups", "description", "'group #' || id", "description"},
    {"skeletons", "name", "'skeleton #' || id", "name"},
    {"joints", "name", "'skeleton #' || skeleton_id || ' joint ' || idx", "name"},
    {"skeleton_feet", "left_foot", "'skeleton #' || skeleton_id", "left foot"},
    {"skeleton_feet", "left_toe", "'skeleton #' || skeleton_id", "left toe"},
    {"skeleton_feet", "right_foot", "'skeleton #' || skeleton_id", "right foot"},
    {"skeleton_feet", "right_toe", "'skeleton #' || skeleton_id", "right toe"},
    {"clip_revisions", "source_file", "'clip #' || clip_id || ' revision ' || revision",
     "source file"},
    {"clip_revisions", "author", "'clip #' || clip_id || ' revision ' || revision", "author"},
    {"api_tokens", "name", "'token #' || id", "name"},
};

struct BadText {
  std::string row;  // "clip #3"
  std::string bytes;
};

// The rows of `column` whose bytes are not valid UTF-8.
Result<std::vector<BadText>> FindBadText(sqlite::Database& db, const TextColumn& column) {
  auto rows =
      db.Prepare("SELECT " + std::string(column.row) + ", CAST(" + std::string(column.column) +
                 " AS BLOB) FROM " + std::string(column.table));
  if (!rows.ok()) return rows.status();
  std::vector<BadText> out;
  Status status;
  while (rows->Step(&status)) {
    const std::span<const uint8_t> blob = rows->ColumnBlob(1);
    const std::string_view bytes(reinterpret_cast<const char*>(blob.data()), blob.size());
    if (InvalidUtf8Offset(bytes))
      out.push_back({QuoteForMessage(rows->ColumnText(0)), std::string(bytes)});
  }
  if (!status.ok()) return status;
  return out;
}

}  // namespace

Result<std::vector<std::string>> Library::RepairText() {
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  std::vector<std::string> changed;
  for (const TextColumn& column : kTextColumns) {
    auto bad = FindBadText(db_, column);
    if (!bad.ok()) return bad.status();
    for (const BadText& text : *bad) {
      const std::string fixed = Utf8FromLatin1Bytes(text.bytes);
      // Rows with these exact bytes (a tag value shared by many clips changes once).
      std::string chosen = fixed;
      Status updated;
      for (int attempt = 0; attempt < 10; ++attempt) {
        auto update = db_.Prepare("UPDATE " + std::string(column.table) + " SET " +
                                  std::string(column.column) + " = ?1 WHERE CAST(" +
                                  std::string(column.column) + " AS BLOB) = ?2");
        if (!update.ok()) return update.status();
        update->Bind(1, std::string_view(chosen))
            .BindBlob(2,
                      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.bytes.data()),
                                               text.bytes.size()));
        updated = update->Run();
        if (updated.ok()) break;
        // A unique name that is taken once repaired: try another.
        chosen = fixed +
                 (attempt == 0 ? " (repaired)" : " (repaired " + std::to_string(attempt + 1) + ")");
      }
      if (!updated.ok()) return updated;
      if (db_.Changes() > 0) {
        changed.push_back(text.row + " " + std::string(column.what) + ": '" +
                          QuoteForMessage(text.bytes) + "' -> '" + chosen + "'");
      }
    }
  }
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return changed;
}

namespace {

// What SQLite itself can say: its integrity check, stored text that is not UTF-8, and foreign
// keys that point nowhere.
Status CheckDatabase(sqlite::Database& db, CheckReport& report) {
  Status status;
  auto integrity = db.Prepare("PRAGMA integrity_check");
  if (!integrity.ok()) return integrity.status();
  while (integrity->Step(&status)) {
    std::string line = integrity->ColumnText(0);
    if (line != "ok") report.problems.push_back("SQLite integrity: " + line);
  }
  if (!status.ok()) return status;
  for (const TextColumn& column : kTextColumns) {
    auto bad = FindBadText(db, column);
    if (!bad.ok()) return bad.status();
    for (const BadText& text : *bad) {
      report.problems.push_back(CheckUtf8(text.bytes, text.row + " " + std::string(column.what) +
                                                          " '" + QuoteForMessage(text.bytes) + "'")
                                    .message() +
                                "; motionkb repair reads it as Latin-1");
    }
  }
  auto foreign = db.Prepare("PRAGMA foreign_key_check");
  if (!foreign.ok()) return foreign.status();
  while (foreign->Step(&status)) {
    report.problems.push_back("foreign key: table " + foreign->ColumnText(0) + " row " +
                              std::to_string(foreign->ColumnInt(1)) + " refers to a missing " +
                              foreign->ColumnText(2) + " row");
  }
  return status;
}

// The links foreign keys cannot state: each group to its parent by path, each clip to the
// record of its current revision.
Status CheckLinks(sqlite::Database& db, CheckReport& report) {
  Status status;
  auto groups =
      db.Prepare("SELECT g.path, p.path FROM groups g LEFT JOIN groups p ON p.id = g.parent_id");
  if (!groups.ok()) return groups.status();
  while (groups->Step(&status)) {
    const std::string path = groups->ColumnText(0);
    const bool has_parent = !groups->ColumnIsNull(1);
    if (path.empty() ? has_parent : (!has_parent || groups->ColumnText(1) != GroupParent(path))) {
      report.problems.push_back("group '" + path + "' is not linked to its parent group");
    }
  }
  if (!status.ok()) return status;

  auto revisions = db.Prepare(
      "SELECT c.name, c.revision FROM clips c WHERE NOT EXISTS (SELECT 1 FROM clip_revisions r "
      "WHERE r.clip_id = c.id AND r.revision = c.revision)");
  if (!revisions.ok()) return revisions.status();
  while (revisions->Step(&status)) {
    report.problems.push_back("clip '" + revisions->ColumnText(0) +
                              "' has no record of its revision " +
                              std::to_string(revisions->ColumnInt(1)));
  }
  return status;
}

// Every clip has an analysis, and its gait cycles lie inside the clip.
Status CheckAnalysisRows(sqlite::Database& db, CheckReport& report) {
  Status status;
  auto analysis = db.Prepare(
      "SELECT c.name, 'has no analysis (run motionkb analyze)' FROM clips c "
      "WHERE NOT EXISTS (SELECT 1 FROM clip_analysis a WHERE a.clip_id = c.id) "
      "UNION ALL SELECT c.name, 'has a gait cycle outside its frames (run motionkb analyze)' "
      "FROM clips c WHERE EXISTS (SELECT 1 FROM clip_segments s WHERE s.clip_id = c.id AND "
      "(s.first_frame < 0 OR s.last_frame >= c.frame_count))");
  if (!analysis.ok()) return analysis.status();
  while (analysis->Step(&status)) {
    report.problems.push_back("clip '" + analysis->ColumnText(0) + "' " + analysis->ColumnText(1));
  }
  return status;
}

}  // namespace

Result<CheckReport> Library::Check() {
  CheckReport report;
  MOTIONKB_RETURN_IF_ERROR(CheckDatabase(db_, report));
  MOTIONKB_RETURN_IF_ERROR(CheckLinks(db_, report));

  auto skeletons = ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  std::map<int64_t, Skeleton> by_id;
  for (const SkeletonInfo& info : *skeletons) {
    ++report.skeletons_checked;
    auto skeleton = GetSkeleton(info.id);
    if (!skeleton.ok()) {
      report.problems.push_back("skeleton " + std::to_string(info.id) + ": " +
                                skeleton.status().message());
      continue;
    }
    Status valid = skeleton->Validate();
    if (!valid.ok()) {
      report.problems.push_back("skeleton " + std::to_string(info.id) + ": " + valid.message());
    }
    by_id.emplace(info.id, std::move(skeleton).value());
  }
  auto clips = ListClips("");
  if (!clips.ok()) return clips.status();
  for (const ClipInfo& info : *clips) {
    ++report.clips_checked;
    auto skeleton = by_id.find(info.skeleton_id);
    if (skeleton == by_id.end()) {
      report.problems.push_back("clip '" + info.name + "' refers to skeleton " +
                                std::to_string(info.skeleton_id) + " which cannot be read");
      continue;
    }
    auto clip = ReadClip(info.id);
    if (!clip.ok()) {
      report.problems.push_back(clip.status().message());
      continue;
    }
    clip->skeleton_id = info.skeleton_id;
    Status valid = clip->Validate(skeleton->second);
    if (!valid.ok()) report.problems.push_back(valid.message());
  }
  // Every clip's stored keys decode, fit its skeleton and bake to its frame count and rate.
  for (const ClipInfo& info : *clips) {
    auto keys = GetKeyframeClip(info.id);
    if (!keys.ok()) {
      if (keys.status().code() != StatusCode::kNotFound) {
        report.problems.push_back(keys.status().message());
      }
      continue;
    }
    auto skeleton = by_id.find(info.skeleton_id);
    if (skeleton == by_id.end()) continue;  // reported above
    Status valid = keys->Validate(skeleton->second);
    if (!valid.ok()) {
      report.problems.push_back("clip '" + info.name + "': stored keys: " + valid.message());
    } else if (keys->frame_count() != info.frame_count || keys->fps != info.fps) {
      report.problems.push_back(
          "clip '" + info.name + "': stored keys describe " + std::to_string(keys->frame_count()) +
          " frames at " + std::to_string(keys->fps) + " fps; its frames are " +
          std::to_string(info.frame_count) + " at " + std::to_string(info.fps));
    }
  }
  MOTIONKB_RETURN_IF_ERROR(CheckAnalysisRows(db_, report));
  return report;
}

}  // namespace motionkb
