#pragma once
// A test-only SQLite VFS that wraps the default one and fails a chosen write, in the spirit of
// SQLite's own I/O-error tests (test_vfs.c, "ioerr") and LevelDB's Env seam: the library opens
// its file through it by name (OpenOptions::vfs), counts the write operations an operation
// performs in a clean run, and is then run once for every N with the Nth of them failing.
//
// Write operations are xWrite, xTruncate and xSync on every file SQLite opens through the VFS
// (the library, its WAL, a journal). A fault answers SQLITE_IOERR_WRITE (SQLITE_IOERR_TRUNCATE,
// SQLITE_IOERR_FSYNC for the others) or SQLITE_FULL without touching the file; a persistent
// fault keeps failing every later write, as a full disk does, until the VFS is disarmed.
//
// It lives in tests/ rather than db/: the library's only seam is the VFS name, so the shipped
// binary carries no fault code. Not thread-safe: tests drive one connection at a time.

#include <cstdint>

namespace motionkb::testing {

class FaultVfs {
 public:
  enum class Fault { kIoError, kDiskFull };

  // The VFS's name for OpenOptions::vfs; registered (not as the default) on first use.
  static const char* Name();

  // Counts write operations from now on and fails none.
  static void Count();
  // Counts from now on and fails the `n`th write operation (1-based) with `fault`; with
  // `persistent`, every write after it fails too.
  static void FailAt(int64_t n, Fault fault, bool persistent);
  // Write operations seen since Count or FailAt.
  static int64_t writes();
  // Write operations failed since Count or FailAt.
  static int64_t failures();
};

}  // namespace motionkb::testing
