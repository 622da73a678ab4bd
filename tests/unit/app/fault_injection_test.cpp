// Disk full and I/O errors at every write of an operation (tests/fault_vfs.h): an import of
// several files, a clip save and a clip revision (what the service's save_as and PUT do), and a
// token change. For each N from 1 to the writes a clean run performs, the Nth write fails (an
// I/O error once, or a full disk from then on); afterwards the library, reopened through the
// real VFS, holds all of the operation or none of it, what was there before is unchanged to
// the bit, the error says truthfully what happened, and `check` passes.

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/clip_output.h"
#include "app/library_import.h"
#include "db/library.h"
#include "importers/bvh_reader.h"
#include "tests/support/fault_vfs.h"
#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using testing::FaultVfs;

// A three-joint walk whose root moves `step` cm per frame; `extra_joint` makes a skeleton of
// its own.
std::string WalkBvh(int frames, int step, bool extra_joint = false) {
  return testing::ThreeJointBvh(
      frames,
      [step](int f) {
        return std::to_string(f * step) + " 90 0 0 0 0 " + std::to_string(f % 30) + " 0 0 0 " +
               std::to_string(f % 7) + " 0";
      },
      extra_joint);
}

// What a library holds, compared bit for bit: per clip its group, revision, tags and frames
// BLOB; the tokens.
struct Contents {
  std::map<std::string, std::string> clips;   // name -> everything stored about it, as bytes
  std::map<std::string, std::string> tokens;  // hash -> name and role
};

// Opens `path` through the real VFS (recovering a WAL left behind), reads what it holds and
// runs `check`, which must pass.
Contents ReadBack(const std::string& path) {
  Contents out;
  auto library = Library::Open(path, {.create_if_missing = false});
  EXPECT_TRUE(library.ok()) << library.status().ToString();
  if (!library.ok()) return out;
  auto clips = (*library)->ListClips();
  EXPECT_TRUE(clips.ok()) << clips.status().ToString();
  for (const ClipInfo& clip : clips.ok() ? *clips : std::vector<ClipInfo>{}) {
    std::vector<uint8_t> blob;
    EXPECT_TRUE((*library)->ReadFrameBlob(clip.id, blob).ok()) << clip.name;
    auto revision = (*library)->CurrentRevision(clip.id);
    std::string record = clip.group + '\n' + std::to_string(revision.ok() ? *revision : -1) + '\n' +
                         clip.content_hash + '\n';
    for (const auto& [key, value] : clip.tags) record += key + '=' + value + '\n';
    record.append(blob.begin(), blob.end());
    out.clips[clip.name] = std::move(record);
  }
  auto tokens = (*library)->ListTokens();
  EXPECT_TRUE(tokens.ok()) << tokens.status().ToString();
  for (const TokenRecord& token : tokens.ok() ? *tokens : std::vector<TokenRecord>{}) {
    out.tokens[token.token_hash] = token.name + ' ' + token.role;
  }
  auto check = (*library)->Check();
  EXPECT_TRUE(check.ok()) << check.status().ToString();
  if (check.ok()) {
    EXPECT_TRUE(check->ok()) << check->problems.front();
  }
  return out;
}

// What an operation did, as its caller would tell it.
struct Outcome {
  bool ok = false;      // the operation said it succeeded (so everything must be stored)
  std::string message;  // its error otherwise
};

struct Trials {
  int64_t writes = 0;  // write operations of a clean run
  int trials = 0;
  int failed_operations = 0;  // trials whose operation reported an error
};

class FaultInjectionTest : public ::testing::Test {
 protected:
  // The library every trial starts from: one imported clip and one token.
  void SetUp() override {
    pristine_ = temp_.File("pristine.mkb");
    auto library = Library::Open(pristine_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    const std::string base = temp_.Write("base.bvh", WalkBvh(40, 2));
    ImportOptions options;
    options.group = "old";
    const ImportReport report = ImportMotionFiles(**library, {base}, options);
    ASSERT_TRUE(report.ok()) << report.files.front().error;
    ASSERT_TRUE((*library)->AddToken("old", "reader", "sha256:" + std::string(64, 'a')).ok());
    library->reset();
    before_ = ReadBack(pristine_);
    ASSERT_EQ(before_.clips.size(), 1u);
  }

  // A fresh copy of the pristine library, opened through the fault VFS.
  std::unique_ptr<Library> FreshCopy() {
    const std::string path = temp_.File("trial.mkb");
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix);
    fs::copy_file(pristine_, path);
    auto library = Library::Open(path, {.create_if_missing = false, .vfs = FaultVfs::Name()});
    EXPECT_TRUE(library.ok()) << library.status().ToString();
    return library.ok() ? std::move(library).value() : nullptr;
  }

