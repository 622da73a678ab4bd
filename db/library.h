#pragma once
// The motion library: one SQLite file (WAL mode) holding skeletons, the group hierarchy and
// clips with their frames. The schema and its migrations are in db/library_schema.cpp and
// docs/library-format.md; the frames BLOB is specified in docs/frame-blob.md.
//
// Thread safety: a Library is one SQLite connection; use it from one thread at a time.
// Several Library objects (in one process or several) may open the same file: readers see
// the last commit, one writer at a time.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "db/sqlite.h"
#include "motion/clip.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/keyframe_clip.h"
#include "motion/skeleton.h"

namespace motionkb {

struct OpenOptions {
  bool create_if_missing = true;  // create an empty library when the file does not exist
  bool read_only = false;         // refuse every write
  // How long a write waits for another connection's write lock (another process's import,
  // say) before failing with "database is locked" (SQLite's busy timeout).
  std::chrono::milliseconds busy_timeout{5000};
  // The SQLite VFS to open the file through, by its registered name; "" for SQLite's default.
  // Tests register a VFS that fails chosen writes (tests/support/fault_vfs.h).
  std::string vfs{};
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

// One saved version of a clip (revision 1 is what was first stored).
struct ClipRevision {
  int64_t revision = 0;
  int64_t skeleton_id = 0;
  double fps = 0.0;
  int frame_count = 0;
  int joint_count = 0;
  bool has_translations = false;
  std::string source_file;
  std::string content_hash;
  std::string author;        // who saved it ('' for imports)
  std::string created_at;    // UTC, ISO 8601
  bool current = false;      // the clip's current revision
  bool frames_kept = false;  // the frames of this revision are stored (always for the current)
};

// A page of clips, ordered by id. Filters combine with AND.
struct ClipQuery {
  std::string group;  // this group and below; "" for all
  // Tags every clip must carry: key and value, or just the key when the value is nullopt.
  std::vector<std::pair<std::string, std::optional<std::string>>> tags;
  std::string text;      // a substring of the name or the description, ASCII case-insensitive
  int64_t after_id = 0;  // only clips with a larger id (the paging cursor)
  int limit = 50;        // at most this many
};

// An API token record; the token itself is never stored, only its hash.
struct TokenRecord {
  int64_t id = 0;
  std::string name;
  std::string role;        // "reader", "author" or "admin"
  std::string token_hash;  // "sha256:" + hex
  std::string created_at;
};

// Totals for status pages.
struct LibraryCounts {
  int64_t clips = 0;
  int64_t groups = 0;  // without the top level
  int64_t skeletons = 0;
  int64_t frames = 0;
  int64_t frame_bytes = 0;  // sum of the frames BLOBs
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
  static constexpr int kSchemaVersion = 4;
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
  //
  // SQLite rolls a whole write transaction back by itself after some errors (disk full, an I/O
  // error, out of memory). From the first such error on the transaction is broken: status()
  // names the error, BeginSavepoint and Savepoint::Release fail with it, no later statement can
  // commit on its own (the connection refuses every commit but Commit's), and Commit rolls
  // back and returns it. So a write transaction stores all of its writes or none.
  class Transaction {
   public:
    Transaction(Transaction&& other) noexcept;
    Transaction& operator=(Transaction&&) = delete;
    ~Transaction();
    // OK, or the error that broke this write transaction (nothing of it will be stored).
    Status status() const;
    // A broken transaction's error (with "nothing of it was stored"), or a failed COMMIT's.
    Status Commit();

   private:
    friend class Library;
    Transaction(Library* library, bool write) : library_(library), write_(write) {}
    Library* library_;
    bool write_;
  };
  Result<Transaction> BeginTransaction();

  // A savepoint: Release() keeps its writes, destruction without Release() undoes them. Release
  // fails when SQLite rolled back the transaction around it (see Transaction).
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
  // A read transaction: every read until it ends sees the same commit (one snapshot), so a
  // clip's metadata and frames always agree. Works on read-only libraries.
  Result<Transaction> BeginReadTransaction();

  // --- skeletons
  // Returns the id of a stored skeleton with the same structure, or stores this one.
  Result<int64_t> PutSkeleton(const Skeleton& skeleton);
  Result<Skeleton> GetSkeleton(int64_t id);
  Result<std::vector<SkeletonInfo>> ListSkeletons();
  // Renames skeleton `id` (CheckSkeletonName). Names are unique among renamed skeletons: a name
  // another record has is refused (kAlreadyExists), so a renamed skeleton can be referred to
  // by name (import may still store two records of one name: they are told apart by id).
  Status RenameSkeleton(int64_t id, std::string_view new_name);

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

