#pragma once
// Motion quality measures: foot skate during contacts, continuity (no NaN, no jumps or
// quaternion flips between frames) and joint limits. docs/blending.md defines each.

#include <string>
#include <vector>

#include "db/clip.h"
#include "db/clip_analysis.h"
#include "db/feet.h"
#include "db/joint_limits.h"
#include "db/skeleton.h"
#include "db/status.h"

namespace motionkb {

// Foot skate of one contact: horizontal travel of the planted point of the foot. Per frame
// step of the contact, the smaller of the ankle's and the toe's horizontal displacement (the
// ankle's alone when the skeleton has no toe), summed over the contact; centimetres.
struct ContactSkate {
  Side foot = Side::kLeft;
  int first = 0;  // frames first..last of the contact
  int last = 0;
  double cm = 0.0;
};

struct SkateReport {
  int contacts = 0;
  double mean_cm = 0.0;  // per contact; 0 without contacts
  double max_cm = 0.0;
  double p95_cm = 0.0;  // nearest-rank 95th percentile over contacts
  std::vector<ContactSkate> per_contact;
};

// Skate of every contact of `analysis` (the clip's, from AnalyzeClip) that overlaps frames
// first..last (the whole clip by default; a window counts only its frame steps). kInvalidArgument
// when the feet are not found or the analysis is of another frame count.
Result<SkateReport> MeasureFootSkate(const Skeleton& skeleton, const Clip& clip,
                                     const SkeletonFeet& feet, const ClipAnalysis& analysis,
                                     int first = 0, int last = -1);

struct ContinuityReport {
  bool finite = true;            // every root position, rotation and translation is finite
  int first_non_finite = -1;     // frame, -1 when finite
  double max_step_rad = 0.0;     // largest shortest-arc angle between a joint's rotations in
                                 // consecutive frames
  int max_step_joint = -1;       // where it is (-1 with fewer than two frames)
  int max_step_frame = -1;       // the later frame of the pair
  int sign_flips = 0;            // consecutive pairs (joint, frame) with dot(q[f-1], q[f]) < 0
  double max_root_step_m = 0.0;  // largest world position change between consecutive frames
                                 // of the motion carrier (db/motion_carrier.h)
  int root_step_joint = 0;       // that joint: 0, or e.g. `Hips` below a static `joint_Root`
  LimitReport limits;            // db/joint_limits.h, against the skeleton's limits
};

ContinuityReport MeasureContinuity(const Skeleton& skeleton, const Clip& clip);

struct MotionQuality {
  bool has_feet = false;  // skate measured (feet found)
  std::string note;       // why skate was not measured
  SkateReport skate;
  ContinuityReport continuity;
};

// Analyses the clip (AnalyzeClip with default options) and measures skate and continuity.
// kInvalidArgument when the clip's shape does not fit the skeleton; non-finite values are
// reported (continuity.finite false, note set), not an error.
Result<MotionQuality> MeasureMotionQuality(const Skeleton& skeleton, const Clip& clip);

}  // namespace motionkb
