#pragma once
// A user's mesh (OBJ, PLY, OFF or STL, read with OpenMesh) bound to a skeleton automatically.
//
// The mesh must be modelled in the skeleton's rest pose (every joint rotation identity), Y up,
// in `scale` metres per unit. Binding (docs/gltf.md, "Meshes"): every bone is a segment that
// moves with its near joint: parent -> child for each joint, joint -> end site for each end
// site, and for a leaf joint with neither, a stub continuing its parent bone for half its
// length. A vertex's distance d to each joint's nearest segment gives the weight
// 1 / (d + 1 cm)^4; the four largest are kept, those under 1% of the largest dropped, and the
// rest normalised to sum to 1. Normals come from the file, else from OpenMesh.

#include <string>

#include "base/status.h"
#include "exporters/body_mesh.h"
#include "motion/skeleton.h"

namespace motionkb {

struct MeshBindOptions {
  float scale = 1.0f;          // metres per mesh unit
  int max_influences = 4;      // 1 to 4 joints per vertex
  float falloff_power = 4.0f;  // weights fall as 1 / (d + softening)^power
  float softening = 0.01f;     // metres
};

// Reads `path` (the extension picks the format) and binds it to `skeleton`.
Result<BodyMesh> ReadBodyMesh(const std::string& path, const Skeleton& skeleton,
                              const MeshBindOptions& options = {});

// Binds rest-pose positions to `skeleton` as above; weights and joints are filled in place.
Status BindToSkeleton(const Skeleton& skeleton, const MeshBindOptions& options, BodyMesh& body);

// Writes `body` (positions, normals, triangles) to an OBJ, PLY, OFF or STL file with OpenMesh.
Status WriteBodyMesh(const BodyMesh& body, const std::string& path);

}  // namespace motionkb
