#pragma once
// glTF 2.0 import (.gltf with external or embedded buffers, and .glb), read with tinygltf.
// The rules are in docs/gltf.md; in short:
//  - the skeleton is the chosen skin's joints (the first skin unless one is named), with their
//    parents and rest transforms from the nodes; without a skin, the animated node hierarchy;
//  - every animation of that skeleton becomes a clip, resampled at a fixed frame rate;
//    LINEAR, STEP and CUBICSPLINE samplers are evaluated as the glTF specification says;
//  - translation tracks of non-root joints become per-joint translations; scale tracks are
//    reported in the notes and ignored;
//  - the extras motionkb writes (fps, group, tags, description, source) are read back.
// Errors name the file and the accessor, animation, channel, node or joint that is wrong, and
// nothing of a failed file is returned.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "base/work_limits.h"
#include "importers/imported_motion.h"

namespace motionkb {

struct GltfImportOptions {
  // The skin (character) to import, by name; "" imports the first skin and says so in the
  // notes when the file has several.
  std::string skin;
  // Frames per second of the imported clips; 0 takes each animation's extras.fps, else 30.
  double fps = 0.0;
  // Frames, frames x joints, frame rate and joints per clip: over these an animation is
  // rejected before anything is allocated.
  WorkLimits limits;
};

// Reads a .gltf or .glb file (told apart by content, not by extension). External buffers are
// read from the file's folder; URIs that leave it are refused. Clips carry the file name and
// its content hash, unless the file's extras name the clip's original source and the motion
// is unchanged since motionkb wrote it (docs/gltf.md, "Extras").
Result<ImportedMotions> ReadGltfFile(const std::string& path,
                                     const GltfImportOptions& options = {});

// Parses glTF bytes. `file_label` (a file name) prefixes error messages and names clips of
// unnamed animations; `base_dir` is where external buffers are looked up ("" refuses them).
Result<ImportedMotions> ParseGltf(std::string_view bytes, std::string_view file_label,
                                  const std::string& base_dir,
                                  const GltfImportOptions& options = {});

// Every character of the file: for a file of several skins (and no GltfImportOptions::skin),
// one ImportedMotions per skin that some animation animates, in skin order, each with the
// clips of the animations that animate it (what `motionkb export` writes for clips of several
// skeletons comes back whole); clip names are unique across them. The file's notes (which
// skins were read, animations of no skin, skins without animations) are on the first.
// Otherwise (one skin, no skin, or a skin named) ParseGltf's one character.
Result<std::vector<ImportedMotions>> ParseGltfCharacters(std::string_view bytes,
                                                         std::string_view file_label,
                                                         const std::string& base_dir,
                                                         const GltfImportOptions& options = {});
Result<std::vector<ImportedMotions>> ReadGltfCharacters(const std::string& path,
                                                        const GltfImportOptions& options = {});

}  // namespace motionkb
