// The `motionkb` command line, run as a real process against real library files.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace motionkb {
namespace {

using testing::TempDir;

using testing::Process;
using testing::ShellQuoted;

class CliTest : public ::testing::Test {
 protected:
  // Runs motionkb with `args` (plus --library unless `with_library` is false).
  Process Motionkb(const std::vector<std::string>& args, bool with_library = true,
                   const std::string& env = "") {
    std::vector<std::string> all = args;
    if (with_library) all.insert(all.end(), {"--library", library_});
    return testing::RunMotionkb(all, temp_, env);
  }

  // A two-joint clip: a root moving along +X by 1 cm per frame and a child rotating about Z.
  std::string WalkBvh(int frames) {
    return testing::ThreeJointBvh(frames, [](int f) {
      return std::to_string(f) + " 90 0 0 0 0 " + std::to_string(f) + " 0 0 0 0 0";
    });
  }

  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    std::filesystem::create_directory(temp_.path() / "in");
    good_a_ = temp_.Write("in/studio_walk_slow_01.bvh", WalkBvh(10));
    good_b_ = temp_.Write("in/studio_walk_fast_02.bvh", WalkBvh(20));
    bad_ = temp_.Write("in/studio_run_broken_03.bvh",
                       WalkBvh(5).substr(0, WalkBvh(5).size() - 40));  // truncated motion
  }

  TempDir temp_;
  std::string library_;
  std::string good_a_, good_b_, bad_;
};

TEST_F(CliTest, HelpWorksForEveryCommand) {
  for (const char* command :
       {"init", "import", "ls", "show", "export", "mv", "rm", "tag", "check", "bench"}) {
    Process run = Motionkb({command, "--help"}, false);
    EXPECT_EQ(run.exit_code, 0) << command << ": " << run.err;
    EXPECT_NE(run.out.find("Usage"), std::string::npos) << command;
  }
}

TEST_F(CliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(Motionkb({"import", "--no-such-flag", good_a_}).exit_code, 2);
  EXPECT_EQ(Motionkb({}, false).exit_code, 2);
  EXPECT_EQ(Motionkb({"import", good_a_, "--up", "x"}).exit_code, 2);
}

TEST_F(CliTest, InitCreatesOnceAndRefusesToOverwrite) {
  Process first = Motionkb({"init"});
  EXPECT_EQ(first.exit_code, 0) << first.err;
  EXPECT_TRUE(std::filesystem::exists(library_));
  Process second = Motionkb({"init"});
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.err.find("already exists"), std::string::npos) << second.err;
}