  // Runs `operation` once cleanly to count its writes (closing the library included), then
  // once per write N with the Nth failing, for both faults. `expect_all` checks a library that
  // holds the operation's result and returns false when it holds none of it; anything in
  // between is a failure it reports itself.
  Trials RunTrials(const std::function<Outcome(Library&)>& operation,
                   const std::function<bool(const Contents&)>& expect_all) {
    Trials trials;
    {
      auto library = FreshCopy();
      if (library == nullptr) return trials;
      FaultVfs::Count();
      const Outcome clean = operation(*library);
      library.reset();
      trials.writes = FaultVfs::writes();
      EXPECT_TRUE(clean.ok) << clean.message;
      const Contents after = ReadBack(temp_.File("trial.mkb"));
      EXPECT_TRUE(expect_all(after)) << "a clean run stored nothing";
    }
    EXPECT_GT(trials.writes, 0);
    for (const auto fault : {FaultVfs::Fault::kIoError, FaultVfs::Fault::kDiskFull}) {
      const bool persistent = fault == FaultVfs::Fault::kDiskFull;
      for (int64_t n = 1; n <= trials.writes; ++n) {
        SCOPED_TRACE((persistent ? "disk full from write " : "I/O error at write ") +
                     std::to_string(n) + " of " + std::to_string(trials.writes));
        auto library = FreshCopy();
        if (library == nullptr) return trials;
        FaultVfs::FailAt(n, fault, persistent);
        const Outcome outcome = operation(*library);
        library.reset();  // closing writes too (a checkpoint), and may fail
        EXPECT_GE(FaultVfs::failures(), 1);
        FaultVfs::Count();  // stop failing: the real VFS reads the file back
        ++trials.trials;
        if (!outcome.ok) ++trials.failed_operations;
        const Contents after = ReadBack(temp_.File("trial.mkb"));
        // What was there before is there, unchanged (some operations change it: expect_all).
        const bool all = expect_all(after);
        if (outcome.ok) {
          EXPECT_TRUE(all) << "the operation said it succeeded, but its writes are not stored";
        } else {
          EXPECT_FALSE(all) << "the operation failed (" << outcome.message
                            << ") but its writes are stored";
          // Truthful: names what failed, never SQLite's "no transaction is active" of a
          // transaction that had silently ended.
          EXPECT_TRUE(outcome.message.find(persistent ? "disk is full" : "disk I/O error") !=
                      std::string::npos)
              << outcome.message;
          EXPECT_EQ(outcome.message.find("no transaction is active"), std::string::npos)
              << outcome.message;
        }
      }
    }
    return trials;
  }

  bool BeforeUnchanged(const Contents& after, const std::vector<std::string>& except = {}) {
    for (const auto& [name, record] : before_.clips) {
      if (std::find(except.begin(), except.end(), name) != except.end()) continue;
      auto it = after.clips.find(name);
      if (it == after.clips.end()) {
        ADD_FAILURE() << "clip '" << name << "' stored before is gone";
        return false;
      }
      EXPECT_EQ(it->second, record) << "clip '" << name << "' stored before changed";
    }
    for (const auto& [hash, token] : before_.tokens) {
      EXPECT_EQ(after.tokens.count(hash), 1u) << "token '" << token << "' stored before is gone";
    }
    return true;
  }

  testing::TempDir temp_;
  std::string pristine_;
  Contents before_;
};

TEST_F(FaultInjectionTest, ImportOfSeveralFilesStoresAllOrNothingAtEveryFailedWrite) {
  const std::vector<std::string> files = {
      temp_.Write("a.bvh", WalkBvh(60, 1)), temp_.Write("b.bvh", WalkBvh(90, 3)),
      temp_.Write("c.bvh", WalkBvh(45, 2, /*extra_joint=*/true)),
      temp_.Write("d.bvh", WalkBvh(120, 4))};
  const std::vector<std::string> names = {"a", "b", "c", "d"};
  std::map<std::string, std::string> stored;  // the clean run's records, to compare with
  auto operation = [&](Library& library) {
    ImportOptions options;
    options.group = "new";
    const ImportReport report = ImportMotionFiles(library, files, options);
    Outcome outcome{report.ok(), report.commit_status.message()};
    if (outcome.ok) return outcome;
    // A file may fail on its own (its savepoint undone) while the run goes on; then its error
    // is the message. Here every failure is the fault's, so the run as a whole must fail.
    EXPECT_FALSE(report.commit_status.ok())
        << "a file failed but the run committed: " << report.files.back().error;
    return outcome;
  };
  auto expect_all = [&](const Contents& after) {
    BeforeUnchanged(after);
    int present = 0;
    for (const std::string& name : names) present += static_cast<int>(after.clips.count(name));
    EXPECT_TRUE(present == 0 || present == 4) << present << " of the run's 4 clips are stored";
    if (present != 4) return false;
    for (const std::string& name : names) {
      if (stored.count(name) == 0) stored[name] = after.clips.at(name);  // the clean run
      EXPECT_EQ(after.clips.at(name), stored[name]) << "clip '" << name << "' differs";
    }
    return true;
  };
  const Trials trials = RunTrials(operation, expect_all);
  std::printf("import of 4 files: %lld writes, %d trials, %d reported a failure\n",
              static_cast<long long>(trials.writes), trials.trials, trials.failed_operations);
  EXPECT_EQ(trials.trials, 2 * trials.writes);
  EXPECT_GT(trials.failed_operations, 0);
}

