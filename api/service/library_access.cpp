// The service's library connections: the writer and its lock, the pool of readers and their
// snapshots, and the search index reloaded after commits (Service::Impl, server_internal.h).

#include <filesystem>
#include <memory>
#include <mutex>

#include "api/service/server_internal.h"

namespace motionkb {

ReaderPool::Lease::~Lease() {
  if (library_ == nullptr) return;
  std::lock_guard<std::mutex> lock(pool_->mutex_);
  pool_->idle_.push_back(std::move(library_));
}

Result<ReaderPool::Lease> ReaderPool::Acquire() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!idle_.empty()) {
      std::unique_ptr<Library> library = std::move(idle_.back());
      idle_.pop_back();
      return Lease(this, std::move(library));
    }
  }
  OpenOptions options;
  options.create_if_missing = false;
  options.read_only = true;
  auto library = Library::Open(path_, options);
  if (!library.ok()) return library.status();
  return Lease(this, std::move(library).value());
}

void ReaderPool::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  idle_.clear();
}

// The writer connection, a read-only probe, the tokens, the access log and the search index:
// a library whose index cannot load fails here, before the service listens.
Status Service::Impl::OpenLibrary() {
  OpenOptions open;
  open.create_if_missing = false;
  // A write waits as long for another process's write lock (an import) as for this
  // service's own writer: limits.writer_wait, then 503.
  open.busy_timeout = options_.limits.writer_wait;
  std::error_code ec;
  if (!std::filesystem::exists(options_.library, ec)) {
    return Status::NotFound(options_.library +
                            ": no such library (create one with motionkb init or import)");
  }
  auto writer = Library::Open(options_.library, open);  // migrates an older file
  if (!writer.ok()) return writer.status();
  writer_ = std::move(writer).value();
  // Readers open lazily, but one now proves that read-only opens work on this file.
  {
    auto probe = readers_.Acquire();
    if (!probe.ok()) return probe.status();
  }
  if (!options_.tokens_file.empty()) {
    auto verifier = TokenVerifier::FromFile(options_.tokens_file);
    if (!verifier.ok()) return verifier.status();
    tokens_ = std::move(verifier).value();
  } else {
    tokens_ = TokenVerifier::FromLibrary([this](const std::string& hash) -> Result<TokenRecord> {
      auto lease = readers_.Acquire();
      if (!lease.ok()) return lease.status();
      return (*lease)->FindToken(hash);
    });
  }
  MOTIONKB_RETURN_IF_ERROR(log_.Open(options_.access_log));
  {  // loaded now, so that a library whose index cannot load fails here
    OpenOptions watch;
    watch.create_if_missing = false;
    watch.read_only = true;
    auto watcher = Library::Open(options_.library, watch);
    if (!watcher.ok()) return watcher.status();
    watcher_ = std::move(watcher).value();
    auto version = watcher_->DataVersion();
    if (!version.ok()) return version.status();
    index_data_version_ = *version;
    auto index = ClipIndex::Load(*writer_);
    if (!index.ok()) return index.status();
    index_ = std::make_shared<const ClipIndex>(std::move(index).value());
  }
  return Status::Ok();
}

std::shared_ptr<const ClipIndex> Service::Impl::Index() {
  std::lock_guard<std::mutex> lock(index_mutex_);
  // Any commit since the index was loaded, by this service or any other connection: the
  // watcher's data_version moves for all of them (it never writes itself). Read before the
  // load, whose snapshot is then at least as new; a commit in between only costs another load.
  Result<int64_t> version = watcher_->DataVersion();
  if (!version.ok()) {
    std::fprintf(stderr, "motionkb: cannot tell whether the library changed: %s\n",
                 version.status().message().c_str());
  } else if (*version != index_data_version_) {
    index_stale_ = true;
  }
  if (index_stale_) {
    // Loaded here, once for any number of writes before it, rather than after every write:
    // a load reads every clip and gait cycle, which made each upload's latency grow with the
    // library (bench upload). Callers wait for it, so a read after a write sees the write.
    auto lease = readers_.Acquire();
    auto index = lease.ok() ? ClipIndex::Load(**lease) : Result<ClipIndex>(lease.status());
    if (index.ok()) {
      index_ = std::make_shared<const ClipIndex>(std::move(index).value());
      index_stale_ = false;
      if (version.ok()) index_data_version_ = *version;
      // (Without a version, the next call asks again and loads again when it moved.)
    } else {  // the last index serves; the next call tries again
      std::fprintf(stderr, "motionkb: the search index did not reload: %s\n",
                   index.status().message().c_str());
    }
  }
  return index_;
}

Status Service::Impl::ReloadIndex() {
  std::lock_guard<std::mutex> lock(index_mutex_);
  index_stale_ = true;
  return Status::Ok();
}

Problem Service::Impl::CommitAndReload(Library::Transaction& transaction) {
  if (Status s = transaction.Commit(); !s.ok()) return FromStatus(s);
  if (Status s = ReloadIndex(); !s.ok()) return FromStatus(s);
  return {};
}

Problem Service::Impl::LockWriter(std::unique_lock<std::timed_mutex>& lock,
                                  httplib::Response& res) {
  lock = std::unique_lock<std::timed_mutex>(writer_mutex_, std::defer_lock);
  if (!lock.try_lock_for(options_.limits.writer_wait)) {
    res.set_header("Retry-After", "5");
    return MakeProblem(503, "the library is busy with another write; try again");
  }
  return {};
}

Problem Service::Impl::ReadSnapshot(Snapshot& snapshot) {
  auto acquired = readers_.Acquire();
  if (!acquired.ok()) return FromStatus(acquired.status());
  snapshot.lease.emplace(std::move(acquired).value());
  auto begun = snapshot->BeginReadTransaction();
  if (!begun.ok()) return FromStatus(begun.status());
  snapshot.transaction.emplace(std::move(begun).value());
  return {};
}

Problem Service::Impl::ReadClipSnapshot(Snapshot& snapshot, const std::string& id,
                                        std::optional<ClipInfo>& info) {
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto found = snapshot->FindClip(id);
  if (!found.ok()) return FromStatus(found.status());
  info = std::move(found).value();
  return {};
}

}  // namespace motionkb
