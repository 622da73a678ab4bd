#include "db/library.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <unordered_map>

#include "base/content_hash.h"
#include "base/utf8.h"
#include "db/frame_blob.h"
#include "db/keyframe_blob.h"
#include "db/library_schema.h"
#include "motion/group_path.h"
#include "motion/names.h"

namespace motionkb {
namespace {

// Hash of what must match exactly for two skeletons to share a record.
std::string StructureKey(const Skeleton& skeleton) {
  std::string text;
  for (const Joint& joint : skeleton.joints) {
    text += joint.name;
    text += '\x1f';
    text += std::to_string(joint.parent);
    text += '\x1e';
  }
  text += "end_sites:";
  for (const EndSite& site : skeleton.end_sites) {
    text += std::to_string(site.parent);
    text += ',';
  }
  return ContentHash(text);
}

std::string_view LastSegment(std::string_view path) {
  const size_t slash = path.rfind('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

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

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }
bool Writable(const std::string& path) { return ::access(path.c_str(), W_OK) == 0; }
std::string FolderOf(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// Why the library at `path` cannot be opened for writing, or "" when it can as far as the
// permissions tell. SQLite would open a read-only file read-only without saying so, and in a
// folder it cannot write it cannot create the library's -wal and -shm: either way the first
// write (or WAL read) fails with "attempt to write a readonly database".
std::string WriteAccessProblem(const std::string& path) {
  if (Exists(path) && !Writable(path)) return "the library file is read-only";
  const std::string folder = FolderOf(path);
  if (Writable(folder)) return "";
  if (!Exists(path)) return "the folder " + folder + " is not writable";
  const bool side_files = Exists(path + "-wal") && Writable(path + "-wal") &&
                          Exists(path + "-shm") && Writable(path + "-shm");
  if (side_files) return "";
  return "the folder " + folder + " is not writable, and SQLite keeps the library's " +
         "write-ahead log and its index beside it (" + path + "-wal, " + path + "-shm)";
}

}  // namespace

// ---------------------------------------------------------------- open and migrate

Result<std::unique_ptr<Library>> Library::Open(const std::string& path,
                                               const OpenOptions& options) {
  sqlite::OpenFlags flags{
      .create = options.create_if_missing, .read_only = options.read_only, .vfs = options.vfs};
  if (!options.read_only) {
    if (std::string problem = WriteAccessProblem(path); !problem.empty()) {
      return Status::FailedPrecondition(path + ": cannot write: " + problem +
                                        "; commands that only read work");
    }
  } else if (Exists(path) && !Writable(FolderOf(path)) && !Exists(path + "-shm")) {
    // SQLite reads a WAL library through its -shm index, which it cannot create in a folder it
    // cannot write ("attempt to write a readonly database"). Without a write-ahead log the
    // main file holds every commit, so it is read as immutable: as it is now (nobody can write
    // it through this folder without creating the log).
    std::error_code ec;
    const auto wal = std::filesystem::file_size(path + "-wal", ec);
    if (!ec && wal > 0) {
      return Status::FailedPrecondition(
          path + ": cannot read: the folder " + FolderOf(path) +
          " is not writable, and the library has a write-ahead log (" + path +
          "-wal) but no -shm index beside it, which SQLite must create to read the log; run any "
          "command once with write access there to fold the log into the library");
    }
    flags.immutable = true;
  }
  auto db = sqlite::Database::Open(path, flags);
  if (!db.ok()) return db.status();
  std::unique_ptr<Library> library(new Library(std::move(db).value()));
  sqlite::Database& conn = library->db_;
  library->busy_timeout_ms_ = std::max<int64_t>(0, options.busy_timeout.count());
  MOTIONKB_RETURN_IF_ERROR(
      conn.Exec("PRAGMA busy_timeout = " + std::to_string(library->busy_timeout_ms_) +
                "; PRAGMA foreign_keys = ON;"));
  // Migrate first: it recognizes files that are not libraries before anything writes to them.
  MOTIONKB_RETURN_IF_ERROR(library->Migrate(options.read_only));
  if (!options.read_only) {
    // WAL: readers never block the writer; FULL: a commit survives power loss.
    MOTIONKB_RETURN_IF_ERROR(conn.Exec("PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL;"));
    // Clips stored before the analysis tables existed are analysed once, now.
    if (library->migrated_from_ > 0 && library->migrated_from_ < 3) {
      MOTIONKB_RETURN_IF_ERROR(library->AnalyzeUnanalyzedClips());
    }
  }
  return library;
}

Library::~Library() = default;

Status Library::Migrate(bool read_only) {
  // A file that is not SQLite fails here, on the first read.
  // Only a file that is not a database is "not a library"; any other failure (a read-only
  // file or folder, an I/O error) is said as it is.
  auto not_a_library = [&](const Status& failure) {
    if ((sqlite3_extended_errcode(db_.handle()) & 0xff) == SQLITE_NOTADB) {
      return Status::InvalidArgument(path() + ": not a motionkb library (" + failure.message() +
                                     ")");
    }
    return Status::IoError(path() + ": cannot read: " + failure.message());
  };
  auto probe = db_.Prepare("SELECT count(*) FROM sqlite_master WHERE name = 'schema_version'");
  if (!probe.ok()) return not_a_library(probe.status());
  Status status;
  if (!probe->Step(&status)) return not_a_library(status);
  const bool has_version_table = probe->ColumnInt(0) > 0;
  probe->Reset();
  if (has_version_table) {
    // Exactly one row holding a whole number from 0 up: anything else is refused by name
    // rather than read as some version (a second row, a negative, text, a real, NULL).
    auto version =
        db_.Prepare("SELECT quote(version), typeof(version), version FROM schema_version");
    if (!version.ok()) return version.status();
    std::vector<std::string> values;
    int64_t found = 0;
    bool whole = false;
    while (version->Step(&status)) {
      values.push_back(version->ColumnText(0));
      whole = version->ColumnText(1) == "integer";
      found = version->ColumnInt(2);
    }
    if (!status.ok()) return status;
    if (values.empty()) return Status::Corruption(path() + ": schema_version table is empty");
    if (values.size() > 1) {
      std::string listed;
      for (const std::string& v : values) listed += (listed.empty() ? "" : ", ") + v;
      return Status::Corruption(path() + ": schema_version has " + std::to_string(values.size()) +
                                " rows (" + listed + "); a library has exactly one");
    }
    if (!whole || found < 0 || found > std::numeric_limits<int>::max()) {
      return Status::Corruption(path() + ": schema_version is " + values.front() +
                                ", not a schema version (a whole number from 0 up)");
    }
    schema_version_ = static_cast<int>(found);
  } else {
    auto any = db_.Prepare("SELECT count(*) FROM sqlite_master");
    if (!any.ok()) return any.status();
    any->Step(&status);
    if (any->ColumnInt(0) > 0) {
      return Status::InvalidArgument(path() +
                                     ": an SQLite file but not a motionkb library (no "
                                     "schema_version table)");
    }
    schema_version_ = 0;
  }
  const auto migrations = LibraryMigrations();
  if (schema_version_ > static_cast<int>(migrations.size())) {
    return Status::FailedPrecondition(path() + ": written by a newer motionkb (schema version " +
                                      std::to_string(schema_version_) +
                                      "; this build knows up to " +
                                      std::to_string(migrations.size()) + ")");
  }
  if (schema_version_ == static_cast<int>(migrations.size())) return Status::Ok();
  if (read_only) {
    return Status::FailedPrecondition(path() + ": schema version " +
                                      std::to_string(schema_version_) +
                                      " needs a migration, which a read-only open cannot do");
  }
  MOTIONKB_RETURN_IF_ERROR(db_.Exec("BEGIN IMMEDIATE"));
  migrated_from_ = schema_version_;
  Status result;
  if (schema_version_ == 0) {
    result = db_.Exec(
        "CREATE TABLE schema_version (version INTEGER NOT NULL);"
        "INSERT INTO schema_version VALUES (0);");
  }
  for (size_t v = schema_version_; result.ok() && v < migrations.size(); ++v) {
    result = db_.Exec(migrations[v]);
    if (result.ok()) {
      result = db_.Exec("UPDATE schema_version SET version = " + std::to_string(v + 1));
    }
  }
  if (!result.ok()) {
    (void)db_.Exec("ROLLBACK");
    return result;
  }
  MOTIONKB_RETURN_IF_ERROR(db_.Exec("COMMIT"));
  schema_version_ = static_cast<int>(migrations.size());
  return Status::Ok();
}

// ---------------------------------------------------------------- transactions

Library::Transaction::Transaction(Transaction&& other) noexcept
    : library_(std::exchange(other.library_, nullptr)), write_(other.write_) {}

Library::Transaction::~Transaction() {
  if (library_ == nullptr) return;
  sqlite::Database& db = library_->db_;
  if (write_) db.state().guarded = false;
  if (db.InTransaction()) (void)db.Exec("ROLLBACK");
}

Status Library::Transaction::status() const {
  if (library_ == nullptr || !write_) return Status::Ok();
  return library_->BrokenTransaction();
}

Status Library::BrokenTransaction() const {
  const sqlite::ConnectionState& state = db_.state();
  if (!state.guarded) return Status::Ok();
  if (!state.broken.ok()) return state.broken;
  if (!db_.InTransaction()) {  // ended without a noted error (a stray ROLLBACK)
    return Status::IoError(
        path() + ": the transaction was rolled back" +
        (state.rolled_back.ok() ? std::string() : " after: " + state.rolled_back.message()));
  }
  return Status::Ok();
}

Status Library::Transaction::Commit() {
  if (library_ == nullptr) return Status::FailedPrecondition("transaction already ended");
  Library* library = std::exchange(library_, nullptr);
  sqlite::Database& db = library->db_;
  if (!write_) {
    Status status = db.Exec("COMMIT");
    if (!status.ok() && db.InTransaction()) (void)db.Exec("ROLLBACK");
    return status;
  }
  sqlite::ConnectionState& state = db.state();
  Status broken = library->BrokenTransaction();
  if (!broken.ok()) {
    state.guarded = false;
    state.broken = Status::Ok();
    if (db.InTransaction()) (void)db.Exec("ROLLBACK");
    return Status(broken.code(), broken.message() + "; the transaction was rolled back");
  }
  state.committing = true;
  Status status = db.Exec("COMMIT");
  state.committing = false;
  state.guarded = false;
  if (!status.ok()) {
    if (db.InTransaction()) (void)db.Exec("ROLLBACK");
    return Status(status.code(),
                  "committing failed: " + status.message() + "; the transaction was rolled back");
  }
  return Status::Ok();
}

Result<Library::Transaction> Library::BeginTransaction() {
  // IMMEDIATE takes the write lock now, so a busy library fails here rather than mid-import.
  if (Status begun = db_.Exec("BEGIN IMMEDIATE"); !begun.ok()) {
    if ((sqlite3_extended_errcode(db_.handle()) & 0xff) != SQLITE_BUSY) return begun;
    return Status::IoError(path() +
                           ": another connection (another process's import or "
                           "service, say) held the write lock for longer than " +
                           std::to_string(busy_timeout_ms_) + " ms; try again (" + begun.message() +
                           ")");
  }
  db_.state().guarded = true;
  db_.state().broken = Status::Ok();
  return Transaction(this, /*write=*/true);
}

Library::Savepoint::Savepoint(Savepoint&& other) noexcept
    : library_(std::exchange(other.library_, nullptr)), name_(std::move(other.name_)) {}

Library::Savepoint::~Savepoint() {
  // Nothing to undo when SQLite rolled back the transaction the savepoint was in.
  if (library_ != nullptr && library_->db_.InTransaction()) {
    (void)library_->db_.Exec("ROLLBACK TO " + name_);
    (void)library_->db_.Exec("RELEASE " + name_);
  }
}

Status Library::Savepoint::Release() {
  if (library_ == nullptr) return Status::FailedPrecondition("savepoint already ended");
  sqlite::Database& db = library_->db_;
  if (!db.InTransaction()) {
    // RELEASE would fail with "no such savepoint"; say what happened instead.
    library_ = nullptr;
    const Status& cause = db.state().rolled_back;
    return Status(cause.ok() ? StatusCode::kIoError : cause.code(),
                  (cause.ok() ? db.path() + ": SQLite ended the transaction" : cause.message()) +
                      "; SQLite rolled back the transaction");
  }
  if (db.state().guarded && !db.state().broken.ok()) return db.state().broken;
  Status status = db.Exec("RELEASE " + name_);
  if (status.ok()) library_ = nullptr;
  return status;
}

Result<Library::Savepoint> Library::BeginSavepoint() {
  // Inside a broken transaction, SAVEPOINT would start a transaction of its own.
  if (Status broken = BrokenTransaction(); !broken.ok()) {
    return Status(broken.code(), broken.message() +
                                     "; the transaction was rolled back, so nothing more is "
                                     "stored in it");
  }
  std::string name = "mkb_sp" + std::to_string(++savepoint_counter_);
  MOTIONKB_RETURN_IF_ERROR(db_.Exec("SAVEPOINT " + name));
  return Savepoint(this, std::move(name));
}

Result<Library::Transaction> Library::BeginReadTransaction() {
  // A deferred transaction takes its snapshot at the first read, so read once now.
  MOTIONKB_RETURN_IF_ERROR(db_.Exec("BEGIN DEFERRED; SELECT count(*) FROM schema_version;"));
  return Transaction(this, /*write=*/false);
}

// ---------------------------------------------------------------- skeletons

Result<int64_t> Library::FindSkeletonLike(const Skeleton& skeleton,
                                          const std::string& structure_key) {
  auto candidates = db_.Prepare("SELECT id FROM skeletons WHERE structure_key = ? ORDER BY id");
  if (!candidates.ok()) return candidates.status();
  candidates->Bind(1, std::string_view(structure_key));
  std::vector<int64_t> ids;
  Status status;
  while (candidates->Step(&status)) ids.push_back(candidates->ColumnInt(0));
  if (!status.ok()) return status;
  for (int64_t id : ids) {
    auto stored = GetSkeleton(id);
    if (!stored.ok()) return stored.status();
    if (stored->unit_scale == skeleton.unit_scale &&
        stored->SameStructure(skeleton, kSkeletonTolerance)) {
      return id;
    }
  }
  return int64_t{0};
}

Result<int64_t> Library::PutSkeleton(const Skeleton& skeleton) {
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  const std::string key = StructureKey(skeleton);
  auto existing = FindSkeletonLike(skeleton, key);
  if (!existing.ok() || *existing != 0) return existing;

  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto insert = db_.Prepare(
      "INSERT INTO skeletons (name, joint_count, unit_scale, structure_key) VALUES (?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, std::string_view(skeleton.name))
      .Bind(2, int64_t{skeleton.joint_count()})
      .Bind(3, double{skeleton.unit_scale})
      .Bind(4, std::string_view(key));
  MOTIONKB_RETURN_IF_ERROR(insert->Run());
  const int64_t id = db_.LastInsertRowId();

  auto joint = db_.Prepare(
      "INSERT INTO joints (skeleton_id, idx, name, parent, offset_x, offset_y, offset_z, "
      "limit_order, limit_min_0, limit_min_1, limit_min_2, limit_max_0, limit_max_1, "
      "limit_max_2) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!joint.ok()) return joint.status();
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const Joint& jt = skeleton.joints[j];
    joint->Bind(1, id)
        .Bind(2, int64_t{j})
        .Bind(3, std::string_view(jt.name))
        .Bind(4, int64_t{jt.parent})
        .Bind(5, double{jt.offset.x})
        .Bind(6, double{jt.offset.y})
        .Bind(7, double{jt.offset.z});
    if (jt.limits) {
      joint->Bind(8, EulerOrderName(jt.limits->order));
      for (int a = 0; a < 3; ++a) {
        joint->Bind(9 + a, double{jt.limits->min[a]}).Bind(12 + a, double{jt.limits->max[a]});
      }
    }
    MOTIONKB_RETURN_IF_ERROR(joint->Run());
  }
  auto site = db_.Prepare(
      "INSERT INTO end_sites (skeleton_id, idx, parent, offset_x, offset_y, offset_z) "
      "VALUES (?, ?, ?, ?, ?, ?)");
  if (!site.ok()) return site.status();
  for (size_t s = 0; s < skeleton.end_sites.size(); ++s) {
    const EndSite& es = skeleton.end_sites[s];
    site->Bind(1, id)
        .Bind(2, static_cast<int64_t>(s))
        .Bind(3, int64_t{es.parent})
        .Bind(4, double{es.offset.x})
        .Bind(5, double{es.offset.y})
        .Bind(6, double{es.offset.z});
    MOTIONKB_RETURN_IF_ERROR(site->Run());
  }
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return id;
}

Result<Skeleton> Library::GetSkeleton(int64_t id) {
  auto head = db_.Prepare("SELECT name, joint_count, unit_scale FROM skeletons WHERE id = ?");
  if (!head.ok()) return head.status();
  head->Bind(1, id);
  Status status;
  if (!head->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("skeleton " + std::to_string(id) + " does not exist");
  }
  Skeleton skeleton;
  skeleton.id = id;
  skeleton.name = head->ColumnText(0);
  const int64_t joint_count = head->ColumnInt(1);
  skeleton.unit_scale = static_cast<float>(head->ColumnDouble(2));

  auto joints = db_.Prepare(
      "SELECT idx, name, parent, offset_x, offset_y, offset_z, limit_order, limit_min_0, "
      "limit_min_1, limit_min_2, limit_max_0, limit_max_1, limit_max_2 FROM joints "
      "WHERE skeleton_id = ? ORDER BY idx");
  if (!joints.ok()) return joints.status();
  joints->Bind(1, id);
  while (joints->Step(&status)) {
    if (joints->ColumnInt(0) != static_cast<int64_t>(skeleton.joints.size())) {
      return Status::Corruption("skeleton " + std::to_string(id) + " has a gap in its joints");
    }
    Joint joint;
    joint.name = joints->ColumnText(1);
    joint.parent = static_cast<int>(joints->ColumnInt(2));
    joint.offset = {static_cast<float>(joints->ColumnDouble(3)),
                    static_cast<float>(joints->ColumnDouble(4)),
                    static_cast<float>(joints->ColumnDouble(5))};
    if (!joints->ColumnIsNull(6)) {
      auto order = ParseEulerOrder(joints->ColumnText(6));
      if (!order) {
        return Status::Corruption("skeleton " + std::to_string(id) + " joint '" + joint.name +
                                  "' has an unknown limit order");
      }
      JointLimits limits;
      limits.order = *order;
      for (int a = 0; a < 3; ++a) {
        limits.min[a] = static_cast<float>(joints->ColumnDouble(7 + a));
        limits.max[a] = static_cast<float>(joints->ColumnDouble(10 + a));
      }
      joint.limits = limits;
    }
    skeleton.joints.push_back(std::move(joint));
  }
  if (!status.ok()) return status;
  if (static_cast<int64_t>(skeleton.joints.size()) != joint_count) {
    return Status::Corruption("skeleton " + std::to_string(id) + " lists " +
                              std::to_string(joint_count) + " joints but stores " +
                              std::to_string(skeleton.joints.size()));
  }
  auto sites = db_.Prepare(
      "SELECT parent, offset_x, offset_y, offset_z FROM end_sites WHERE skeleton_id = ? "
      "ORDER BY idx");
  if (!sites.ok()) return sites.status();
  sites->Bind(1, id);
  while (sites->Step(&status)) {
    skeleton.end_sites.push_back(
        {static_cast<int>(sites->ColumnInt(0)),
         {static_cast<float>(sites->ColumnDouble(1)), static_cast<float>(sites->ColumnDouble(2)),
          static_cast<float>(sites->ColumnDouble(3))}});
  }
  if (!status.ok()) return status;
  return skeleton;
}

Result<std::vector<SkeletonInfo>> Library::ListSkeletons() {
  auto rows = db_.Prepare(
      "SELECT s.id, s.name, s.joint_count, s.unit_scale, "
      "(SELECT count(*) FROM clips c WHERE c.skeleton_id = s.id) FROM skeletons s ORDER BY s.id");
  if (!rows.ok()) return rows.status();
  std::vector<SkeletonInfo> out;
  Status status;
  while (rows->Step(&status)) {
    out.push_back({rows->ColumnInt(0), rows->ColumnText(1), static_cast<int>(rows->ColumnInt(2)),
                   static_cast<float>(rows->ColumnDouble(3)), rows->ColumnInt(4)});
  }
  if (!status.ok()) return status;
  return out;
}

Status Library::RenameSkeleton(int64_t id, std::string_view new_name) {
  MOTIONKB_RETURN_IF_ERROR(CheckSkeletonName(new_name));
  auto find = db_.Prepare("SELECT id FROM skeletons WHERE id = ?");
  if (!find.ok()) return find.status();
  find->Bind(1, id);
  Status status;
  if (!find->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("skeleton #" + std::to_string(id) + " does not exist");
  }
  auto taken = db_.Prepare("SELECT id FROM skeletons WHERE name = ? AND id <> ? LIMIT 1");
  if (!taken.ok()) return taken.status();
  taken->Bind(1, new_name).Bind(2, id);
  if (taken->Step(&status)) {
    return Status::AlreadyExists("skeleton #" + std::to_string(taken->ColumnInt(0)) +
                                 " is already named '" + std::string(new_name) + "'");
  }
  if (!status.ok()) return status;
  auto update = db_.Prepare("UPDATE skeletons SET name = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, new_name).Bind(2, id);
  return update->Run();
}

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
  clip.id = info->id;
  clip.name = info->name;
  clip.group = info->group;
  clip.skeleton_id = info->skeleton_id;
  clip.fps = info->fps;
  clip.tags = info->tags;
  clip.description = info->description;
  clip.source_file = info->source_file;
  clip.content_hash = info->content_hash;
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
  keys.name = info->name;
  keys.group = info->group;
  keys.skeleton_id = info->skeleton_id;
  keys.tags = info->tags;
  keys.description = info->description;
  keys.source_file = info->source_file;
  keys.content_hash = info->content_hash;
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

// ---------------------------------------------------------------- group descriptions, limits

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

Status Library::SetJointLimits(int64_t skeleton_id,
                               const std::map<std::string, std::optional<JointLimits>>& limits) {
  auto skeleton = GetSkeleton(skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  for (const auto& [name, limit] : limits) {
    if (skeleton->FindJoint(name) < 0) {
      return Status::InvalidArgument("skeleton " + std::to_string(skeleton_id) + " has no joint '" +
                                     name + "'");
    }
    if (!limit) continue;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(limit->min[a]) || !std::isfinite(limit->max[a])) {
        return Status::InvalidArgument("joint '" + name + "': limits must be finite");
      }
      if (limit->min[a] > limit->max[a]) {
        return Status::InvalidArgument("joint '" + name + "': axis " + std::to_string(a) +
                                       " has min greater than max");
      }
    }
  }
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto update = db_.Prepare(
      "UPDATE joints SET limit_order = ?, limit_min_0 = ?, limit_min_1 = ?, limit_min_2 = ?, "
      "limit_max_0 = ?, limit_max_1 = ?, limit_max_2 = ? WHERE skeleton_id = ? AND name = ?");
  if (!update.ok()) return update.status();
  for (const auto& [name, limit] : limits) {
    if (limit) {
      update->Bind(1, EulerOrderName(limit->order));
      for (int a = 0; a < 3; ++a) {
        update->Bind(2 + a, double{limit->min[a]}).Bind(5 + a, double{limit->max[a]});
      }
    } else {
      for (int col = 1; col <= 7; ++col) update->BindNull(col);
    }
    update->Bind(8, skeleton_id).Bind(9, std::string_view(name));
    MOTIONKB_RETURN_IF_ERROR(update->Run());
  }
  return savepoint->Release();
}

// ---------------------------------------------------------------- tokens

Result<int64_t> Library::AddToken(std::string_view name, std::string_view role,
                                  std::string_view token_hash) {
  if (role != "reader" && role != "author" && role != "admin") {
    return Status::InvalidArgument("unknown role '" + std::string(role) +
                                   "' (reader, author or admin)");
  }
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(name, "token name"));
  if (token_hash.substr(0, 7) != "sha256:") {
    return Status::InvalidArgument("a token hash starts with 'sha256:'");
  }
  auto insert = db_.Prepare("INSERT INTO api_tokens (name, role, token_hash) VALUES (?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, name).Bind(2, role).Bind(3, token_hash);
  MOTIONKB_RETURN_IF_ERROR(insert->Run());
  return db_.LastInsertRowId();
}

namespace {
constexpr std::string_view kTokenSelect =
    "SELECT id, name, role, token_hash, created_at FROM api_tokens ";
TokenRecord TokenFromRow(const sqlite::Statement& row) {
  return {row.ColumnInt(0), row.ColumnText(1), row.ColumnText(2), row.ColumnText(3),
          row.ColumnText(4)};
}
}  // namespace

Result<std::vector<TokenRecord>> Library::ListTokens() {
  auto rows = db_.Prepare(std::string(kTokenSelect) + "ORDER BY id");
  if (!rows.ok()) return rows.status();
  std::vector<TokenRecord> out;
  Status status;
  while (rows->Step(&status)) out.push_back(TokenFromRow(*rows));
  if (!status.ok()) return status;
  return out;
}

Result<TokenRecord> Library::FindToken(std::string_view token_hash) {
  auto row = db_.Prepare(std::string(kTokenSelect) + "WHERE token_hash = ?");
  if (!row.ok()) return row.status();
  row->Bind(1, token_hash);
  Status status;
  if (!row->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("no such token");
  }
  return TokenFromRow(*row);
}

Status Library::RemoveToken(int64_t id) {
  auto remove = db_.Prepare("DELETE FROM api_tokens WHERE id = ?");
  if (!remove.ok()) return remove.status();
  remove->Bind(1, id);
  MOTIONKB_RETURN_IF_ERROR(remove->Run());
  if (db_.Changes() == 0)
    return Status::NotFound("token " + std::to_string(id) + " does not exist");
  return Status::Ok();
}

// ---------------------------------------------------------------- upkeep

Result<LibraryCounts> Library::Counts() {
  auto row = db_.Prepare(
      "SELECT (SELECT count(*) FROM clips), (SELECT count(*) FROM groups) - 1, "
      "(SELECT count(*) FROM skeletons), (SELECT coalesce(sum(frame_count), 0) FROM clips), "
      "(SELECT coalesce(sum(length(data)), 0) FROM clip_frames)");
  if (!row.ok()) return row.status();
  Status status;
  if (!row->Step(&status)) return status.ok() ? Status::Internal("no counts") : status;
  return LibraryCounts{row->ColumnInt(0), row->ColumnInt(1), row->ColumnInt(2), row->ColumnInt(3),
                       row->ColumnInt(4)};
}

Status Library::Checkpoint() { return db_.Exec("PRAGMA wal_checkpoint(TRUNCATE)"); }

Result<int64_t> Library::DataVersion() {
  auto row = db_.Prepare("PRAGMA data_version");
  if (!row.ok()) return row.status();
  Status status;
  if (!row->Step(&status)) return status.ok() ? Status::Internal("no data_version") : status;
  return row->ColumnInt(0);
}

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

Result<CheckReport> Library::Check() {
  CheckReport report;
  Status status;
  auto integrity = db_.Prepare("PRAGMA integrity_check");
  if (!integrity.ok()) return integrity.status();
  while (integrity->Step(&status)) {
    std::string line = integrity->ColumnText(0);
    if (line != "ok") report.problems.push_back("SQLite integrity: " + line);
  }
  if (!status.ok()) return status;
  for (const TextColumn& column : kTextColumns) {
    auto bad = FindBadText(db_, column);
    if (!bad.ok()) return bad.status();
    for (const BadText& text : *bad) {
      report.problems.push_back(CheckUtf8(text.bytes, text.row + " " + std::string(column.what) +
                                                          " '" + QuoteForMessage(text.bytes) + "'")
                                    .message() +
                                "; motionkb repair reads it as Latin-1");
    }
  }
  auto foreign = db_.Prepare("PRAGMA foreign_key_check");
  if (!foreign.ok()) return foreign.status();
  while (foreign->Step(&status)) {
    report.problems.push_back("foreign key: table " + foreign->ColumnText(0) + " row " +
                              std::to_string(foreign->ColumnInt(1)) + " refers to a missing " +
                              foreign->ColumnText(2) + " row");
  }
  if (!status.ok()) return status;
  auto groups =
      db_.Prepare("SELECT g.path, p.path FROM groups g LEFT JOIN groups p ON p.id = g.parent_id");
  if (!groups.ok()) return groups.status();
  while (groups->Step(&status)) {
    const std::string path = groups->ColumnText(0);
    const bool has_parent = !groups->ColumnIsNull(1);
    if (path.empty() ? has_parent : (!has_parent || groups->ColumnText(1) != GroupParent(path))) {
      report.problems.push_back("group '" + path + "' is not linked to its parent group");
    }
  }
  if (!status.ok()) return status;

  auto revisions = db_.Prepare(
      "SELECT c.name, c.revision FROM clips c WHERE NOT EXISTS (SELECT 1 FROM clip_revisions r "
      "WHERE r.clip_id = c.id AND r.revision = c.revision)");
  if (!revisions.ok()) return revisions.status();
  while (revisions->Step(&status)) {
    report.problems.push_back("clip '" + revisions->ColumnText(0) +
                              "' has no record of its revision " +
                              std::to_string(revisions->ColumnInt(1)));
  }
  if (!status.ok()) return status;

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
  // Every clip has an analysis, and its gait cycles lie inside the clip.
  auto analysis = db_.Prepare(
      "SELECT c.name, 'has no analysis (run motionkb analyze)' FROM clips c "
      "WHERE NOT EXISTS (SELECT 1 FROM clip_analysis a WHERE a.clip_id = c.id) "
      "UNION ALL SELECT c.name, 'has a gait cycle outside its frames (run motionkb analyze)' "
      "FROM clips c WHERE EXISTS (SELECT 1 FROM clip_segments s WHERE s.clip_id = c.id AND "
      "(s.first_frame < 0 OR s.last_frame >= c.frame_count))");
  if (!analysis.ok()) return analysis.status();
  while (analysis->Step(&status)) {
    report.problems.push_back("clip '" + analysis->ColumnText(0) + "' " + analysis->ColumnText(1));
  }
  if (!status.ok()) return status;
  return report;
}

}  // namespace motionkb