// The service's save_as (POST /v1/blend) and the commands' --save-as: WriteClipOutput.
TEST_F(FaultInjectionTest, ClipSaveStoresAllOrNothingAtEveryFailedWrite) {
  BvhReader reader;
  auto motion = reader.Parse(WalkBvh(150, 2), "made.bvh");
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  std::string stored;
  auto operation = [&](Library& library) {
    auto skeleton_id = library.PutSkeleton(motion->skeleton);  // already stored: no write
    if (!skeleton_id.ok()) return Outcome{false, skeleton_id.status().message()};
    auto skeleton = library.GetSkeleton(*skeleton_id);
    if (!skeleton.ok()) return Outcome{false, skeleton.status().message()};
    Clip clip = motion->clip;
    clip.skeleton_id = *skeleton_id;
    auto id = WriteClipOutput(library, *skeleton, clip, {.save_as = "made", .group = "made"});
    return Outcome{id.ok(), id.ok() ? "" : id.status().message()};
  };
  auto expect_all = [&](const Contents& after) {
    BeforeUnchanged(after);
    if (after.clips.count("made") == 0) return false;
    if (stored.empty()) stored = after.clips.at("made");
    EXPECT_EQ(after.clips.at("made"), stored);
    return true;
  };
  const Trials trials = RunTrials(operation, expect_all);
  std::printf("clip save: %lld writes, %d trials, %d reported a failure\n",
              static_cast<long long>(trials.writes), trials.trials, trials.failed_operations);
  EXPECT_EQ(trials.trials, 2 * trials.writes);
}

// PUT /v1/clips/{id}: in one transaction, the clip found again, its skeleton stored, the clip
// revised and its record read for the answer, then committed (Service::Impl::PutClip).
TEST_F(FaultInjectionTest, ClipRevisionStoresAllOrNothingAtEveryFailedWrite) {
  BvhReader reader;
  auto motion = reader.Parse(WalkBvh(80, 5, /*extra_joint=*/true), "base.bvh");
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  std::string revised;
  auto operation = [&](Library& library) {
    auto transaction = library.BeginTransaction();
    if (!transaction.ok()) return Outcome{false, transaction.status().message()};
    auto info = library.FindClip("base");
    if (!info.ok()) return Outcome{false, info.status().message()};
    auto skeleton_id = library.PutSkeleton(motion->skeleton);  // a new skeleton: written
    if (!skeleton_id.ok()) return Outcome{false, skeleton_id.status().message()};
    Clip clip = motion->clip;
    clip.skeleton_id = *skeleton_id;
    auto next = library.ReviseClip(info->id, 1, clip, "author");
    if (!next.ok()) return Outcome{false, next.status().message()};
    auto after = library.GetClipInfo(info->id);
    if (!after.ok()) return Outcome{false, after.status().message()};
    Status committed = transaction->Commit();
    return Outcome{committed.ok(), committed.message()};
  };
  auto expect_all = [&](const Contents& after) {
    BeforeUnchanged(after, {"base"});
    auto it = after.clips.find("base");
    if (it == after.clips.end()) {
      ADD_FAILURE() << "the revised clip is gone";
      return false;
    }
    if (it->second == before_.clips.at("base")) return false;  // revision 1, bit for bit
    if (revised.empty()) revised = it->second;
    EXPECT_EQ(it->second, revised) << "neither revision 1 nor the clean run's revision 2";
    return true;
  };
  const Trials trials = RunTrials(operation, expect_all);
  std::printf("clip revision: %lld writes, %d trials, %d reported a failure\n",
              static_cast<long long>(trials.writes), trials.trials, trials.failed_operations);
  EXPECT_EQ(trials.trials, 2 * trials.writes);
}

