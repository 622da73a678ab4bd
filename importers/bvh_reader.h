#pragma once
// BVH (Biovision Hierarchy) import. The rules are in docs/bvh.md; in short:
//  - any channel order per joint; 0 to 6 channels on any joint, each channel at most once;
//  - rotation channels multiply in listed order (Zrotation Xrotation Yrotation: Rz * Rx * Ry);
//  - position channels REPLACE the matching component of the joint's OFFSET (Assimp's and
//    bvh11's rule), they are not added to it;
//  - End Site blocks become skeleton end sites; units become metres, Z-up sources become Y-up.
// Errors read "file:line: expected X, found Y" and nothing of a failed file is returned.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "db/status.h"
#include "db/work_limits.h"
#include "importers/imported_motion.h"

namespace motionkb {

struct BvhImportOptions {
  // Metres per source unit (0.01 for centimetres); 0 detects it from the rest pose's size.
  float scale = 0.0f;
  UpAxis up = UpAxis::kY;  // the source's up axis; kZ rotates the motion into Y-up
  // Frames, frame rate and joints over these are rejected before anything is allocated.
  WorkLimits limits;
};

// Metres per unit guessed from a rest pose's size: the longest path between two leaves
// (end sites or childless joints) is ~1.5-2 body heights for a human. Under 10 units it is
// taken as metres, under 1000 as centimetres, else millimetres. `skeleton` is unscaled.
float DetectUnitScale(const Skeleton& skeleton);

// Parses BVH text. Reuses its buffers across calls, so one reader per thread parses many
// files without re-allocating. Not thread-safe.
class BvhReader {
 public:
  // Reads the whole file and parses it; the clip is named after the file's stem and carries
  // its file name and content hash.
  Result<ImportedMotion> ReadFile(const std::string& path, const BvhImportOptions& options = {});
  // Parses text; `file_label` prefixes error messages ("walk.bvh:12: ...").
  Result<ImportedMotion> Parse(std::string_view text, std::string_view file_label,
                               const BvhImportOptions& options = {});
  // The bytes of the last file ReadFile read (valid until the next call).
  std::string_view last_file_bytes() const { return file_bytes_; }

 private:
  struct JointChannels {
    int first_value = 0;             // index of the joint's first channel value in a frame line
    int position[3] = {-1, -1, -1};  // value index of X/Y/Z position, -1 when absent
    int rotation_count = 0;
    int rotation_axis[3] = {0, 0, 0};   // 0 = X, 1 = Y, 2 = Z, in listed order
    int rotation_value[3] = {0, 0, 0};  // value index of each listed rotation
  };

  std::string file_bytes_;
  std::vector<JointChannels> channels_;
  std::vector<float> values_;
  std::vector<int> open_joints_;
};

}  // namespace motionkb
