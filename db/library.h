#pragma once
// The motion library: one SQLite file (WAL mode) holding skeletons, the group hierarchy and
// clips with their frames. The schema and its migrations are in db/library_schema.cpp and
// docs/library-format.md; the frames BLOB is specified in docs/frame-blob.md.
//
// Thread safety: a Library is one SQLite connection; use it from one thread at a time.
// Several Library objects (in one process or several) may open the same file: readers see
// the last commit, one writer at a time.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "db/clip.h"
#include "db/skeleton.h"
#include "db/sqlite.h"
#include "db/status.h"

namespace motionkb {

struct OpenOptions {
  bool create_if_missing = true;  // create an empty library when the file does not exist
  bool read_only = false;         // refuse every write
};

struct SkeletonInfo {
  int64_t id = 0;
  std::string name;
  int joint_count = 0;
  float unit_scale = 1.0f;
  int64_t clip_count = 0;
};

// A node of the group hierarchy with totals over its whole subtree.
struct GroupNode {
  std::string path;  // "" for the top level
  std::string name;  // last segment of the path
  std::string description;
  int64_t own_clips = 0;            // clips directly in this group
  int64_t clips = 0;                // clips in this group and below
  int64_t frames = 0;               // frames in this group and below
  double seconds = 0.0;             // duration in this group and below
  std::vector<GroupNode> children;  // sorted by name
};

struct PutClipOptions {
  bool replace = false;  // replace a clip of the same name instead of failing
};

// What `check` found; ok() when nothing.
struct CheckReport {
  std::vector<std::string> problems;
  int64_t clips_checked = 0;
  int64_t skeletons_checked = 0;
  bool ok() const { return problems.empty(); }
};

class Library {
 public:
  // The schema version this build writes; older files are migrated on open.
  static constexpr int kSchemaVersion = 1;
  // Skeletons whose offsets agree within this many metres share a record.
  static constexpr float kSkeletonTolerance = 1e-5f;

  static Result<std::unique_ptr<Library>> Open(const std::string& path,
                                               const OpenOptions& options = {});
  ~Library();
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;

  const std::string& path() const { return db_.path(); }
  int schema_version() const { return schema_version_; }

  // An open transaction; rolled back on destruction unless committed. Writes made without one
  // commit each on their own. Transactions do not nest; use Savepoint inside one.
  class Transaction {
   public:
    Transaction(Transaction&& other) noexcept;
    Transaction& operator=(Transaction&&) = delete;
    ~Transaction();
    Status Commit();

   private:
    friend class Library;
    explicit Transaction(Library* library) : library_(library) {}
    Library* library_;
  };
  Result<Transaction> BeginTransaction();

  // A savepoint: Release() keeps its writes, destruction without Release() undoes them.
  class Savepoint {
   public:
    Savepoint(Savepoint&& other) noexcept;
    Savepoint& operator=(Savepoint&&) = delete;
    ~Savepoint();
    Status Release();

   private:
    friend class Library;
    Savepoint(Library* library, std::string name) : library_(library), name_(std::move(name)) {}
    Library* library_;
    std::string name_;
  };
  Result<Savepoint> BeginSavepoint();

  // --- skeletons
  // Returns the id of a stored skeleton with the same structure, or stores this one.
  Result<int64_t> PutSkeleton(const Skeleton& skeleton);
  Result<Skeleton> GetSkeleton(int64_t id);
  Result<std::vector<SkeletonInfo>> ListSkeletons();

  // --- clips
  // Stores the clip (its skeleton must be stored: clip.skeleton_id), creating its group and
  // the group's ancestors. Fails with kAlreadyExists when the name is taken, unless replacing.
  Result<int64_t> PutClip(const Clip& clip, const PutClipOptions& options = {});
  // By name, or by id written as "#12" or a bare number that is not also a name.
  Result<ClipInfo> FindClip(std::string_view name_or_id);
  Result<ClipInfo> GetClipInfo(int64_t id);
  Result<Clip> ReadClip(int64_t id);
  // Clips in `group` and below ("" for all), ordered by group then name.
  Result<std::vector<ClipInfo>> ListClips(std::string_view group = "");
  Status MoveClip(int64_t id, std::string_view new_group);
  Status RenameClip(int64_t id, std::string_view new_name);
  Status RemoveClip(int64_t id);
  // Sets the given tags and then removes the keys in `remove`.
  Status UpdateTags(int64_t id, const std::map<std::string, std::string>& set,
                    const std::vector<std::string>& remove);

  // --- groups
  // The subtree at `path`; kNotFound when no such group exists.
  Result<GroupNode> GroupTree(std::string_view path = "");
  // Creates the group and its ancestors (no-op when it exists).
  Status CreateGroup(std::string_view path);
  // Removes an empty group (no clips, no subgroups).
  Status RemoveGroup(std::string_view path);

  // SQLite's integrity check plus the library's invariants: every clip's frames decode and
  // match its metadata and skeleton, every group's parent exists.
  Result<CheckReport> Check();

 private:
  explicit Library(sqlite::Database db) : db_(std::move(db)) {}
  Status Migrate(bool read_only);
  Result<int64_t> GroupId(std::string_view normalized_path, bool create);
  Result<int64_t> FindSkeletonLike(const Skeleton& skeleton, const std::string& structure_key);
  Result<ClipInfo> ClipInfoWhere(std::string_view where, int64_t id, std::string_view name);
  Result<int64_t> InsertClipRows(const Clip& clip, int64_t group_id);

  sqlite::Database db_;
  int schema_version_ = 0;
  int savepoint_counter_ = 0;
  std::vector<uint8_t> blob_buffer_;  // reused by PutClip to encode frames
};

}  // namespace motionkb
