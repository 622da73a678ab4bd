#pragma once
// The service's subcommands of the `motionkb` command line: `serve` and `token add|ls|rm`.

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct ServiceCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `serve` and `token` to `app`. `library` is the global --library value; a chosen
// subcommand sets `run`.
std::shared_ptr<ServiceCommands> AddServiceCommands(CLI::App& app, const std::string& library,
                                                    std::function<int()>& run);

}  // namespace motionkb
