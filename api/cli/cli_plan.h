#pragma once
// `motionkb plan SCENE.json`: a scene (docs/scene.md) planned over the library, written as one
// glTF file with every character, a BVH file per character or JSON frames plus the report.

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct PlanCommand;  // the parsed arguments; keep it alive until `run` has run

// Adds `plan` to `app`. `library` and `json` are the global --library and --json values; the
// chosen subcommand sets `run`.
std::shared_ptr<PlanCommand> AddPlanCommand(CLI::App& app, const std::string& library, bool& json,
                                            std::function<int()>& run);

}  // namespace motionkb