  // The stored frames BLOB of a clip as it is (docs/frame-blob.md), header checked.
  Status ReadFrameBlob(int64_t id, std::vector<uint8_t>& out);
  // Bytes [offset, offset + out.size()) of the clip's frames BLOB, read without loading the
  // rest of it; kCorruption when the BLOB is shorter, kNotFound when the clip has none.
  Status ReadFrameBlobBytes(int64_t id, size_t offset, std::span<uint8_t> out);
  // Clips matching `query`, ordered by id, with their tags.
  Result<std::vector<ClipInfo>> QueryClips(const ClipQuery& query);

  // --- revisions
  // The clip's current revision number (1 when first stored).
  Result<int64_t> CurrentRevision(int64_t id);
  // Replaces the clip's frames (and skeleton, fps, source) with `clip`'s, keeping its name,
  // group, tags and description; the old frames stay in the revision history. Fails with
  // kFailedPrecondition when the current revision is not `expected_revision`. Returns the
  // new revision number.
  Result<int64_t> ReviseClip(int64_t id, int64_t expected_revision, const Clip& clip,
                             std::string_view author);
  // Every revision of the clip, oldest first.
  Result<std::vector<ClipRevision>> ListRevisions(int64_t id);

  // --- keyframe clips (motion/keyframe_clip.h; keys BLOB in docs/library-format.md)
  // Bakes the keys (BakeKeyframeClip against keys.skeleton_id's stored skeleton), stores the
  // dense clip as PutClip does and the keys beside it, all or nothing. A clip stored as dense
  // frames (PutClip, ReviseClip) has no keys; replacing or revising it that way drops them.
  Result<int64_t> PutKeyframeClip(const KeyframeClip& keys, const PutClipOptions& options = {});
  // The stored keys with the clip's current name, group, tags and description; kNotFound when
  // the clip does not exist or is stored as dense frames only.
  Result<KeyframeClip> GetKeyframeClip(int64_t clip_id);
  // ReviseClip with the baked keys, storing the new keys in the same savepoint. The clip keeps
  // its name, group, tags and description (those of `keys` are ignored).
  Result<int64_t> ReviseKeyframeClip(int64_t id, int64_t expected_revision,
                                     const KeyframeClip& keys, std::string_view author);

  // --- groups
  // The subtree at `path`; kNotFound when no such group exists.
  Result<GroupNode> GroupTree(std::string_view path = "");
  // Creates the group and its ancestors (no-op when it exists).
  Status CreateGroup(std::string_view path);
  // Removes an empty group (no clips, no subgroups).
  Status RemoveGroup(std::string_view path);
  // Sets an existing group's description.
  Status SetGroupDescription(std::string_view path, std::string_view description);

  // --- skeleton limits
  // Sets (or with nullopt clears) the limits of the joints named in `limits`; other joints
  // keep theirs. Unknown joint names and min > max are kInvalidArgument; nothing changes then.
  Status SetJointLimits(int64_t skeleton_id,
                        const std::map<std::string, std::optional<JointLimits>>& limits);

  // --- API tokens (hashes only)
  Result<int64_t> AddToken(std::string_view name, std::string_view role,
                           std::string_view token_hash);
  Result<std::vector<TokenRecord>> ListTokens();
  // kNotFound when no token has this hash.
  Result<TokenRecord> FindToken(std::string_view token_hash);
  Status RemoveToken(int64_t id);

  // --- upkeep
  Result<LibraryCounts> Counts();
  // Copies the WAL into the main file and truncates it (PRAGMA wal_checkpoint(TRUNCATE)).
  Status Checkpoint();
  // SQLite's PRAGMA data_version on this connection: it changes whenever another connection
  // (of this process or another) has committed since the last call, and never for this
  // connection's own commits. The value means nothing by itself and nothing across
  // connections: compare two calls on the same Library. Call it outside a transaction (inside
  // one it tells what the transaction's snapshot saw).
  Result<int64_t> DataVersion();

