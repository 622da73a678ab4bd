#pragma once
// The helpers every `motionkb` subcommand shares: the error exit, opening the library, the
// --json flag and printing JSON, and the option blocks several commands take (where a computed clip
// goes). Written once here so that every command fails, opens and prints the same way.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/clip_output.h"
#include "base/status.h"
#include "db/library.h"

namespace CLI {
class App;
}

namespace motionkb {

// The exit codes of README.md: 1 the operation failed, 2 the command line is wrong.
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Prints "motionkb: MESSAGE" on standard error and returns kExitFailure.
int Fail(const std::string& message);
int Fail(const Status& status);

// Opens the library at `path` that must exist (kNotFound naming the file otherwise).
Result<std::unique_ptr<Library>> OpenExisting(const std::string& path, bool read_only);

// Adds the global --library option to `app`, read into `library`: $MOTIONKB_LIBRARY when set
// and not empty, else ./library.mkb, unless the command line names one. motionkb and
// motionkb-bench (bench/bench_cli.cpp) share it, so that both find a library alike.
void AddLibraryOption(CLI::App& app, std::string& library);

// Prints `value` as indented JSON (base/json_text.h) and a newline on standard output.
void PrintJson(const nlohmann::json& value);

// Adds --json ("print JSON", or `help`) to a subcommand, into `json`: the one global switch
// every command that prints JSON reads (and prints with PrintJson).
void AddJsonFlag(CLI::App& command, bool& json, const std::string& help = "print JSON");

// Adds -o/--output, --save-as, --group and --replace to a subcommand.
void AddClipOutputOptions(CLI::App& command, ClipOutput& output);

}  // namespace motionkb