// `motionkb token add` and `token rm` (api/serve_cli.cpp): AddToken, RemoveToken.
TEST_F(FaultInjectionTest, TokenAddAndRemoveStoreAllOrNothingAtEveryFailedWrite) {
  const std::string added = "sha256:" + std::string(64, 'b');
  const std::string old = "sha256:" + std::string(64, 'a');
  auto add = [&](Library& library) {
    auto id = library.AddToken("new", "author", added);
    return Outcome{id.ok(), id.ok() ? "" : id.status().message()};
  };
  auto add_stored = [&](const Contents& after) {
    BeforeUnchanged(after);
    return after.tokens.count(added) == 1;
  };
  const Trials adds = RunTrials(add, add_stored);
  auto remove = [&](Library& library) {
    auto tokens = library.ListTokens();
    if (!tokens.ok()) return Outcome{false, tokens.status().message()};
    for (const TokenRecord& token : *tokens) {
      if (token.token_hash != old) continue;
      Status removed = library.RemoveToken(token.id);
      return Outcome{removed.ok(), removed.message()};
    }
    return Outcome{false, "no such token"};
  };
  auto removed = [&](const Contents& after) {
    EXPECT_EQ(after.clips, before_.clips);
    return after.tokens.count(old) == 0;
  };
  const Trials removes = RunTrials(remove, removed);
  std::printf("token add: %lld writes, %d trials; token rm: %lld writes, %d trials\n",
              static_cast<long long>(adds.writes), adds.trials,
              static_cast<long long>(removes.writes), removes.trials);
  EXPECT_EQ(adds.trials, 2 * adds.writes);
  EXPECT_EQ(removes.trials, 2 * removes.writes);
}

// The run stops at the file where the disk filled, says so, and stores nothing more: no file
// after it is committed on its own. The files are large enough (4 MB of frames) for SQLite to
// spill pages to the WAL before the commit, so the fault lands mid-run.
TEST_F(FaultInjectionTest, ImportStopsAtTheFileWhereTheDiskFilled) {
  std::vector<std::string> files;
  for (int i = 0; i < 8; ++i) {
    files.push_back(temp_.Write("f" + std::to_string(i) + ".bvh", WalkBvh(10000, i + 1)));
  }
  std::vector<int64_t> writes_after;  // writes when each file was done, in a clean run
  {
    auto library = FreshCopy();
    ASSERT_NE(library, nullptr);
    FaultVfs::Count();
    const ImportReport clean = ImportMotionFiles(
        *library, files, {}, [&](const FileReport&, size_t, size_t, int64_t, int64_t) {
          writes_after.push_back(FaultVfs::writes());
        });
    ASSERT_TRUE(clean.ok());
  }
  ASSERT_EQ(writes_after.size(), files.size());
  ASSERT_GT(writes_after[2], writes_after[1]) << "no pages spilled before the commit";
  for (const bool persistent : {false, true}) {
    SCOPED_TRACE(persistent ? "disk full from then on" : "one write fails");
    auto library = FreshCopy();
    ASSERT_NE(library, nullptr);
    // The first write while the third file is stored.
    FaultVfs::FailAt(writes_after[1] + 1, FaultVfs::Fault::kDiskFull, persistent);
    const ImportReport report = ImportMotionFiles(*library, files, {});
    library.reset();
    FaultVfs::Count();
    ASSERT_FALSE(report.ok());
    ASSERT_FALSE(report.commit_status.ok());
    const std::string& message = report.commit_status.message();
    EXPECT_NE(message.find("the run stopped at file 3 of 8 (" + files[2] + ")"), std::string::npos)
        << message;
    EXPECT_NE(message.find("database or disk is full"), std::string::npos) << message;
    EXPECT_NE(message.find("rolled back the run's transaction"), std::string::npos) << message;
    EXPECT_EQ(report.clips, 0);
    EXPECT_EQ(report.files.size(), 3u) << "files after the failed one were tried";
    EXPECT_TRUE(report.stopped_early);
    const Contents after = ReadBack(temp_.File("trial.mkb"));
    EXPECT_EQ(after.clips, before_.clips);
  }
}

TEST_F(FaultInjectionTest, AnUnknownVfsNameIsRefused) {
  auto library = Library::Open(temp_.File("x.mkb"), {.vfs = "no-such-vfs"});
  ASSERT_FALSE(library.ok());
  EXPECT_NE(library.status().message().find("no SQLite VFS named 'no-such-vfs'"), std::string::npos)
      << library.status().message();
}

}  // namespace
}  // namespace motionkb
