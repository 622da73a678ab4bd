#pragma once
// The blending subcommands of the `motionkb` command line (docs/blending.md): `sample` (the
// pose of a clip at a time), `transition` (crossfade or inertialize from one clip into
// another), `retime` and `quality` (foot skate, continuity and joint limits of a clip).

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct BlendCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `sample`, `transition`, `retime` and `quality` to `app`. `library` and `json` are the
// global --library and --json values; a chosen subcommand sets `run`.
std::shared_ptr<BlendCommands> AddBlendCommands(CLI::App& app, const std::string& library,
                                                bool& json, std::function<int()>& run);

}  // namespace motionkb
