// `motionkb bench ...` (api/cli/cli_bench.h): the benchmarks are their own program,
// motionkb-bench beside motionkb, and the subcommand runs it with the same arguments. Run as
// the real binaries: the arguments, --library before and after `bench`, usage errors, and a
// motionkb with no motionkb-bench beside it.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using testing::Process;
using testing::RunMotionkb;
using testing::RunProcess;
using testing::TempDir;

std::string BenchBinary() {
  return (fs::path(testing::MotionkbBinary()).parent_path() / "motionkb-bench").string();
}

std::set<std::string> Keys(const nlohmann::json& object) {
  std::set<std::string> keys;
  for (const auto& [key, value] : object.items()) keys.insert(key);
  return keys;
}

TEST(BenchFrontDoorTest, HelpIsTheBenchProgramsOwn) {
  TempDir temp;
  Process help = RunMotionkb({"bench", "--help"}, temp);
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("motionkb-bench"), std::string::npos) << help.out;
  for (const char* name : {"import", "gltf", "bake", "slow-clients", "upload", "data-version",
                           "search", "analyze", "blend", "synth"}) {
    EXPECT_NE(help.out.find(name), std::string::npos) << name << " missing from\n" << help.out;
  }
  // motionkb's own help still lists the subcommand.
  Process top = RunMotionkb({"--help"}, temp);
  ASSERT_EQ(top.exit_code, 0) << top.err;
  EXPECT_NE(top.out.find("bench"), std::string::npos) << top.out;
}

TEST(BenchFrontDoorTest, PrintsWhatTheProgramPrintsForTheSameArguments) {
  TempDir temp;
  Process through = RunMotionkb({"bench", "gltf", "--frames", "12", "--repeat", "1"}, temp);
  Process direct = RunProcess({BenchBinary(), "gltf", "--frames", "12", "--repeat", "1"}, temp);
  ASSERT_EQ(through.exit_code, 0) << through.err;
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  const nlohmann::json a = nlohmann::json::parse(through.out);
  const nlohmann::json b = nlohmann::json::parse(direct.out);
  EXPECT_EQ(a["benchmark"], "gltf");
  EXPECT_EQ(a["input"]["frames"], 12);  // the option reached the program
  EXPECT_EQ(a["runs"], 1);
  EXPECT_EQ(Keys(a), Keys(b));
  EXPECT_EQ(a["input"], b["input"]);  // everything but the timings is the same
}

// bench data-version on a tiny input: every measure and its baselines are there (a benchmark
// is not a test: no figure is judged), and its options are checked.
TEST(BenchFrontDoorTest, DataVersionPrintsTheCheckBesideItsBaselines) {
  TempDir temp;
  Process run = RunMotionkb(
      {"bench", "data-version", "--segments", "20", "--repeat", "50", "--requests", "3"}, temp);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json out = nlohmann::json::parse(run.out);
  EXPECT_EQ(out["benchmark"], "data-version");
  EXPECT_EQ(out["segments"], 20);
  EXPECT_EQ(out["requests"], 3);
  EXPECT_GT(out["clips"].get<int>(), 0);
  for (const char* key :
       {"data_version_us", "data_version_after_commit_us", "bare_data_version_exec_us",
        "select_1_exec_us", "search_request_us", "health_request_us"}) {
    ASSERT_TRUE(out.contains(key)) << key << " missing from " << out;
    EXPECT_GT(out[key].get<double>(), 0.0) << key;
  }
  EXPECT_EQ(RunMotionkb({"bench", "data-version", "--repeat", "10"}, temp).exit_code, 2);
}

TEST(BenchFrontDoorTest, TheLibraryReachesTheProgramFromEitherSideOfBench) {
  TempDir temp;
  const std::string before = temp.File("before.mkb"), after = temp.File("after.mkb");
  const std::string from_env = temp.File("env.mkb");
  // bench synth opens the library without creating it: the error names the file it was given.
  Process a = RunMotionkb({"--library", before, "bench", "synth"}, temp);
  EXPECT_EQ(a.exit_code, 1);
  EXPECT_NE(a.err.find("before.mkb"), std::string::npos) << a.err;
  Process b = RunMotionkb({"bench", "synth", "--library", after}, temp);
  EXPECT_EQ(b.exit_code, 1);
  EXPECT_NE(b.err.find("after.mkb"), std::string::npos) << b.err;
  Process c = RunMotionkb({"bench", "synth"}, temp, "MOTIONKB_LIBRARY=" + from_env);
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("env.mkb"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(before) || fs::exists(after) || fs::exists(from_env));
}

TEST(BenchFrontDoorTest, UsageErrorsExitWithTwo) {
  TempDir temp;
  EXPECT_EQ(RunMotionkb({"bench"}, temp).exit_code, 2);
  Process unknown = RunMotionkb({"bench", "no-such-benchmark"}, temp);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("A subcommand is required"), std::string::npos) << unknown.err;
  EXPECT_EQ(RunMotionkb({"bench", "gltf", "--frames", "1"}, temp).exit_code, 2);  // range 2..
  EXPECT_EQ(RunMotionkb({"bench", "import"}, temp).exit_code, 2);                 // DIR is required
}

TEST(BenchFrontDoorTest, SaysWhatIsMissingWithoutTheProgram) {
  // A motionkb alone in a folder (a copy: /proc/self/exe would see through a symlink).
  TempDir temp;
  const fs::path alone = temp.path() / "bin" / "motionkb";
  fs::create_directories(alone.parent_path());
  fs::copy_file(testing::MotionkbBinary(), alone);
  Process run = RunProcess({alone.string(), "bench", "gltf", "--repeat", "1"}, temp);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(run.out.empty()) << run.out;
  EXPECT_NE(run.err.find((alone.parent_path() / "motionkb-bench").string()), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("not there"), std::string::npos) << run.err;
  // The rest of the command line works without it.
  Process init = RunProcess({alone.string(), "--library", temp.File("lib.mkb"), "init"}, temp);
  EXPECT_EQ(init.exit_code, 0) << init.err;
}

}  // namespace
}  // namespace motionkb
