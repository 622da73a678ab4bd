#pragma once
// A thin RAII layer over the SQLite C API: a connection and prepared statements.
// Not thread-safe: one Database per thread (SQLite's WAL mode lets several exist at once).

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "base/status.h"

namespace motionkb::sqlite {

// What a connection knows about the write transaction its owner opened (Library::Transaction):
// SQLite rolls a whole transaction back by itself on some errors (SQLITE_FULL, SQLITE_IOERR,
// SQLITE_NOMEM and the like: see sqlite3_get_autocommit), after which every later statement
// would commit on its own. While guarded, the first such error is kept, and a commit other
// than the owner's own COMMIT is refused (the commit hook turns it into a rollback), so nothing
// after the error can be stored. At a stable address (the hooks and statements point at it).
struct ConnectionState {
  sqlite3* db = nullptr;
  bool guarded = false;     // a Library::Transaction is open
  bool committing = false;  // the owner's COMMIT is running: the one commit allowed
  // While guarded: the first error after which SQLite rolled the transaction back (or might
  // have: an I/O, disk-full, out-of-memory or corruption error), as a Status naming it.
  Status broken;
  // The last error after which SQLite had rolled back whatever transaction was open, guarded
  // or not (a savepoint outside a transaction reports it).
  Status rolled_back;
  // Called with every failed step or exec: `rc` the extended result code.
  void NoteFailure(int rc, const Status& failure);
};

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, sqlite3_stmt* stmt, ConnectionState* state = nullptr)
      : db_(db), stmt_(stmt), state_(state) {}
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Binds parameters by 1-based index. Text and blobs are copied by SQLite.
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view text);
  Statement& BindBlob(int index, std::span<const uint8_t> bytes);
  Statement& BindNull(int index);

  // Steps once: true with a row, false when done; a failure lands in *status.
  bool Step(Status* status);
  // Steps to completion expecting no rows.
  Status Run();
  // Resets for re-use and clears bindings.
  void Reset();

  int64_t ColumnInt(int col) const { return sqlite3_column_int64(stmt_, col); }
  double ColumnDouble(int col) const { return sqlite3_column_double(stmt_, col); }
  bool ColumnIsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string ColumnText(int col) const;
  std::span<const uint8_t> ColumnBlob(int col) const;  // valid until the next Step or Reset

 private:
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  ConnectionState* state_ = nullptr;
};

// How to open a connection.
struct OpenFlags {
  bool create = false;     // create the file when it does not exist
  bool read_only = false;  // open it read-only
  std::string vfs;  // the SQLite VFS to use by name ("" for the default; tests inject faults)
  // Read-only, and nobody changes the file while it is open: no locks, no -shm (SQLite's
  // "immutable" URI parameter). For reading a library in a folder that cannot be written.
  bool immutable = false;
};

class Database {
 public:
  Database() = default;
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // Opens (and with `create`, creates) the file; `read_only` opens it read-only.
  static Result<Database> Open(const std::string& path, const OpenFlags& flags);

  // Runs one or more statements that return no rows of interest.
  Status Exec(std::string_view sql);
  Result<Statement> Prepare(std::string_view sql);
  int64_t LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
  int Changes() const { return sqlite3_changes(db_); }
  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }

  // "path: message" for the last error on this connection.
  Status Error(std::string_view what) const;

  // True while SQLite has a transaction open on this connection (not autocommit).
  bool InTransaction() const { return db_ != nullptr && sqlite3_get_autocommit(db_) == 0; }
  ConnectionState& state() { return *state_; }
  const ConnectionState& state() const { return *state_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::unique_ptr<ConnectionState> state_;
};

}  // namespace motionkb::sqlite
