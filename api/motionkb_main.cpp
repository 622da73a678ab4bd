#include "api/cli.h"

int main(int argc, char** argv) { return motionkb::RunCli(argc, argv); }
