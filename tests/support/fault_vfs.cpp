#include "tests/support/fault_vfs.h"

#include <sqlite3.h>

#include <cstring>

namespace motionkb::testing {
namespace {

struct State {
  int64_t writes = 0;
  int64_t failures = 0;
  int64_t fail_at = 0;  // 0: never
  FaultVfs::Fault fault = FaultVfs::Fault::kIoError;
  bool persistent = false;
};
State g_state;

// The file SQLite sees: our methods in front, the default VFS's file right behind.
struct FaultFile {
  sqlite3_file base;
  sqlite3_file* real;
};

sqlite3_vfs* g_real = nullptr;

// Counts one write operation; SQLITE_OK to let it through, else the error to answer.
int Inject(int io_error) {
  const int64_t n = ++g_state.writes;
  const bool fail =
      g_state.fail_at > 0 && (n == g_state.fail_at || (g_state.persistent && n > g_state.fail_at));
  if (!fail) return SQLITE_OK;
  ++g_state.failures;
  return g_state.fault == FaultVfs::Fault::kDiskFull ? SQLITE_FULL : io_error;
}

sqlite3_file* Real(sqlite3_file* file) { return reinterpret_cast<FaultFile*>(file)->real; }

int Close(sqlite3_file* file) { return Real(file)->pMethods->xClose(Real(file)); }
int Read(sqlite3_file* file, void* buffer, int amount, sqlite3_int64 offset) {
  return Real(file)->pMethods->xRead(Real(file), buffer, amount, offset);
}
int Write(sqlite3_file* file, const void* buffer, int amount, sqlite3_int64 offset) {
  if (int rc = Inject(SQLITE_IOERR_WRITE); rc != SQLITE_OK) return rc;
  return Real(file)->pMethods->xWrite(Real(file), buffer, amount, offset);
}
int Truncate(sqlite3_file* file, sqlite3_int64 size) {
  if (int rc = Inject(SQLITE_IOERR_TRUNCATE); rc != SQLITE_OK) return rc;
  return Real(file)->pMethods->xTruncate(Real(file), size);
}
int Sync(sqlite3_file* file, int flags) {
  if (int rc = Inject(SQLITE_IOERR_FSYNC); rc != SQLITE_OK) return rc;
  return Real(file)->pMethods->xSync(Real(file), flags);
}
int FileSize(sqlite3_file* file, sqlite3_int64* size) {
  return Real(file)->pMethods->xFileSize(Real(file), size);
}
int Lock(sqlite3_file* file, int level) { return Real(file)->pMethods->xLock(Real(file), level); }
int Unlock(sqlite3_file* file, int level) {
  return Real(file)->pMethods->xUnlock(Real(file), level);
}
int CheckReservedLock(sqlite3_file* file, int* out) {
  return Real(file)->pMethods->xCheckReservedLock(Real(file), out);
}
int FileControl(sqlite3_file* file, int op, void* arg) {
  return Real(file)->pMethods->xFileControl(Real(file), op, arg);
}
int SectorSize(sqlite3_file* file) { return Real(file)->pMethods->xSectorSize(Real(file)); }
int DeviceCharacteristics(sqlite3_file* file) {
  return Real(file)->pMethods->xDeviceCharacteristics(Real(file));
}
int ShmMap(sqlite3_file* file, int region, int size, int extend, void volatile** out) {
  return Real(file)->pMethods->xShmMap(Real(file), region, size, extend, out);
}
int ShmLock(sqlite3_file* file, int offset, int n, int flags) {
  return Real(file)->pMethods->xShmLock(Real(file), offset, n, flags);
}
void ShmBarrier(sqlite3_file* file) { Real(file)->pMethods->xShmBarrier(Real(file)); }
int ShmUnmap(sqlite3_file* file, int delete_flag) {
  return Real(file)->pMethods->xShmUnmap(Real(file), delete_flag);
}
int Fetch(sqlite3_file* file, sqlite3_int64 offset, int amount, void** out) {
  return Real(file)->pMethods->xFetch(Real(file), offset, amount, out);
}
int Unfetch(sqlite3_file* file, sqlite3_int64 offset, void* page) {
  return Real(file)->pMethods->xUnfetch(Real(file), offset, page);
}

// Version 3 methods; Open hands out a version no newer than the real file's, so SQLite never
// calls a method the real file lacks.
const sqlite3_io_methods kMethods[4] = {
    {},
    {1, Close, Read, Write, Truncate, Sync, FileSize, Lock, Unlock, CheckReservedLock, FileControl,
     SectorSize, DeviceCharacteristics, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr},
    {2, Close, Read, Write, Truncate, Sync, FileSize, Lock, Unlock, CheckReservedLock, FileControl,
     SectorSize, DeviceCharacteristics, ShmMap, ShmLock, ShmBarrier, ShmUnmap, nullptr, nullptr},
    {3, Close, Read, Write, Truncate, Sync, FileSize, Lock, Unlock, CheckReservedLock, FileControl,
     SectorSize, DeviceCharacteristics, ShmMap, ShmLock, ShmBarrier, ShmUnmap, Fetch, Unfetch},
};

int Open(sqlite3_vfs* vfs, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  (void)vfs;
  auto* fault = reinterpret_cast<FaultFile*>(file);
  fault->real = reinterpret_cast<sqlite3_file*>(fault + 1);
  const int rc = g_real->xOpen(g_real, name, fault->real, flags, out_flags);
  if (rc != SQLITE_OK || fault->real->pMethods == nullptr) {
    fault->base.pMethods = nullptr;  // SQLite does not close a file that failed to open
    return rc;
  }
  const int version = fault->real->pMethods->iVersion;
  fault->base.pMethods = &kMethods[version < 1 ? 1 : version > 3 ? 3 : version];
  return SQLITE_OK;
}

sqlite3_vfs* Registered() {
  static sqlite3_vfs* vfs = [] {
    g_real = sqlite3_vfs_find(nullptr);
    static sqlite3_vfs wrapper = *g_real;
    wrapper.zName = "motionkb-fault";
    wrapper.szOsFile = static_cast<int>(sizeof(FaultFile)) + g_real->szOsFile;
    wrapper.pNext = nullptr;
    wrapper.xOpen = Open;
    // The real VFS's other methods (delete, access, randomness, time) take the VFS pointer;
    // the unix VFS reads only its own fields through it, which the copy carries.
    sqlite3_vfs_register(&wrapper, /*makeDflt=*/0);
    return &wrapper;
  }();
  return vfs;
}

}  // namespace

const char* FaultVfs::Name() { return Registered()->zName; }

void FaultVfs::Count() {
  Registered();
  g_state = State{};
}

void FaultVfs::FailAt(int64_t n, Fault fault, bool persistent) {
  Registered();
  g_state = State{.fail_at = n, .fault = fault, .persistent = persistent};
}

int64_t FaultVfs::writes() { return g_state.writes; }
int64_t FaultVfs::failures() { return g_state.failures; }

}  // namespace motionkb::testing
