#include "app/manage_skeletons.h"

#include <charconv>
#include <numbers>
#include <string_view>
#include <vector>

#include "app/clip_views.h"
#include "motion/euler.h"

namespace motionkb {

using nlohmann::json;

Result<int64_t> FindSkeleton(Library& library, const std::string& target) {
  std::string_view digits = target;
  if (!digits.empty() && digits.front() == '#') digits.remove_prefix(1);
  int64_t id = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  if (ec == std::errc() && end == digits.data() + digits.size()) {
    for (const SkeletonInfo& s : *skeletons) {
      if (s.id == id) return id;
    }
    return Status::NotFound("skeleton #" + std::to_string(id) + " does not exist");
  }
  std::vector<int64_t> named;
  for (const SkeletonInfo& s : *skeletons) {
    if (s.name == target) named.push_back(s.id);
  }
  if (named.size() == 1) return named.front();
  if (named.size() > 1) {
    return Status::InvalidArgument("several skeletons are named '" + target +
                                   "'; name one by #id (motionkb show CLIP gives it)");
  }
  auto clip = library.FindClip(target);
  if (clip.ok()) return clip->skeleton_id;
  return Status::NotFound("no skeleton or clip is named '" + target + "'");
}

json SkeletonListJson(const std::vector<SkeletonInfo>& skeletons) {
  json out = json::array();
  for (const SkeletonInfo& info : skeletons) out.push_back(SkeletonSummaryJson(info));
  return out;
}

Result<SkeletonRecord> GetSkeletonRecord(Library& library, int64_t id) {
  auto skeleton = library.GetSkeleton(id);
  if (!skeleton.ok()) return skeleton.status();
  auto list = library.ListSkeletons();
  if (!list.ok()) return list.status();
  SkeletonRecord out{std::move(skeleton).value(), 0};
  for (const SkeletonInfo& info : *list) {
    if (info.id == id) out.clip_count = info.clip_count;
  }
  return out;
}

Result<SkeletonRenamed> RenameSkeleton(Library& library, int64_t id, const std::string& name) {
  auto before = library.GetSkeleton(id);
  if (!before.ok() && before.status().code() == StatusCode::kNotFound) {
    return Status::NotFound("skeleton #" + std::to_string(id) +
                            " does not exist");  // as renames say
  }
  if (!before.ok()) return before.status();
  MOTIONKB_RETURN_IF_ERROR(library.RenameSkeleton(id, name));
  auto after = GetSkeletonRecord(library, id);
  if (!after.ok()) return after.status();
  return SkeletonRenamed{before->name, std::move(after).value()};
}

json SkeletonRenamedJson(const SkeletonRenamed& renamed) {
  return {{"id", renamed.after.skeleton.id},
          {"name", renamed.after.skeleton.name},
          {"previous_name", renamed.previous_name}};
}

Result<SkeletonRecord> SetJointLimits(Library& library, int64_t id,
                                      const JointLimitChanges& changes,
                                      std::string* unknown_joint) {
  auto skeleton = library.GetSkeleton(id);
  if (!skeleton.ok()) return skeleton.status();
  for (const auto& [name, limits] : changes) {
    if (skeleton->FindJoint(name) >= 0) continue;
    if (unknown_joint != nullptr) *unknown_joint = name;
    return Status::InvalidArgument("skeleton #" + std::to_string(id) + " has no joint '" + name +
                                   "'");
  }
  MOTIONKB_RETURN_IF_ERROR(library.SetJointLimits(id, changes));
  return GetSkeletonRecord(library, id);
}

Result<JointLimits> WithAxisRange(const std::optional<JointLimits>& current, int axis, float min,
                                  float max, std::optional<EulerOrder> order) {
  if (axis < 0 || axis > 2) {
    return Status::InvalidArgument("axis " + std::to_string(axis) + " is not 0, 1 or 2");
  }
  if (current && order && current->order != *order) {
    return Status::FailedPrecondition("has limits in order " +
                                      std::string(EulerOrderName(current->order)) + ", not " +
                                      std::string(EulerOrderName(*order)));
  }
  const auto pi = static_cast<float>(std::numbers::pi);
  JointLimits out = current.value_or(
      JointLimits{order.value_or(EulerOrder::kZXY), glm::vec3(-pi), glm::vec3(pi)});
  for (int slot = 0; slot < 3; ++slot) {
    if (EulerAxis(out.order, slot) != axis) continue;
    out.min[slot] = min;
    out.max[slot] = max;
  }
  return out;
}

json JointLimitsJson(const Skeleton& skeleton) {
  json joints = json::array();
  for (const Joint& joint : skeleton.joints) {
    joints.push_back({{"name", joint.name}, {"limits", LimitsJson(joint.limits)}});
  }
  return {{"skeleton", {{"id", skeleton.id}, {"name", skeleton.name}}},
          {"joints", std::move(joints)}};
}

}  // namespace motionkb
