#include "tests/support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

namespace motionkb::testing {

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device device;
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path candidate =
        fs::temp_directory_path() /
        ("motionkb-test-" + std::to_string(::getpid()) + "-" + std::to_string(device()));
    if (fs::create_directory(candidate)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::Write(const std::string& name, const std::string& text) const {
  const std::string path = File(name);
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

std::optional<fs::path> MocapDir() {
  const char* env = std::getenv("MOTIONKB_MOCAP_DIR");
  fs::path dir =
      env != nullptr && *env != '\0' ? fs::path(env) : SourceDir() / ".." / "shared" / "mocap";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

std::optional<fs::path> BandaiDir() {
  auto mocap = MocapDir();
  if (!mocap) return std::nullopt;
  fs::path dir = *mocap / "bandai-namco-1";
  std::error_code ec;
  if (!fs::exists(dir / "dataset-1_walk_normal_001.bvh", ec)) return std::nullopt;
  return dir;
}

std::string MocapSkipMessage() {
  return "the Bandai motion-capture set is not here: set MOTIONKB_MOCAP_DIR to the folder that "
         "holds bandai-namco-1/ (default ../shared/mocap beside the repository)";
}

std::string MotionkbBinary() { return MOTIONKB_BINARY; }

fs::path SourceDir() { return MOTIONKB_SOURCE_DIR; }

std::string ShellQuoted(const std::string& arg) {
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

Process RunProcess(const std::vector<std::string>& argv, const TempDir& scratch,
                   const std::string& env) {
  std::string command = env;
  for (const std::string& arg : argv) command += " " + ShellQuoted(arg);
  // A name per call, so that concurrent runs sharing one scratch folder do not mix stderr.
  static std::atomic<int> runs{0};
  const std::string err_file = scratch.File("stderr-" + std::to_string(runs++) + ".txt");
  command += " 2>" + ShellQuoted(err_file) + " </dev/null";
  Process run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    run.err = "cannot start: " + command;
    return run;
  }
  char buffer[65536];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) run.out.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = ReadFile(err_file);
  std::error_code ec;
  fs::remove(err_file, ec);
  return run;
}

Process RunMotionkb(const std::vector<std::string>& args, const TempDir& scratch,
                    const std::string& env) {
  std::vector<std::string> argv{MotionkbBinary()};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProcess(argv, scratch, env);
}

bool RunNodeScript(const std::string& script, const std::vector<std::string>& args,
                   const std::vector<std::string>& packages, nlohmann::json* out,
                   std::string* why) {
  const fs::path js = SourceDir() / "tests" / "js";
  const std::string node = MOTIONKB_NODE;
  if (node.empty()) {
    *why = "node is not installed (./run test installs it)";
    return false;
  }
  for (const std::string& package : packages) {
    if (!fs::exists(js / "node_modules" / package)) {
      *why = "the pinned npm package " + package +
             " is missing (./run test installs it with npm ci in tests/js)";
      return false;
    }
  }
  std::vector<std::string> argv{node, (js / script).string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const TempDir scratch;
  const Process run = RunProcess(argv, scratch);
  if (run.exit_code != 0) {
    *why =
        "node " + script + " failed with status " + std::to_string(run.exit_code) + ": " + run.err;
    ADD_FAILURE() << *why;
    return false;
  }
  *out = nlohmann::json::parse(run.out, nullptr, false);
  if (out->is_discarded()) {
    *why = "node " + script + " printed something that is not JSON: " + run.out.substr(0, 200);
    ADD_FAILURE() << *why;
    return false;
  }
  return true;
}

bool ValidateJsonSchema(const std::string& schema, const std::vector<std::string>& files,
                        nlohmann::json* report, std::string* why) {
  std::vector<std::string> args{(SourceDir() / "docs" / schema).string()};
  args.insert(args.end(), files.begin(), files.end());
  if (!RunNodeScript("validate_json_schema.mjs", args, {"ajv"}, report, why)) return false;
  if (!(*report)["files"].is_array() || (*report)["files"].size() != files.size()) {
    *why = "validate_json_schema.mjs printed something unexpected: " + report->dump();
    ADD_FAILURE() << *why;
    return false;
  }
  return true;
}

}  // namespace motionkb::testing
