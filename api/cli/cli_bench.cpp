#include "api/cli/cli_bench.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

namespace motionkb {

namespace {

// The motionkb-bench that belongs to this binary: the file of that name in the folder of
// /proc/self/exe; "" when the running binary cannot be found.
std::string BenchProgramPath() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return (self.parent_path() / "motionkb-bench").string();
}

int ExecBench(const std::string& program, const std::vector<std::string>& args) {
  if (program.empty()) {
    std::fprintf(stderr,
                 "motionkb: bench: cannot find the running binary (/proc/self/exe), so "
                 "not motionkb-bench beside it either; run motionkb-bench directly\n");
    return 1;
  }
  if (::access(program.c_str(), X_OK) != 0) {
    std::fprintf(stderr,
                 "motionkb: bench: the benchmarks are a separate program, %s, and it is %s "
                 "(build it: cmake --build BUILD_DIR --target motionkb-bench, or ./run build)\n",
                 program.c_str(), errno == ENOENT ? "not there" : std::strerror(errno));
    return 1;
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);
  ::execv(program.c_str(), argv.data());
  std::fprintf(stderr, "motionkb: bench: cannot run %s: %s\n", program.c_str(),
               std::strerror(errno));
  return 1;
}

}  // namespace

void AddBenchFrontDoor(CLI::App& app, const std::string& library, std::function<int()>& run) {
  auto* bench = app.add_subcommand(
      "bench",
      "benchmarks that print JSON (runs motionkb-bench; `motionkb bench --help` lists them)");
  // Parse nothing after `bench`: options, --help and --library included, belong to
  // motionkb-bench, which has the same global --library.
  bench->fallthrough(false);
  bench->prefix_command();
  bench->allow_extras();
  bench->set_help_flag();
  bench->callback([&app, &library, &run, bench] {
    std::vector<std::string> args;
    if (app.get_option("--library")->count() > 0) args = {"--library", library};
    for (const std::string& arg : bench->remaining()) args.push_back(arg);
    run = [args] { return ExecBench(BenchProgramPath(), args); };
  });
}

}  // namespace motionkb
