#pragma once
// The stored skeletons as both shells manage them (issue 13): naming one (`motionkb skeleton`,
// `limits`, `feet` take #id, a name or a clip), reading one with the number of clips that use
// it, renaming one, and setting its joint limits. The JSON views are app/clip_views.h's
// (SkeletonJson, SkeletonSummaryJson, LimitsJson) and the two below.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "base/status.h"
#include "db/library.h"
#include "motion/euler.h"
#include "motion/skeleton.h"

namespace motionkb {

// A skeleton named by #id, id, its name (when one record has it) or the name of a clip that
// uses it; kNotFound or kInvalidArgument (several records of that name) naming the target.
Result<int64_t> FindSkeleton(Library& library, const std::string& target);

// The stored skeletons as lists show them (`skeleton ls --json`, GET /v1/skeletons' "skeletons"):
// an array of SkeletonSummaryJson (app/clip_views.h).
nlohmann::json SkeletonListJson(const std::vector<SkeletonInfo>& skeletons);

// A stored skeleton and how many clips use it (SkeletonJson's clip_count).
struct SkeletonRecord {
  Skeleton skeleton;
  int64_t clip_count = 0;
};

// Skeleton `id` with its clip count; kNotFound (Library::GetSkeleton's) when there is none.
Result<SkeletonRecord> GetSkeletonRecord(Library& library, int64_t id);

// What a rename did.
struct SkeletonRenamed {
  std::string previous_name;
  SkeletonRecord after;
};

// Renames skeleton `id` (Library::RenameSkeleton: the name rule, kInvalidArgument; a name
// another record has, kAlreadyExists; kNotFound "skeleton #12 does not exist").
Result<SkeletonRenamed> RenameSkeleton(Library& library, int64_t id, const std::string& name);

// `skeleton rename --json`: id, name, previous_name. (The service answers with the renamed
// resource, SkeletonJson: a PATCH returns what it changed.)
nlohmann::json SkeletonRenamedJson(const SkeletonRenamed& renamed);

// A joint's new limits by name; nullopt frees the joint.
using JointLimitChanges = std::map<std::string, std::optional<JointLimits>>;

// Sets (or frees) the limits of the joints in `changes` on skeleton `id` (other joints keep
// theirs) and returns the skeleton after. A joint the skeleton lacks is kInvalidArgument
// "skeleton #3 has no joint 'Tail'" and changes nothing; `unknown_joint`, when given, receives
// its name (the service names the field by it). min above max is kInvalidArgument too.
Result<SkeletonRecord> SetJointLimits(Library& library, int64_t id,
                                      const JointLimitChanges& changes,
                                      std::string* unknown_joint = nullptr);

// A joint's limits after giving axis `axis` (0 x, 1 y, 2 z) the range min..max (radians):
// `current`'s other axes are kept; a joint without limits starts free (-180..180 degrees) in
// `order` (ZXY when not given). kInvalidArgument when `current` has another order than `order`.
Result<JointLimits> WithAxisRange(const std::optional<JointLimits>& current, int axis, float min,
                                  float max, std::optional<EulerOrder> order);

// `limits --json`: skeleton {id, name}, joints [{name, limits (LimitsJson)}].
nlohmann::json JointLimitsJson(const Skeleton& skeleton);

}  // namespace motionkb
