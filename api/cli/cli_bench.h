#pragma once
// `motionkb bench ...`: the front door to the benchmark program. The benchmarks live in
// bench/ and build as their own binary, motionkb-bench, beside motionkb; this subcommand runs
// it with the same arguments, so that the command line links none of their code.

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

// Adds `bench` to `app`: everything after `bench` goes to motionkb-bench as given (its own
// --help included), with `--library FILE` first when the global --library was given before
// `bench`. `library` is the global --library value; choosing `bench` sets `run`, which
// replaces this process by motionkb-bench or, when that cannot be run, says what is missing
// and returns 1.
void AddBenchFrontDoor(CLI::App& app, const std::string& library, std::function<int()>& run);

}  // namespace motionkb
