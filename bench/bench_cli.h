#pragma once
// motionkb-bench: the benchmarks, a program of their own so that the `motionkb` binary carries
// none of their code. `motionkb bench ARGS...` runs this program with the same ARGS
// (api/cli/cli_bench.h). Every subcommand prints one JSON document on standard output.
// Exit codes as motionkb's: 0 success, 1 the benchmark failed, 2 a wrong command line.

namespace motionkb {

int RunBenchCli(int argc, char** argv);

}  // namespace motionkb
