#pragma once
// The `motionkb` command line. Exit codes: 0 success, 1 the operation failed (bad input,
// missing clip, failed files, problems found by check), 2 the command line itself is wrong.

namespace motionkb {

int RunCli(int argc, char** argv);

}  // namespace motionkb
