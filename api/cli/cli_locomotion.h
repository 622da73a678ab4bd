#pragma once
// The locomotion subcommands of the `motionkb` command line (docs/locomotion.md): `synth`
// (speed-parametric synthesis), `fit-steps` (step control) and `bench synth` (the sweep of
// speed and turn-rate targets and the blend timing).

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct LocomotionCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `synth` and `fit-steps` to `app` and `synth` to `bench`. `library` and `json` are the
// global --library and --json values; a chosen subcommand sets `run`.
std::shared_ptr<LocomotionCommands> AddLocomotionCommands(CLI::App& app, CLI::App& bench,
                                                          const std::string& library, bool& json,
                                                          std::function<int()>& run);

}  // namespace motionkb
