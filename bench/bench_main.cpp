#include "bench/bench_cli.h"

int main(int argc, char** argv) { return motionkb::RunBenchCli(argc, argv); }
