#pragma once
// Motion quality measures: foot skate during contacts, continuity (no NaN, no jumps or
// quaternion flips between frames) and joint limits. docs/blending.md defines each.

#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/joint_limits.h"
#include "motion/skeleton.h"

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
                                 // of the motion carrier (motion/motion_carrier.h)
  int root_step_joint = 0;       // that joint: 0, or e.g. `Hips` below a static `joint_Root`
  LimitReport limits;            // motion/joint_limits.h, against the skeleton's limits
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

// What a viewer judges of a moving body, measured from world positions (docs/locomotion.md,
// "What a viewer sees"). Facing is the hips' heading (forward = (left hip - right hip)
// x up, as the analysis has it); travel is the pelvis's floor-plane direction over a window
// of kTravelWindowSeconds centred on the frame (clamped to the clip), so that the side-to-side
// sway of a step does not count. Frames whose pelvis moves slower than the analysis's
// min_travel_speed have no travel direction and are not counted.
inline constexpr double kTravelWindowSeconds = 1.0;

struct FacingTravelReport {
  int frames = 0;                    // frames with a travel direction
  double median_rad = 0.0;           // median over those frames of |facing - travel|, 0..pi
  double p95_rad = 0.0;              // nearest-rank 95th percentile
  double max_rad = 0.0;              // largest
  int max_frame = -1;                // where, -1 when no frame counts
  double max_facing_step_rad = 0.0;  // largest change of facing between consecutive frames
  int max_facing_step_frame = -1;    // the later frame of the pair
};

// Over frames first..last (the whole clip by default; the travel window may reach outside
// them). kInvalidArgument when the feet are not found (facing needs the hips) or the clip does
// not fit the skeleton.
Result<FacingTravelReport> MeasureFacingTravel(const Skeleton& skeleton, const Clip& clip,
                                               const SkeletonFeet& feet, int first = 0,
                                               int last = -1);

// Per joint, the largest shortest-arc angle between its local rotations in consecutive frames
// of first..last (radians; zeros with fewer than two frames).
std::vector<double> MaxJointSteps(const Clip& clip, int first = 0, int last = -1);

// A body's viewer measures, for comparing a job's result with its sources.
struct BodyMotion {
  double fps = 0.0;
  FacingTravelReport facing;
  std::vector<double> joint_steps;  // MaxJointSteps, [joint]
};

Result<BodyMotion> MeasureBodyMotion(const Skeleton& skeleton, const Clip& clip,
                                     const SkeletonFeet& feet, int first = 0, int last = -1);

// Margins past the sources before a result is called worse (the bar: a viewer notices
// a body facing 10 degrees further off its path, or a joint turning 5 degrees more in a frame).
inline constexpr double kFacingMarginRad = std::numbers::pi / 18.0;  // 10 degrees
inline constexpr double kStepMarginRad = std::numbers::pi / 36.0;    // 5 degrees

// A result against its sources: the sources' facing median is their weighted mean, their
// steps the largest over the sources, each scaled to the result's frame rate (a step per frame
// at 60 fps is half the one at 30). Joints are compared by index: the sources share the
// result's joint structure.
struct AgainstSources {
  BodyMotion result;
  double sources_facing_median_rad = 0.0;
  double sources_facing_max_rad = 0.0;  // the largest over the sources
  double sources_facing_step_rad = 0.0;
  std::vector<double> sources_joint_steps;  // [joint]
  int worst_joint = -1;  // the joint whose step exceeds its sources' the most (or is closest)
  double worst_joint_excess_rad = 0.0;  // its step minus the sources', may be negative
  int joints_over = 0;  // joints stepping more than their sources' largest + kStepMarginRad
  // For people, one line each: the body facing further from its path than the sources by
  // more than kFacingMarginRad (its median against theirs, or its p95 against their largest:
  // a snap of a few frames per cycle leaves the median alone), its facing or any joint
  // stepping more in a frame than the sources' largest plus kStepMarginRad. Empty when the
  // result is as good as its sources.
  std::vector<std::string> warnings;
  bool worse() const { return !warnings.empty(); }
};

// kInvalidArgument when sources is empty, weights do not match it, or a source's joint count
// differs from the result's.
Result<AgainstSources> CompareToSources(const Skeleton& skeleton, const BodyMotion& result,
                                        std::span<const BodyMotion> sources,
                                        std::span<const double> weights);

}  // namespace motionkb
