#include "db/sqlite.h"

#include <utility>

namespace motionkb::sqlite {
namespace {

// sqlite3_commit_hook: a non-zero answer turns the commit into a rollback. While a
// Library::Transaction is open only its own COMMIT may commit; any other commit can only be a
// statement running in autocommit mode after SQLite rolled the transaction back by itself.
int RefuseStrayCommit(void* arg) {
  const auto* state = static_cast<const ConnectionState*>(arg);
  return state->guarded && !state->committing ? 1 : 0;
}

}  // namespace

void ConnectionState::NoteFailure(int rc, const Status& failure) {
  const bool rolled_back_now = db != nullptr && sqlite3_get_autocommit(db) != 0;
  // The errors after which SQLite may roll back the whole transaction (sqlite3_get_autocommit's
  // documentation), and corruption: after any of them the transaction is not to be trusted,
  // whether SQLite rolled it back or only the statement.
  const int primary = rc & 0xff;
  const bool may_roll_back = primary == SQLITE_FULL || primary == SQLITE_IOERR ||
                             primary == SQLITE_NOMEM || primary == SQLITE_CORRUPT ||
                             primary == SQLITE_NOTADB || primary == SQLITE_INTERRUPT;
  if (rolled_back_now) rolled_back = failure;
  if (guarded && broken.ok() && (rolled_back_now || may_roll_back)) broken = failure;
}

Statement::Statement(Statement&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      stmt_(std::exchange(other.stmt_, nullptr)),
      state_(std::exchange(other.state_, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = std::exchange(other.db_, nullptr);
    stmt_ = std::exchange(other.stmt_, nullptr);
    state_ = std::exchange(other.state_, nullptr);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::Bind(int index, int64_t value) {
  sqlite3_bind_int64(stmt_, index, value);
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  sqlite3_bind_double(stmt_, index, value);
  return *this;
}

Statement& Statement::Bind(int index, std::string_view text) {
  // A default-constructed string_view has a null data pointer, which SQLite would bind as
  // NULL rather than as the empty string.
  sqlite3_bind_text64(stmt_, index, text.data() != nullptr ? text.data() : "", text.size(),
                      SQLITE_TRANSIENT, SQLITE_UTF8);
  return *this;
}

Statement& Statement::BindBlob(int index, std::span<const uint8_t> bytes) {
  // SQLITE_STATIC: callers keep the bytes alive until the statement has run.
  sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_STATIC);
  return *this;
}

Statement& Statement::BindNull(int index) {
  sqlite3_bind_null(stmt_, index);
  return *this;
}

bool Statement::Step(Status* status) {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) {
    *status = Status::IoError(std::string("SQLite: ") + sqlite3_errmsg(db_));
    if (state_ != nullptr) state_->NoteFailure(sqlite3_extended_errcode(db_), *status);
  }
  return false;
}

Status Statement::Run() {
  Status status;
  while (Step(&status)) {
  }
  Reset();
  return status;
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Statement::ColumnText(int col) const {
  const unsigned char* text = sqlite3_column_text(stmt_, col);
  if (text == nullptr) return {};
  return {reinterpret_cast<const char*>(text),
          static_cast<size_t>(sqlite3_column_bytes(stmt_, col))};
}

std::span<const uint8_t> Statement::ColumnBlob(int col) const {
  const void* data = sqlite3_column_blob(stmt_, col);
  const int size = sqlite3_column_bytes(stmt_, col);
  if (data == nullptr) return {};
  return {static_cast<const uint8_t*>(data), static_cast<size_t>(size)};
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      state_(std::move(other.state_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    state_ = std::move(other.state_);
  }
  return *this;
}

Database::~Database() { sqlite3_close_v2(db_); }

Result<Database> Database::Open(const std::string& path, const OpenFlags& open) {
  Database db;
  db.path_ = path;
  int flags = SQLITE_OPEN_NOMUTEX;
  flags |= open.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (open.create && !open.read_only) flags |= SQLITE_OPEN_CREATE;
  if (!open.vfs.empty() && sqlite3_vfs_find(open.vfs.c_str()) == nullptr) {
    return Status::InvalidArgument(path + ": no SQLite VFS named '" + open.vfs + "'");
  }
  std::string name = path;
  if (open.immutable) {
    // A URI; '?', '#' and '%' in the path must be escaped there.
    name = "file:";
    for (char c : path) {
      if (c == '?' || c == '#' || c == '%') {
        static constexpr char kHex[] = "0123456789ABCDEF";
        name += '%';
        name += kHex[static_cast<unsigned char>(c) >> 4];
        name += kHex[static_cast<unsigned char>(c) & 15];
      } else {
        name += c;
      }
    }
    name += "?immutable=1";
    flags = SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_READONLY | SQLITE_OPEN_URI;
  }
  const int rc =
      sqlite3_open_v2(name.c_str(), &db.db_, flags, open.vfs.empty() ? nullptr : open.vfs.c_str());
  if (rc != SQLITE_OK) {
    std::string message = db.db_ ? sqlite3_errmsg(db.db_) : sqlite3_errstr(rc);
    if ((rc & 0xff) == SQLITE_CANTOPEN && !open.create) {
      return Status::NotFound(path + ": no library here (run 'motionkb init' to create one)");
    }
    return Status::IoError(path + ": cannot open: " + message);
  }
  sqlite3_extended_result_codes(db.db_, 1);
  db.state_ = std::make_unique<ConnectionState>();
  db.state_->db = db.db_;
  sqlite3_commit_hook(db.db_, RefuseStrayCommit, db.state_.get());
  return db;
}

Status Database::Exec(std::string_view sql) {
  char* error = nullptr;
  const std::string text(sql);
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    Status failure = Status::IoError(path_ + ": " + message);
    if (state_ != nullptr) state_->NoteFailure(sqlite3_extended_errcode(db_), failure);
    return failure;
  }
  return Status::Ok();
}

Result<Statement> Database::Prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                         &stmt, nullptr) != SQLITE_OK) {
    Status failure = Error("preparing '" + std::string(sql.substr(0, 60)) + "'");
    if (state_ != nullptr) state_->NoteFailure(sqlite3_extended_errcode(db_), failure);
    return failure;
  }
  return Statement(db_, stmt, state_.get());
}

Status Database::Error(std::string_view what) const {
  return Status::IoError(path_ + ": " + std::string(what) + ": " + sqlite3_errmsg(db_));
}

}  // namespace motionkb::sqlite
