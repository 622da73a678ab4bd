#pragma once
// The `motionkb` command line. Exit codes: 0 success, 1 the operation failed (bad input,
// missing clip, failed files, problems found by check), 2 the command line itself is wrong.

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace motionkb {

// Commands another shell adds beside the CLI's own (the binary, api/motionkb_main.cpp, adds
// the service's `serve` and `token`, so that the CLI never includes the service): it adds
// subcommands to `app`, given the global --library value, and a chosen one sets `run`. What
// it returns (its parsed arguments) is kept alive until `run` has run.
using CommandGroup = std::function<std::shared_ptr<void>(CLI::App& app, const std::string& library,
                                                         std::function<int()>& run)>;

// Parses the command line (with the groups of `more` registered after the library, check and
// bench commands) and runs the chosen command; returns the exit code.
int RunCli(int argc, char** argv, const std::vector<CommandGroup>& more = {});

}  // namespace motionkb
