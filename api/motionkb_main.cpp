// The `motionkb` binary: the command line (api/cli/) with the service's commands (serve,
// token: api/serve_cli.h) composed in here, so that neither shell includes the other.

#include "api/cli/cli.h"
#include "api/serve_cli.h"

int main(int argc, char** argv) {
  return motionkb::RunCli(argc, argv, {motionkb::AddServiceCommands});
}
