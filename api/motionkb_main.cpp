#include "api/cli/cli.h"

int main(int argc, char** argv) { return motionkb::RunCli(argc, argv); }
