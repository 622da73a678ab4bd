#include "api/cli/cli_plan.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "api/cli/cli_support.h"
#include "app/plan_output.h"
#include "app/plan_views.h"
#include "app/scene_document.h"
#include "db/clip_index.h"
#include "query/plan.h"

namespace motionkb {

struct PlanCommand {
  std::string scene;
  std::string output;  // -o: a file (glb, gltf, json) or a folder (bvh); "" for none
  std::string format;  // "" follows -o's extension
  std::string mesh = "mannequin";
};

namespace {

// A line per character, per waypoint, per pair and per constraint: what the frames do.
void PrintPlan(const PlanResult& result) {
  for (const CharacterPlan& plan : result.characters) {
    std::printf(
        "%s: %d frames at %g fps, %zu segments, moves at %.2f s; deviation %.3f m mean, "
        "%.3f m max; skate %.2f cm per contact (max %.2f, worst source %.2f)%s\n",
        plan.name.c_str(), plan.clip.frame_count(), result.fps, plan.segments.size(),
        plan.schedule.start_moving, plan.mean_deviation, plan.max_deviation, plan.skate.mean_cm,
        plan.skate.max_cm, plan.worst_source_skate_cm,
        plan.stopped ? "; stopped on its point" : "");
    for (const WaypointReport& w : plan.waypoints) {
      if (w.asked_time >= 0.0) {
        std::printf("  waypoint %d: asked %.3f s, passed %.3f s (%+.0f frames), %.3f m away\n",
                    w.waypoint, w.asked_time, w.achieved_time,
                    (w.achieved_time - w.asked_time) * result.fps, w.closest_distance);
      } else {
        std::printf("  waypoint %d: passed %.3f s, %.3f m away\n", w.waypoint, w.achieved_time,
                    w.closest_distance);
      }
    }
    for (const std::string& change : plan.schedule.adjustments) {
      std::printf("  sync: %s\n", change.c_str());
    }
  }
  for (const PairDistance& pair : result.pairs) {
    std::printf("%s and %s: closest %.3f m at %.2f s\n", pair.a.c_str(), pair.b.c_str(),
                pair.closest, pair.time);
  }
  for (const std::string& line : result.sync_errors) std::printf("%s\n", line.c_str());
  for (const std::string& line : result.warnings) std::printf("warning: %s\n", line.c_str());
}

int CmdPlan(const std::string& library_path, bool as_json, const PlanCommand& a) {
  PlanOutput output;
  output.path = a.output;
  output.mesh = a.mesh;
  output.format = a.format.empty() ? PlanFormatOfPath(a.output) : *ParsePlanFormat(a.format);
  if (!a.format.empty() && a.output.empty()) {
    std::fprintf(stderr, "motionkb: --format %s needs -o (a file, or a folder for bvh)\n",
                 a.format.c_str());
    return kExitUsage;
  }
  // The scene first: a bad one is refused before the library is opened.
  auto scene = ReadSceneFile(a.scene);
  if (!scene.ok()) return Fail(scene.status());
  auto library = OpenExisting(library_path, /*read_only=*/true);
  if (!library.ok()) return Fail(library.status());
  auto index = ClipIndex::Load(**library);
  if (!index.ok()) return Fail(index.status());
  PlanResult result;
  const PlanJob job{.scene = &*scene,
                    .library = library->get(),
                    .index = &*index,
                    .limits = {},
                    .output = &result};
  if (Status planned = job.Run(); !planned.ok()) {
    return Fail(Status(planned.code(), a.scene + ": " + planned.message()));
  }
  std::vector<std::string> written;
  if (!output.path.empty()) {
    auto files = WritePlanOutput(result, output);
    if (!files.ok()) return Fail(files.status());
    written = std::move(files).value();
  }
  if (as_json) {
    nlohmann::json report = PlanReportJson(result);
    report["output"] = written;
    PrintJson(report);
    return 0;
  }
  PrintPlan(result);
  for (const std::string& file : written) std::printf("wrote %s\n", file.c_str());
  return 0;
}

}  // namespace

std::shared_ptr<PlanCommand> AddPlanCommand(CLI::App& app, const std::string& library, bool& json,
                                            std::function<int()>& run) {
  auto args = std::make_shared<PlanCommand>();
  PlanCommand& a = *args;
  auto* plan = app.add_subcommand(
      "plan",
      "plan a scene: paths, timed waypoints and several characters in sync (docs/scene.md)");
  plan->add_option("scene", a.scene, "the scene document (JSON)")->required();
  plan->add_option("-o,--output", a.output,
                   "a .glb, .gltf or .json file, or a folder for bvh (DIR/{name}.bvh)");
  plan->add_option("--format", a.format, "glb, gltf, bvh or json (default: -o's extension)")
      ->check(CLI::IsMember({"glb", "gltf", "bvh", "json"}));
  plan->add_option("--mesh", a.mesh,
                   "glTF body: mannequin (default), none, or a mesh file (OBJ, PLY, OFF, STL)");
  AddJsonFlag(*plan, json, "print the report as JSON");
  plan->callback([&run, &library, &json, &a] { run = [&] { return CmdPlan(library, json, a); }; });
  return args;
}

}  // namespace motionkb
