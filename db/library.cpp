#include "db/library.h"
// Library: opening and migrating the file, transactions and savepoints, tokens and upkeep.
// The records live beside it: library_skeletons, library_groups, library_clips, library_check.

#include <unistd.h>

#include <filesystem>

#include "base/utf8.h"
#include "db/library_schema.h"

namespace motionkb {
namespace {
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

}  // namespace motionkb