  // --- analysis (motion/clip_analysis.h, docs/analysis.md; defined in db/library_analysis.cpp)
  // PutClip and ReviseClip analyse the clip and store the analysis in the same savepoint.
  // The stored analysis of a clip; kNotFound when the clip has none.
  Result<ClipAnalysis> GetClipAnalysis(int64_t clip_id);
  // Analyses the clip's stored frames again (with the skeleton's current feet) and stores it.
  Result<ClipAnalysis> ReanalyzeClip(int64_t clip_id);
  // Stores `analysis` as the clip's, replacing what was there (segments and ranges too).
  Status PutClipAnalysis(int64_t clip_id, const ClipAnalysis& analysis);
  // The feet analysis uses for a skeleton: its override, else found from joint names.
  Result<SkeletonFeet> FeetOf(const Skeleton& skeleton);
  // The skeleton's feet override; nullopt when it has none.
  Result<std::optional<FeetOverride>> GetFeetOverride(int64_t skeleton_id);
  // Sets (or with nullopt removes) the override; kInvalidArgument naming the joint when a name
  // does not fit the skeleton. Does not re-analyse clips (ReanalyzeClip does).
  Status SetFeetOverride(int64_t skeleton_id, const std::optional<FeetOverride>& names);
  // Ids of the clips whose name or description holds every word of `words` (FTS5, prefix
  // match per word, case-insensitive), ascending.
  Result<std::vector<int64_t>> MatchClipText(std::string_view words);

  // SQLite's integrity check plus the library's invariants: every clip's frames decode and
  // match its metadata and skeleton, every group's parent exists, every clip has an analysis,
  // every stored set of keys decodes and fits its clip and skeleton, every stored text is
  // valid UTF-8 (base/utf8.h; libraries written before the rule may hold other bytes).
  Result<CheckReport> Check();

  // Makes every stored text valid UTF-8 by reading the bytes of invalid sequences as
  // ISO-8859-1 (Utf8FromLatin1Bytes); a repaired unique name that is taken gets " (repaired)"
  // appended. Returns one line per value changed ("clip #3 name: 'caf\xE9' -> 'café'"). Runs in
  // a savepoint: all or nothing.
  Result<std::vector<std::string>> RepairText();

 private:
  friend class ClipIndex;  // reads the analysis tables directly to build itself
  struct AnalysisScratch;  // reused buffers of AnalyzeAndStore
  // Analyses `clip` (stored as `clip_id`) and stores the analysis. `fresh`: the clip was just
  // inserted in the caller's savepoint, so there are no rows to replace.
  Status AnalyzeAndStore(int64_t clip_id, const Clip& clip, const Skeleton& skeleton,
                         bool fresh = false);
  // PutClipAnalysis's body; `fresh` as above (no savepoint of its own, nothing to delete).
  Status StoreAnalysis(int64_t clip_id, const ClipAnalysis& analysis, bool fresh);
  // Analyses every clip of a library migrated from before the analysis tables.
  Status AnalyzeUnanalyzedClips();
  explicit Library(sqlite::Database db) : db_(std::move(db)) {}
  // Inside a write Transaction: OK, or the error that broke it (Transaction::status).
  Status BrokenTransaction() const;
  Status Migrate(bool read_only);
  Result<int64_t> GroupId(std::string_view normalized_path, bool create);
  Result<int64_t> FindSkeletonLike(const Skeleton& skeleton, const std::string& structure_key);
  Result<ClipInfo> ClipInfoWhere(std::string_view where, int64_t id, std::string_view name);
  Result<int64_t> InsertClipRows(const Clip& clip, int64_t group_id);
  Status InsertRevisionRow(int64_t clip_id, int64_t revision, const Clip& clip,
                           std::string_view author);
  // Stores (replacing) the keys of clip `clip_id`.
  Status PutKeyRow(int64_t clip_id, const KeyframeClip& keys);

  sqlite::Database db_;
  int schema_version_ = 0;
  int savepoint_counter_ = 0;
  int64_t busy_timeout_ms_ = 0;       // OpenOptions::busy_timeout
  std::vector<uint8_t> blob_buffer_;  // reused by PutClip to encode frames
  int migrated_from_ = -1;            // the schema version Migrate found, when it migrated
  // shared_ptr rather than unique_ptr: AnalysisScratch is incomplete where ~Library is.
  std::shared_ptr<AnalysisScratch> analysis_scratch_;
};

}  // namespace motionkb
