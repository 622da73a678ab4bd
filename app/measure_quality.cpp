#include "app/measure_quality.h"

#include <utility>

#include "base/angles.h"
#include "motion/joint_limits.h"

namespace motionkb {

using nlohmann::json;

json MotionQualityJson(const Skeleton& skeleton, const MotionQuality& q) {
  const ContinuityReport& c = q.continuity;
  json skate = nullptr;
  if (q.has_feet) {
    skate = {{"contacts", q.skate.contacts},
             {"mean_cm", q.skate.mean_cm},
             {"max_cm", q.skate.max_cm},
             {"p95_cm", q.skate.p95_cm}};
  }
  json limits = {{"violations", c.limits.violations},
                 {"worst_excess_deg", Degrees(c.limits.worst_excess)}};
  if (!c.limits.listed.empty()) {
    limits["first"] = DescribeViolation(skeleton, c.limits.listed.front());
  }
  return {{"skate", std::move(skate)},
          {"note", q.note},
          {"continuity",
           {{"finite", c.finite},
            {"first_non_finite_frame", c.first_non_finite},
            {"max_rotation_step_deg", Degrees(c.max_step_rad)},
            {"max_rotation_step_joint",
             c.max_step_joint >= 0 ? json(skeleton.joints[c.max_step_joint].name) : json(nullptr)},
            {"max_rotation_step_frame", c.max_step_frame},
            {"sign_flips", c.sign_flips},
            {"max_root_step_m", c.max_root_step_m},
            {"max_root_step_joint", skeleton.joints[c.root_step_joint].name}}},
          {"joint_limits", std::move(limits)}};
}

Result<std::vector<ClipQuality>> MeasureQuality(Library& library, const QualityRequest& request) {
  std::vector<ClipQuality> measured;
  for (const std::string& name : request.clips) {
    auto stored = LoadStoredClip(library, name);
    if (!stored.ok()) return stored.status();
    auto quality = MeasureMotionQuality(stored->skeleton, stored->clip);
    if (!quality.ok()) return quality.status();
    measured.push_back({std::move(stored).value(), std::move(quality).value()});
  }
  return measured;
}

json QualityJson(const std::vector<ClipQuality>& measured) {
  json rows = json::array();
  for (const ClipQuality& m : measured) {
    json row = MotionQualityJson(m.stored.skeleton, m.quality);
    row["clip"] = m.stored.clip.name;
    row["frames"] = m.stored.clip.frame_count();
    rows.push_back(std::move(row));
  }
  return {{"clips", std::move(rows)}};
}

}  // namespace motionkb
