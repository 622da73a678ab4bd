// Tiny inputs that ask for huge work (base/work_limits.h), numbers beyond double's range, and
// file references that leave their folder: each a clean error naming the field and the limit,
// checked before anything is allocated, and nothing stored.

#include "base/work_limits.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "base/file_bytes.h"
#include "db/library.h"
#include "importers/json_clip.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::RunMotionkb;
using testing::TempDir;

json Skeleton2() {
  return {{"name", "two"},
          {"joints",
           {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.9, 0}}},
            {{"name", "Spine"}, {"parent", "Hips"}, {"offset", {0, 0.1, 0}}}}}};
}

// A keyframe document: two root keys over `duration` seconds at `fps`.
json Keys(double fps, double duration) {
  return {
      {"format", "motionkb-clip"},
      {"version", 1},
      {"name", "tiny"},
      {"fps", fps},
      {"skeleton", Skeleton2()},
      {"keys",
       {{"duration", duration},
        {"root",
         {{{"t", 0}, {"position", {0, 0.9, 0}}}, {{"t", duration}, {"position", {1, 0.9, 0}}}}}}}};
}

TEST(WorkLimitsTest, MessagesNameTheAmountTheLimitAndTheFlag) {
  const WorkLimits limits;
  EXPECT_TRUE(limits.CheckFps(120.0, "fps").ok());
  EXPECT_EQ(limits.CheckFps(454545.0, "fps").message(),
            "fps: 454545 fps is above the limit of 1000 (--max-fps)");
  EXPECT_FALSE(limits.CheckFps(std::nan(""), "fps").ok());
  EXPECT_EQ(limits.CheckFrames(1e6, 2, "keys.duration").message(),
            "keys.duration: 1000000 frames is above the limit of 200000 (--max-frames)");
  EXPECT_NE(limits.CheckFrames(100'000, 500, "").message().find("--max-samples"),
            std::string::npos);
  EXPECT_FALSE(limits.CheckFrames(std::numeric_limits<double>::infinity(), 1, "").ok());
  EXPECT_NE(limits.CheckJoints(5000, "").message().find("--max-joints"), std::string::npos);
  EXPECT_NE(limits.CheckKeys(2'000'000, "").message().find("--max-keys"), std::string::npos);
}

TEST(WorkLimitsTest, KeyframeDocumentsAreHeldToTheLimitsBeforeBaking) {
  // 454,545 fps: a 56 KB document that once baked a million frames.
  auto fast = ParseJsonClip(Keys(454545, 2.2).dump(), "tiny.json");
  ASSERT_FALSE(fast.ok());
  EXPECT_NE(fast.status().message().find("tiny.json: fps: 454545 fps is above the limit of "
                                         "1000 (--max-fps)"),
            std::string::npos)
      << fast.status().message();
  // A legal rate over a very long duration.
  auto long_keys = ParseJsonClip(Keys(30, 100000).dump(), "tiny.json");
  ASSERT_FALSE(long_keys.ok());
  EXPECT_NE(long_keys.status().message().find("keys.duration"), std::string::npos)
      << long_keys.status().message();
  EXPECT_NE(long_keys.status().message().find("--max-frames"), std::string::npos);
  // Raised by the caller, the same document is read.
  WorkLimits raised;
  raised.max_frames = 4'000'000;
  raised.max_samples = 8'000'000;
  EXPECT_TRUE(ParseJsonClip(Keys(30, 100000).dump(), "tiny.json", nullptr, raised).ok());
  EXPECT_TRUE(ParseJsonClip(Keys(30, 2.0).dump(), "tiny.json").ok());
}

TEST(WorkLimitsTest, NumbersBeyondDoubleRangeAreASyntaxErrorNotACrash) {
  std::string text = Keys(30, 2.0).dump();
  text.replace(text.find("\"fps\":30"), 8, "\"fps\":1e309");
  auto parsed = ParseJsonClip(text, "big.json");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(parsed.status().message().find("big.json"), std::string::npos);
  EXPECT_NE(parsed.status().message().find("1e309"), std::string::npos)
      << parsed.status().message();
  EXPECT_FALSE(
      ParseJsonSkeleton("{\"format\":\"motionkb-skeleton\",\"version\":-1e400}", "s.json").ok());
}

TEST(WorkLimitsTest, OnlyRegularFilesAreRead) {
  TempDir dir;
  for (const std::string& path :
       std::vector<std::string>{"/dev/zero", "/dev/null", dir.path().string()}) {
    auto bytes = ReadFileBytes(path);
    ASSERT_FALSE(bytes.ok()) << path;
    EXPECT_NE(bytes.status().message().find("not a regular file"), std::string::npos)
        << bytes.status().message();
  }
  const std::string fifo = dir.File("pipe.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(ReadFileBytes(fifo).ok());  // and it does not block waiting for a writer
  const std::string big = dir.Write("big.json", std::string(2000, ' '));
  EXPECT_FALSE(ReadFileBytes(big, 1000).ok());
  EXPECT_EQ(ReadFileBytes(big)->size(), 2000u);
}

// The CLI: each case fails with exit 1 (not a crash), says why, and stores nothing.
TEST(WorkLimitsCliTest, BadDocumentsFailCleanlyAndStoreNothing) {
  TempDir dir;
  const std::string library = dir.File("lib.mkb");
  ASSERT_EQ(RunMotionkb({"init", "--library", library}, dir).exit_code, 0);
  std::filesystem::create_directories(dir.path() / "clips");
  std::filesystem::create_directories(dir.path() / "elsewhere");
  dir.Write("elsewhere/two.skeleton.json", [] {
    json doc = Skeleton2();
    doc["format"] = "motionkb-skeleton";
    doc["version"] = 1;
    return doc.dump();
  }());
  std::filesystem::create_symlink(dir.path() / "elsewhere" / "two.skeleton.json",
                                  dir.path() / "clips" / "link.skeleton.json");
  auto referring = [&](const std::string& reference) {
    json doc = Keys(30, 2.0);
    doc["skeleton"] = reference;
    return doc.dump();
  };
  std::string overflow = Keys(30, 2.0).dump();
  overflow.replace(overflow.find("\"fps\":30"), 8, "\"fps\":1e309");
  struct Case {
    std::string file, text, says;
  };
  for (const Case& c : {Case{"fast.json", Keys(454545, 2.2).dump(), "--max-fps"},
                        Case{"long.json", Keys(30, 100000).dump(), "--max-frames"},
                        Case{"overflow.json", overflow, "1e309"},
                        Case{"proc.json", referring("/proc/self/mem"), "no absolute paths"},
                        Case{"up.json", referring("../elsewhere/two.skeleton.json"), "no '..'"},
                        Case{"link.json", referring("link.skeleton.json"), "outside"}}) {
    SCOPED_TRACE(c.file);
    const std::string path = dir.Write("clips/" + c.file, c.text);
    auto run = RunMotionkb({"import", "--library", library, path}, dir);
    EXPECT_EQ(run.exit_code, 1) << run.err;
    EXPECT_NE(run.err.find(c.says), std::string::npos) << run.err;
  }
  // The folder named by --skeleton-dir is allowed.
  const std::string ok = dir.Write("clips/ok.json", referring("two.skeleton.json"));
  auto run = RunMotionkb(
      {"import", "--library", library, ok, "--skeleton-dir", (dir.path() / "elsewhere").string()},
      dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  auto opened = Library::Open(library);
  ASSERT_TRUE(opened.ok());
  auto clips = (*opened)->ListClips("");
  ASSERT_TRUE(clips.ok());
  ASSERT_EQ(clips->size(), 1u);  // only ok.json's
  // --max-fps raises the limit.
  json fast_doc = Keys(2000, 0.5);
  fast_doc["name"] = "fast";
  const std::string fast = dir.Write("clips/fast2.json", fast_doc.dump());
  EXPECT_EQ(RunMotionkb({"import", "--library", library, fast}, dir).exit_code, 1);
  EXPECT_EQ(RunMotionkb({"import", "--library", library, fast, "--max-fps", "5000"}, dir).exit_code,
            0);
}

}  // namespace
}  // namespace motionkb
