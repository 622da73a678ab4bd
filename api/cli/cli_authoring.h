#pragma once
// The authoring edges of the `motionkb` command line: `limits` (show and set a skeleton's joint
// limits, in degrees) and the `--limits report|clamp|reject` option of `import` (its per-file
// summaries are in app/json_views.h, shared with the service). docs/json-clip.md describes
// skeleton documents (`limits --from`).

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/library_import.h"
#include "base/work_limits.h"
#include "motion/joint_limits.h"

namespace CLI {
class App;
}

namespace motionkb {

struct AuthoringCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `limits` to `app`. `library` and `json` are the global --library and --json values; a
// chosen subcommand sets `run`.
std::shared_ptr<AuthoringCommands> AddAuthoringCommands(CLI::App& app, const std::string& library,
                                                        bool& json, std::function<int()>& run);

// Adds --limits report|clamp|reject (default report) to `import`, into `policy`.
void AddImportLimitsOption(CLI::App& import, std::string& policy);
// --max-fps, --max-frames, --max-joints, --max-samples, --max-keys (base/work_limits.h), the
// same on `import` and `serve`.
void AddWorkLimitOptions(CLI::App& command, WorkLimits& limits);

// A --set value "JOINT:AXIS=MIN..MAX" (degrees): the joint, the axis (0 = x, 1 = y, 2 = z) and
// the range in radians; kInvalidArgument naming the malformed flag.
struct LimitSetting {
  std::string joint;
  int axis = 0;
  float min = 0.0f;
  float max = 0.0f;
};
Result<LimitSetting> ParseLimitSetting(const std::string& text);

}  // namespace motionkb
