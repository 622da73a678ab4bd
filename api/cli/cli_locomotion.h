#pragma once
// The locomotion subcommands of the `motionkb` command line (docs/locomotion.md): `synth`
// (speed-parametric synthesis) and `fit-steps` (step control).

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct LocomotionCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `synth` and `fit-steps` to `app`. `library` and `json` are the global --library and
// --json values; a chosen subcommand sets `run`.
std::shared_ptr<LocomotionCommands> AddLocomotionCommands(CLI::App& app, const std::string& library,
                                                          bool& json, std::function<int()>& run);

}  // namespace motionkb