TEST_F(CliTest, FolderImportReportsEachFileAndKeepsTheGoodOnes) {
  Process run =
      Motionkb({"import", (temp_.path() / "in").string(), "--group", "studio", "--group-from-name",
                "studio_{group}_{pace}_{_}", "--tag", "source=test"});
  EXPECT_EQ(run.exit_code, 1) << "a failed file makes the exit code 1";
  // Not a terminal: one plain line per file on stderr.
  EXPECT_NE(run.err.find("ok " + good_a_ + " -> studio/walk/studio_walk_slow_01 (10 frames)"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("FAILED " + bad_ + ":"), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("3 files"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("2 clips, 30 frames"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("1 failed"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("failed: " + bad_ + ":"), std::string::npos) << run.out;

  Process ls = Motionkb({"ls", "--json"});
  ASSERT_EQ(ls.exit_code, 0) << ls.err;
  const auto tree = nlohmann::json::parse(ls.out);
  EXPECT_EQ(tree["clips"], 2);
  EXPECT_EQ(tree["frames"], 30);
  ASSERT_EQ(tree["children"].size(), 1u);
  EXPECT_EQ(tree["children"][0]["path"], "studio");
  EXPECT_EQ(tree["children"][0]["children"][0]["path"], "studio/walk");
  EXPECT_EQ(tree["clip_list"][0]["tags"]["source"], "test");

  Process show = Motionkb({"show", "studio_walk_fast_02", "--json"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  const auto clip = nlohmann::json::parse(show.out);
  EXPECT_EQ(clip["frames"], 20);
  EXPECT_EQ(clip["fps"], 30.0);
  EXPECT_EQ(clip["group"], "studio/walk");
  EXPECT_EQ(clip["tags"]["pace"], "fast");
  EXPECT_EQ(clip["skeleton"]["joint_count"], 3);
  EXPECT_EQ(clip["skeleton"]["unit_scale"].get<float>(), 0.01f);  // JSON carries the float
  EXPECT_EQ(clip["source_file"], "studio_walk_fast_02.bvh");
}

TEST_F(CliTest, StopOnErrorStopsAtTheFirstFailure) {
  Process run = Motionkb({"import", bad_, good_a_, "--stop-on-error"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("stopped at the first failure"), std::string::npos) << run.out;
  Process ls = Motionkb({"ls", "--json"});
  EXPECT_EQ(nlohmann::json::parse(ls.out)["clips"], 0);
}

TEST_F(CliTest, ShowAndLsReadAsAPersonExpects) {
  ASSERT_EQ(Motionkb({"import", good_a_, "--group", "locomotion/walk"}).exit_code, 0);
  Process ls = Motionkb({"ls", "--clips"});
  ASSERT_EQ(ls.exit_code, 0);
  EXPECT_NE(ls.out.find("locomotion/"), std::string::npos) << ls.out;
  EXPECT_NE(ls.out.find("walk/"), std::string::npos) << ls.out;
  EXPECT_NE(ls.out.find("studio_walk_slow_01"), std::string::npos) << ls.out;
  EXPECT_NE(ls.out.find("1 clips, 10 frames"), std::string::npos) << ls.out;
  Process show = Motionkb({"show", "studio_walk_slow_01"});
  ASSERT_EQ(show.exit_code, 0);
  EXPECT_NE(show.out.find("10 at 30 fps"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("3 joints"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("centimetres"), std::string::npos) << show.out;
  Process missing = Motionkb({"show", "nope"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("clip 'nope' does not exist"), std::string::npos) << missing.err;
  Process no_library = Motionkb({"ls", "--library", temp_.File("absent.mkb")}, false);
  EXPECT_EQ(no_library.exit_code, 1);
  EXPECT_NE(no_library.err.find("motionkb init"), std::string::npos) << no_library.err;
}

TEST_F(CliTest, LibraryComesFromTheEnvironment) {
  const std::string env = "MOTIONKB_LIBRARY=" + ShellQuoted(library_);
  ASSERT_EQ(Motionkb({"import", good_a_}, false, env).exit_code, 0);
  Process show = Motionkb({"show", "studio_walk_slow_01"}, false, env);
  EXPECT_EQ(show.exit_code, 0) << show.err;
}

TEST_F(CliTest, ExportWritesBvhThatImportsBackToTheSameFrames) {
  ASSERT_EQ(Motionkb({"import", good_b_}).exit_code, 0);
  const std::string out = temp_.File("exported.bvh");
  Process exported = Motionkb(
      {"export", "studio_walk_fast_02", "--format", "bvh", "-o", out, "--rotation-order", "XYZ"});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const std::string text = testing::ReadFile(out);
  EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation"),
            std::string::npos);
  EXPECT_NE(text.find("Frames: 20"), std::string::npos);
  // Written in the source's centimetres: the root's rest offset is 0 90 0 again.
  EXPECT_NE(text.find("OFFSET 0 90 0"), std::string::npos) << text.substr(0, 200);
  EXPECT_EQ(Motionkb({"export", "nope", "-o", out}).exit_code, 1);
  EXPECT_EQ(
      Motionkb({"export", "studio_walk_fast_02", "--rotation-order", "XXY", "-o", out}).exit_code,
      1);
}

TEST_F(CliTest, MoveRenameTagAndRemove) {
  ASSERT_EQ(Motionkb({"import", good_a_, good_b_}).exit_code, 0);
  Process mv = Motionkb({"mv", "studio_walk_slow_01", "walk/slow", "--rename", "slow_walk"});
  ASSERT_EQ(mv.exit_code, 0) << mv.err;
  auto show = nlohmann::json::parse(Motionkb({"show", "slow_walk", "--json"}).out);
  EXPECT_EQ(show["group"], "walk/slow");
  Process clash = Motionkb({"mv", "studio_walk_fast_02", "walk", "--rename", "slow_walk"});
  EXPECT_EQ(clash.exit_code, 1);
  EXPECT_NE(clash.err.find("already exists"), std::string::npos);
  // The failed rename moved nothing either: all or nothing.
  show = nlohmann::json::parse(Motionkb({"show", "studio_walk_fast_02", "--json"}).out);
  EXPECT_EQ(show["group"], "");

  ASSERT_EQ(Motionkb({"tag", "slow_walk", "style=tired", "take=2"}).exit_code, 0);
  ASSERT_EQ(Motionkb({"tag", "slow_walk", "--remove", "take"}).exit_code, 0);
  show = nlohmann::json::parse(Motionkb({"show", "slow_walk", "--json"}).out);
  EXPECT_EQ(show["tags"], nlohmann::json({{"style", "tired"}}));
  EXPECT_EQ(Motionkb({"tag", "slow_walk", "=v"}).exit_code, 1);

  Process partial = Motionkb({"rm", "slow_walk", "missing_clip"});
  EXPECT_EQ(partial.exit_code, 1);
  EXPECT_NE(partial.err.find("nothing was removed"), std::string::npos) << partial.err;
  EXPECT_EQ(Motionkb({"show", "slow_walk"}).exit_code, 0);
  EXPECT_EQ(Motionkb({"rm", "slow_walk"}).exit_code, 0);
  EXPECT_EQ(Motionkb({"show", "slow_walk"}).exit_code, 1);
  EXPECT_EQ(Motionkb({"rm", "--group", "walk"}).exit_code, 1) << "walk/slow is still there";
  EXPECT_EQ(Motionkb({"rm", "--group", "walk/slow"}).exit_code, 0);
}

TEST_F(CliTest, CheckPassesOnAGoodLibraryAndFailsOnATamperedOne) {
  ASSERT_EQ(Motionkb({"import", good_a_}).exit_code, 0);
  Process good = Motionkb({"check", "--json"});
  EXPECT_EQ(good.exit_code, 0) << good.out;
  EXPECT_EQ(nlohmann::json::parse(good.out)["ok"], true);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(library_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE clip_frames SET data = substr(data, 1, 100)", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  Process bad = Motionkb({"check"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("problem: frames of clip 'studio_walk_slow_01'"), std::string::npos)
      << bad.out;
}

TEST_F(CliTest, ReimportingTheSameFilesChangesNothing) {
  ASSERT_EQ(Motionkb({"import", good_a_}).exit_code, 0);
  Process again = Motionkb({"import", good_a_});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("0 clips"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("1 unchanged"), std::string::npos) << again.out;
}

}  // namespace
}  // namespace motionkb

namespace motionkb {
namespace {

// The library's text rule (base/utf8.h) at the command line: a file name in Latin-1 imports
// under its name read as Latin-1 and every --json reader after it prints valid JSON; a joint
// name that is not UTF-8 fails naming the file, the line and the byte.
TEST_F(CliTest, LatinOneFileNamesImportAndEveryJsonReaderStillWorks) {
  const std::string latin1 = temp_.Write("in/caf\xE9.bvh", WalkBvh(12));
  auto import = Motionkb({"import", latin1, "--group", "text", "--json"});
  ASSERT_EQ(import.exit_code, 0) << import.err;
  EXPECT_TRUE(nlohmann::json::accept(import.out)) << import.out;
  for (const std::vector<std::string>& read : {std::vector<std::string>{"ls", "--json"},
                                               {"ls", "--clips", "--json"},
                                               {"show", "caf\xC3\xA9", "--json"},
                                               {"query", "search", "--type", "text", "--json"},
                                               {"check", "--json"}}) {
    SCOPED_TRACE(read.front());
    auto run = Motionkb(read);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    nlohmann::json parsed;
    ASSERT_NO_THROW(parsed = nlohmann::json::parse(run.out)) << run.out;
  }
  auto show = Motionkb({"show", "caf\xC3\xA9", "--json"});
  EXPECT_EQ(nlohmann::json::parse(show.out)["name"], "caf\xC3\xA9");

  std::string bad_joint = WalkBvh(3);
  bad_joint.replace(bad_joint.find("JOINT Spine"), 11, "JOINT Sp\xFFne");
  const std::string bad = temp_.Write("in/bad_joint.bvh", bad_joint);
  auto refused = Motionkb({"import", bad});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("bad_joint.bvh:6:"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("not valid UTF-8 (byte 2 is 0xFF)"), std::string::npos) << refused.err;
  EXPECT_EQ(Motionkb({"show", "bad_joint"}).exit_code, 1);  // nothing of it was stored
}

TEST_F(CliTest, ClipNamesThatArePathsAreRefusedEverywhere) {
  ASSERT_EQ(Motionkb({"import", good_a_}).exit_code, 0);
  for (const std::string name : {"../../x", "/tmp/x", "a\\b", ".."}) {
    auto mv = Motionkb({"mv", "studio_walk_slow_01", "g", "--rename", name});
    EXPECT_EQ(mv.exit_code, 1) << name;
    EXPECT_NE(mv.err.find("clip name"), std::string::npos) << mv.err;
  }
  // A group's default export file name (its last segment) stays in the working folder.
  ASSERT_EQ(Motionkb({"mv", "studio_walk_slow_01", "a/b"}).exit_code, 0);
  // (The env prefix runs the command in the scratch folder.)
  auto run = Motionkb({"export", "--group", "a/b", "--format", "bvh"}, true,
                      "cd " + ShellQuoted(temp_.path().string()) + " &&");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("wrote b.bvh"), std::string::npos) << run.err;
  EXPECT_TRUE(std::filesystem::exists(temp_.path() / "b.bvh"));
}

// A library in a folder the user cannot write: every read command works (SQLite cannot create
// the -shm index there, so a library without a WAL is read as immutable) and every write says
// what is wrong; likewise a read-only library file. Root may write anywhere, so as root the
// commands run as user nobody (setpriv); without setpriv the test skips.
TEST_F(CliTest, ReadOnlyFolderOrFileReadsAndRefusesWritesSayingWhy) {
  std::string as_user;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null 2>&1") != 0) {
      GTEST_SKIP() << "running as root and setpriv (util-linux) is missing: cannot drop to a "
                      "user that permissions bind";
    }
    as_user = "setpriv --reuid=65534 --regid=65534 --clear-groups";
  }
  namespace fs = std::filesystem;
  const fs::path folder = temp_.path() / "ro";
  fs::create_directory(folder);
  const std::string library = (folder / "lib.mkb").string();
  ASSERT_EQ(
      Motionkb({"import", good_a_, "--group", "walks", "--library", library}, false).exit_code, 0);
  ASSERT_FALSE(fs::exists(library + "-wal"));  // folded in when the import closed it
  const fs::path out = temp_.path() / "out";
  fs::create_directory(out);
  fs::permissions(temp_.path(), fs::perms::owner_all | fs::perms::group_exec |
                                    fs::perms::others_exec | fs::perms::others_read);
  fs::permissions(out, fs::perms::all);
  fs::permissions(temp_.path() / "in", fs::perms::all);
  fs::permissions(temp_.path() / "in" / "studio_walk_fast_02.bvh",
                  fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);

  auto run = [&](std::vector<std::string> args) {
    args.insert(args.end(), {"--library", library});
    return testing::RunMotionkb(args, temp_, as_user);
  };
  const std::vector<std::vector<std::string>> reads = {
      {"ls", "--clips"},
      {"show", "studio_walk_slow_01", "--json"},
      {"check"},
      {"query", "search", "--json"},
      {"export", "studio_walk_slow_01", "-o", (out / "a.bvh").string()},
  };
  const std::vector<std::vector<std::string>> writes = {
      {"tag", "studio_walk_slow_01", "k=v"},
      {"import", good_b_},
      {"rm", "studio_walk_slow_01"},
  };
  struct Setting {
    const char* what;
    fs::perms folder, file;
    std::string problem;  // in each write's error
  };
  const fs::perms rx = fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                       fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec;
  const fs::perms r = fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read;
  const std::vector<Setting> settings = {
      {"read-only folder", rx,
       r | fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
       "cannot write: the folder " + folder.string() + " is not writable"},
      {"read-only file in a writable folder", fs::perms::all, r,
       "cannot write: the library file is read-only"},
  };
  for (const Setting& setting : settings) {
    SCOPED_TRACE(setting.what);
    fs::permissions(library, setting.file);
    fs::permissions(folder, setting.folder);
    for (const auto& args : reads) {
      const Process p = run(args);
      EXPECT_EQ(p.exit_code, 0) << args.front() << ": " << p.err;
      EXPECT_EQ(p.err.find("readonly database"), std::string::npos) << p.err;
    }
    for (const auto& args : writes) {
      const Process p = run(args);
      EXPECT_EQ(p.exit_code, 1) << args.front() << ": " << p.out << p.err;
      EXPECT_NE(p.err.find(setting.problem), std::string::npos) << args.front() << ": " << p.err;
      EXPECT_EQ(p.err.find("not a motionkb library"), std::string::npos) << p.err;
    }
  }
  fs::permissions(folder, fs::perms::all);
  fs::permissions(library, fs::perms::owner_read | fs::perms::owner_write);
  // Nothing was written: the clip is as imported, untagged, and still there.
  const Process show =
      Motionkb({"show", "studio_walk_slow_01", "--json", "--library", library}, false);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_EQ(nlohmann::json::parse(show.out)["tags"].size(), 0u) << show.out;
}

}  // namespace
}  // namespace motionkb
