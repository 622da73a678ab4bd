#pragma once
// Where a plan (query/plan.h PlanResult) goes (docs/scene.md, "Outputs"): one glTF file (GLB or
// .gltf) with every character, each a skin with its mesh and one animation named after it; a
// BVH file per character in a folder (DIR/{name}.bvh, world positions, the scene's fps, frame 0
// = scene time 0); or one JSON file with the report (app/plan_views.h) and each character's
// frames in the dense JSON clip form (docs/json-clip.md). The one path the command line and
// the service use.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "db/library.h"
#include "query/plan.h"

namespace motionkb {

enum class PlanFormat { kGlb, kGltf, kBvh, kJson };

// "glb", "gltf", "bvh" or "json"; nullopt for anything else.
std::optional<PlanFormat> ParsePlanFormat(std::string_view name);
// The format a path names: .glb, .gltf, .json (any case), else (a folder) bvh.
PlanFormat PlanFormatOfPath(const std::string& path);

struct PlanOutput {
  std::string path{};  // a file (glb, gltf, json) or a folder (bvh, made when missing)
  PlanFormat format = PlanFormat::kGlb;
  // glTF body: "mannequin", "none" or a mesh file (app/library_export.h ExportOptions::mesh).
  std::string mesh = "mannequin";
};

// The bytes of a glTF file (format kGlb or kGltf) holding every character of `result`.
Status EncodePlanGltf(const PlanResult& result, PlanFormat format, const std::string& mesh,
                      std::string& bytes);

// {"report": PlanReportJson, "clips": [each character's dense JSON clip document, named after
// it]} as text.
Result<std::string> PlanJsonText(const PlanResult& result);

// Writes the output (each file atomically) and returns the paths written, in the scene's
// order for BVH. kInvalidArgument for a plan without characters or frames.
Result<std::vector<std::string>> WritePlanOutput(const PlanResult& result,
                                                 const PlanOutput& output);

// Where POST /v1/plan's save_as stores the characters: each as the clip PREFIX + name in GROUP.
struct PlanSave {
  std::string group{};   // a group path; "" the top level
  std::string prefix{};  // before each character's name (clip names are library-wide)
  bool replace = false;  // a clip of the same name is replaced instead of refused
};

// Stores every character's clip (its skeleton stored when it is not), all in one transaction:
// all or none. Returns the ids in the scene's order. The names' and the group's errors are the
// library's (kInvalidArgument, kAlreadyExists), naming the clip.
Result<std::vector<int64_t>> SavePlanClips(Library& library, const PlanResult& result,
                                           const PlanSave& save);

}  // namespace motionkb
