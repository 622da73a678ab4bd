#pragma once
// The blending subcommands of the `motionkb` command line (docs/blending.md): `sample` (the
// pose of a clip at a time), `transition` (crossfade or inertialize from one clip into
// another), `quality` (foot skate, continuity and joint limits of a clip) and `bench blend`.

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct BlendCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `sample`, `transition` and `quality` to `app` and `blend` to `bench`. `library` and
// `json` are the global --library and --json values; a chosen subcommand sets `run`.
std::shared_ptr<BlendCommands> AddBlendCommands(CLI::App& app, CLI::App& bench,
                                                const std::string& library, bool& json,
                                                std::function<int()>& run);

}  // namespace motionkb
