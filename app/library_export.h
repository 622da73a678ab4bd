#pragma once
// Exporting stored clips to files: the one path the command line and the service use.
// BVH, CSV and JSON (docs/json-clip.md) hold one clip; glTF (.glb or .gltf) holds several clips of
// one skeleton as animations, and clips of several skeletons as several characters in one scene,
// each with its own skin and, by default, a mannequin body.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/library.h"
#include "exporters/bvh_writer.h"
#include "exporters/csv_writer.h"
#include "exporters/gltf_writer.h"
#include "exporters/json_clip_writer.h"

namespace motionkb {

enum class ExportFormat { kBvh, kGlb, kGltf, kCsv, kJson };

struct ExportOptions {
  ExportFormat format = ExportFormat::kGlb;
  // glTF body: "mannequin" (generated from each skeleton), "none", or a mesh file (OBJ, PLY,
  // OFF or STL) modelled in the rest pose, bound to each skeleton by exporters/mesh_skinning.h.
  std::string mesh = "mannequin";
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  EulerOrder rotation_order = EulerOrder::kZXY;  // BVH channels and CSV angle columns
  float bvh_scale = 0.0f;                        // metres per BVH unit; 0: as imported
  CsvLayout csv_layout = CsvLayout::kLong;
  // JSON: "" writes the skeleton inline; otherwise this reference ("#12", a file name).
  std::string json_skeleton_reference;
  // .gltf: "" embeds the buffer as a data: URI; otherwise the relative URI of an external .bin
  // (GltfFileUri of its name), whose bytes go to ExportedFile::external_buffer.
  std::string buffer_uri;
};

// The clips of one skeleton: one character of a glTF scene.
struct ExportCharacter {
  const Skeleton* skeleton = nullptr;
  std::vector<const Clip*> clips;
  std::vector<const ClipAnalysis*> analyses;  // glTF extras: empty, or one per clip (may be null)
};

struct ExportedFile {
  std::string bytes;
  std::string default_name;  // the first clip's (or the group's) name with the format's extension
  int clips = 0;
  int characters = 0;  // skeletons (glTF skins)
  int64_t frames = 0;
  std::string external_buffer;  // with ExportOptions::buffer_uri: the .bin's bytes
};

// "bvh", "glb", "gltf", "csv" or "json"; nullopt for anything else.
std::optional<ExportFormat> ParseExportFormat(std::string_view name);
// ".bvh", ".glb", ".gltf", ".csv" or ".json".
const char* ExportExtension(ExportFormat format);

// The bytes of `characters`' clips in options.format: the encoding part of ExportClips, for
// clips that are not stored (computed ones too). BVH, CSV and JSON (dense form) take exactly
// one clip; glTF any number of characters with one or more clips each.
Status EncodeClips(const std::vector<ExportCharacter>& characters, const ExportOptions& options,
                   std::string& bytes, std::string* external_buffer = nullptr);

// Exports the clips named in `clips` (names or #ids), or, when `group` is not empty, every clip
// in that group and below ("/" for the whole library). JSON writes the keyframe form when the
// clip has stored keys, else the dense form.
Result<ExportedFile> ExportClips(Library& library, const std::vector<std::string>& clips,
                                 const std::string& group, const ExportOptions& options);

// Writes `bytes` beside `path` and renames, so a failed write never leaves half a file.
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace motionkb
