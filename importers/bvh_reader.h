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

#include "base/status.h"
#include "base/work_limits.h"
#include "importers/imported_motion.h"

namespace motionkb {

struct BvhImportOptions {
  // Metres per source unit (0.01 for centimetres); 0 detects it from the rest pose's size.
  float scale = 0.0f;
  UpAxis up = UpAxis::kY;  // the source's up axis; kZ rotates the motion into Y-up
  // Frames, frame rate and joints over these are rejected before anything is allocated.
  WorkLimits limits;
};

// The unit a BVH file's lengths are in, chosen from the units motion-capture files use: the
// one that makes the rest pose a plausible human (docs/bvh.md, "Units").
struct UnitGuess {
  float metres_per_unit = 1.0f;
  std::string unit;        // UnitName(metres_per_unit): "cm", "CMU unit", ...
  bool plausible = false;  // some unit made a plausible human; false: a fallback, see note
  double height = 0.0;     // the rest pose's height below the pelvis (RestHeight), source units
  double leg = 0.0;        // its leg length (RestLegLength), source units; 0 without feet
  std::string note;        // when !plausible: what was measured and chosen, and --scale
};

// The candidates are m, cm, mm, inch, the CMU database's unit (1/0.45 inch) and foot. A unit
// is plausible when the rest pose is then 1.0-2.3 m tall (largest extent: height or T-pose
// span) and, when feet are found by name (motion/feet.h), its legs are 0.4-1.3 m long; among
// plausible units the one nearest a 1.7 m body with 0.9 m legs wins, m, cm and mm preferred
// over the rarer units by a margin. The rarer units (inch, CMU unit, foot) are taken only when
// the feet are found: a figure without them (a prop, a partial rig) is metric or warned about. When
// none is plausible (a prop, a 3-joint chain, a giant) the size rule decides and the note says so
// (SizeRuleUnitScale): the longest path between two leaves (end sites or childless joints) under 10
// units is metres, under 1000 centimetres, else millimetres. `skeleton` is unscaled.
UnitGuess GuessUnit(const Skeleton& skeleton);
// GuessUnit(skeleton).metres_per_unit.
float DetectUnitScale(const Skeleton& skeleton);
// The size rule alone (GuessUnit's fallback, and all there was before it): 1, 0.01 or 0.001.
float SizeRuleUnitScale(const Skeleton& skeleton);
// "m", "cm", "mm", "inch", "CMU unit", "foot", else the number of metres per unit ("0.05 m").
std::string UnitName(float metres_per_unit);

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

  // Parse's steps, in order (bvh_reader.cpp).
  struct ParseState;
  Status ReadHierarchy(ParseState& state, const WorkLimits& limits);
  Status ReadJoint(ParseState& state, const WorkLimits& limits);  // ROOT or JOINT name {
  Status ReadChannels(ParseState& state);                         // CHANNELS n name...
  Status ReadMotionHeader(ParseState& state, const WorkLimits& limits);
  Status ApplyUnits(ParseState& state, float requested_scale);
  Status ReadFrames(ParseState& state);
  Status ReadFrameValues(const ParseState& state, int64_t f, const char* q, const char* line_end);
  void PoseFrame(ParseState& state, int64_t f);

  std::string file_bytes_;
  std::vector<JointChannels> channels_;
  std::vector<float> values_;
  std::vector<int> open_joints_;
};

}  // namespace motionkb
