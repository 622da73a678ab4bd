#pragma once
// The `motionkb skeleton` subcommands: `skeleton ls` (the stored skeletons: id, name, joints,
// unit, clips) and `skeleton rename SKELETON NAME` (Library::RenameSkeleton).

#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace motionkb {

struct SkeletonCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `skeleton ls` and `skeleton rename` to `app`. `library` and `json` are the global
// --library and --json values; a chosen subcommand sets `run`.
std::shared_ptr<SkeletonCommands> AddSkeletonCommands(CLI::App& app, const std::string& library,
                                                      bool& json, std::function<int()>& run);

}  // namespace motionkb
