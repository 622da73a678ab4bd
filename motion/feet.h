#pragma once
// Which joints are a skeleton's feet, toes, hips and pelvis: what gait analysis follows.
// Found from joint names (docs/analysis.md lists the conventions), or from a per-skeleton
// override stored in the library (`motionkb feet`). A skeleton without recognisable feet is
// not an error: its clips get no gait facts and the analysis says why.

#include <string>
#include <string_view>

#include "base/status.h"
#include "motion/skeleton.h"

namespace motionkb {

enum class Side { kLeft, kRight };

// The joints of one leg, as joint indices (-1: none).
struct LegJoints {
  int foot = -1;  // the ankle joint
  int toe = -1;   // a toe (ball) joint below the foot; -1 when the skeleton has none
  int hip = -1;   // the upper leg's root: the foot's grandparent, below the pelvis
};

enum class FeetSource { kNone, kNames, kOverride };
const char* FeetSourceName(FeetSource source);  // "none", "names", "override"

struct SkeletonFeet {
  LegJoints left, right;
  int pelvis = -1;  // lowest common ancestor of both feet; its floor-plane path is the root's
  FeetSource source = FeetSource::kNone;
  std::string note;  // when !found(): why not, for people ("no joint named like a left foot")

  bool found() const { return left.foot >= 0 && right.foot >= 0 && pelvis >= 0; }
};

// Joint names chosen by a person for one skeleton; toes may be empty (no toe joint).
struct FeetOverride {
  std::string left_foot, left_toe, right_foot, right_toe;
};

// True, with *side set, when a joint name denotes a side ("Foot_L", "LeftFoot", "l_ankle",
// "mixamorig:RightToeBase", "Bip01 R Foot"); false when it names none or both.
bool NameSide(std::string_view name, Side* side);
// True when the name denotes a foot/ankle joint (and not a toe).
bool NameIsFoot(std::string_view name);
// True when the name denotes a toe or ball joint.
bool NameIsToe(std::string_view name);

// Feet from joint names. Never fails; !found() with a note when nothing fits.
SkeletonFeet DetectFeet(const Skeleton& skeleton);

// Feet from an override. kInvalidArgument naming the joint when a name is not a joint of the
// skeleton, a toe is not below its foot, or both feet are one joint or on one chain.
Result<SkeletonFeet> FeetFromOverride(const Skeleton& skeleton, const FeetOverride& names);

// The override's names when given, else detection.
Result<SkeletonFeet> ResolveFeet(const Skeleton& skeleton, const FeetOverride* override_names);

}  // namespace motionkb
