#pragma once
// Shared test helpers: temporary folders, the mocap data set, small synthetic skeletons.

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

namespace motionkb::testing {

// A fresh folder under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  // Writes `text` to a file in this folder and returns its path.
  std::string Write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

// $MOTIONKB_MOCAP_DIR, else ../shared/mocap beside the repository. nullopt when absent.
std::optional<std::filesystem::path> MocapDir();
// MocapDir()/bandai-namco-1 when it holds .bvh files.
std::optional<std::filesystem::path> BandaiDir();
// The message tests print when they skip for lack of the data set.
std::string MocapSkipMessage();

// The two arrays hold the same bytes (floats compared bit for bit, -0.0 and NaNs included).
template <class T>
void ExpectSameBits(const std::vector<T>& a, const std::vector<T>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  if (a.empty()) return;  // memcmp must not see the null data() of an empty vector
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(T)), 0) << what;
}

// Path of the built `motionkb` binary (set by CMake).
std::string MotionkbBinary();

// `arg` quoted for /bin/sh: inside single quotes, with each ' written as '\''.
std::string ShellQuoted(const std::string& arg);
// The whole file as bytes; empty when it cannot be read.
std::string ReadFile(const std::string& path);

// A finished child process: its exit status (-1 when it did not exit normally) and output.
struct Process {
  int exit_code = -1;
  std::string out;
  std::string err;
};
// Runs `argv` through /bin/sh with stdin from /dev/null, collecting stdout and stderr (stderr
// goes through a file in `scratch`). `env` is prefixed to the command as is (`A=1 B=2`).
Process RunProcess(const std::vector<std::string>& argv, const TempDir& scratch,
                   const std::string& env = "");
// RunProcess of the built motionkb with `args`.
Process RunMotionkb(const std::vector<std::string>& args, const TempDir& scratch,
                    const std::string& env = "");

// Runs `node tests/js/SCRIPT ARGS...` (the npm tools pinned in tests/js) and parses its standard
// output as JSON into *out. False, with the reason in *why, when node or one of `packages`
// (folders under tests/js/node_modules) is missing: the caller skips, saying why. With node and
// the packages present, a failing script or output that is not JSON is also a test failure.
bool RunNodeScript(const std::string& script, const std::vector<std::string>& args,
                   const std::vector<std::string>& packages, nlohmann::json* out, std::string* why);
// The repository root (set by CMake).
std::filesystem::path SourceDir();
// Runs tests/js/validate_json_schema.mjs with docs/SCHEMA over `files` into *report; false
// (with the reason) when node or ajv is missing. A script that fails, or answers for another
// number of files, while both are present is a test failure.
bool ValidateJsonSchema(const std::string& schema, const std::vector<std::string>& files,
                        nlohmann::json* report, std::string* why);

}  // namespace motionkb::testing

// Skips the current test, saying why, when the Bandai data set is absent.
#define MOTIONKB_REQUIRE_BANDAI(dir_var)                                            \
  auto dir_var##_optional = ::motionkb::testing::BandaiDir();                       \
  if (!dir_var##_optional) GTEST_SKIP() << ::motionkb::testing::MocapSkipMessage(); \
  const std::filesystem::path dir_var = *dir_var##_optional
