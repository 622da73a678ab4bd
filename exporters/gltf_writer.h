#pragma once
// glTF 2.0 export (.glb by default, .gltf by option), written with tinygltf. The layout is in
// docs/gltf.md; in short, for each character (a skeleton and clips of it) in one scene:
//  - a node per joint, named after it, at its rest offset (rest rotations are identity), and
//    a node per end site; a skin over the joint nodes with inverse bind matrices of the rest
//    pose; optionally a skinned mesh (exporters/mannequin.h or exporters/mesh_skinning.h);
//  - an animation per clip: one time input (frame f at f / fps, with min and max), a rotation
//    channel per joint, a translation channel for the root and, when the clip animates joint
//    translations, for every other joint; LINEAR by default, STEP by option;
//  - extras with everything else the library knows (docs/gltf.md, "Extras").
// The output passes the Khronos glTF validator with no errors and no warnings.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "exporters/body_mesh.h"
#include "motion/clip.h"
#include "motion/clip_analysis.h"
#include "motion/skeleton.h"

namespace motionkb {

enum class GltfContainer { kGlb, kGltf };
enum class GltfInterpolation { kLinear, kStep };

struct GltfCharacter {
  std::string name;  // the skin's name; "" uses the skeleton's name
  const Skeleton* skeleton = nullptr;
  std::vector<const Clip*> clips;  // one animation each; every clip animates `skeleton`
  const BodyMesh* body = nullptr;  // the visible body in the rest pose; nullptr: joints only
  // Each clip's analysis for its animation's extras (docs/gltf.md, "Analysis facts"): empty,
  // or one per clip, nullptr for a clip without one.
  std::vector<const ClipAnalysis*> analyses;
};

struct GltfExportOptions {
  GltfContainer container = GltfContainer::kGlb;
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  // .gltf only: "" embeds the buffer as a data: URI; otherwise the buffer is the external
  // file at this URI (relative to the .gltf; see GltfFileUri) and its bytes are returned in
  // `external_buffer`.
  std::string buffer_uri;
};

// A file name as a relative URI: every byte but A-Z a-z 0-9 - . _ ~ percent-encoded.
std::string GltfFileUri(std::string_view file_name);

// Writes one scene holding every character; `out` receives the file's bytes.
Status WriteGltf(std::span<const GltfCharacter> characters, const GltfExportOptions& options,
                 std::string& out, std::string* external_buffer = nullptr);

}  // namespace motionkb
