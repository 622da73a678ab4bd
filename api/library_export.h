#pragma once
// Exporting stored clips to files: the one path the command line (and later the service) uses.
// BVH and CSV hold one clip; glTF (.glb or .gltf) holds several clips of one skeleton as
// animations, and clips of several skeletons as several characters in one scene, each with
// its own skin and, by default, a mannequin body.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/library.h"
#include "importers/bvh_writer.h"
#include "importers/csv_table.h"
#include "importers/gltf_writer.h"

namespace motionkb {

enum class ExportFormat { kBvh, kGlb, kGltf, kCsv };

struct ExportOptions {
  ExportFormat format = ExportFormat::kGlb;
  // glTF body: "mannequin" (generated from each skeleton), "none", or a mesh file (OBJ, PLY,
  // OFF or STL) modelled in the rest pose, bound to each skeleton by importers/mesh_skinning.h.
  std::string mesh = "mannequin";
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  EulerOrder rotation_order = EulerOrder::kZXY;  // BVH channels and CSV angle columns
  float bvh_scale = 0.0f;                        // metres per BVH unit; 0: as imported
  CsvLayout csv_layout = CsvLayout::kLong;
};

struct ExportedFile {
  std::string bytes;
  std::string default_name;  // the first clip's (or the group's) name with the format's extension
  int clips = 0;
  int characters = 0;  // skeletons (glTF skins)
  int64_t frames = 0;
};

// "bvh", "glb", "gltf" or "csv"; nullopt for anything else.
std::optional<ExportFormat> ParseExportFormat(std::string_view name);

// Exports the clips named in `clips` (names or #ids), or, when `group` is not empty, every clip
// in that group and below ("/" for the whole library).
Result<ExportedFile> ExportClips(Library& library, const std::vector<std::string>& clips,
                                 const std::string& group, const ExportOptions& options);

// Writes `bytes` beside `path` and renames, so a failed write never leaves half a file.
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace motionkb
