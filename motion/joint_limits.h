#pragma once
// Joint angle limits (the paper's rule that a body part moves only within its limited angle):
// checking a clip's local rotations against the per-axis ranges on its skeleton
// (Joint::limits, Euler angles in the limits' order), and clamping them into range.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

// What saving or importing does with a clip that leaves its joints' limits.
enum class LimitPolicy {
  kReport,  // store it as it is and report the violations (the default)
  kClamp,   // clamp the offending angles into range, store, report what was clamped
  kReject,  // store nothing: an error naming the joint, frame, axis and angle
};
const char* LimitPolicyName(LimitPolicy policy);  // "report", "clamp", "reject"
Result<LimitPolicy> ParseLimitPolicy(std::string_view text);

struct LimitViolation {
  int joint = 0;
  int frame = 0;
  int axis = 0;        // position in the limits' order (0..2)
  float angle = 0.0f;  // radians, the clip's angle on that axis
  float min = 0.0f;    // radians, the allowed range
  float max = 0.0f;
};

struct LimitReport {
  int64_t violations = 0;              // every (joint, frame, axis) outside its range
  std::vector<LimitViolation> listed;  // the first few, by frame then joint
  float worst_excess = 0.0f;           // radians beyond the range, the largest
  bool ok() const { return violations == 0; }
};

// Angles within `tolerance` radians outside the range are not violations (float round trips).
inline constexpr float kLimitTolerance = 1e-4f;

// Every violation of `clip` against `skeleton`'s limits; at most `max_listed` are listed.
LimitReport CheckJointLimits(const Skeleton& skeleton, const Clip& clip, int max_listed = 20);

// "joint 'LeftLeg' frame 12: x angle 171.3 deg outside -5..150 deg" (degrees for people).
std::string DescribeViolation(const Skeleton& skeleton, const LimitViolation& violation);

// Applies the policy: report fills *report; clamp also rewrites the offending rotations of
// *clip; reject returns kInvalidArgument describing the first violation. *report may be null.
Status ApplyLimitPolicy(LimitPolicy policy, const Skeleton& skeleton, Clip* clip,
                        LimitReport* report);

}  // namespace motionkb
