#include "api/service/clip_limits.h"

#include <optional>
#include <string>
#include <utility>

#include "app/json_views.h"
#include "base/angles.h"
#include "motion/euler.h"
#include "motion/keyframe_clip.h"

namespace motionkb {

using nlohmann::json;

Problem LimitProblem(const Status& status, const Skeleton& skeleton, const LimitReport& report) {
  Problem p = MakeProblem(422, status.message() + "; nothing was stored");
  if (report.listed.empty()) return p;
  const LimitViolation& v = report.listed.front();
  if (v.joint >= 0 && v.joint < skeleton.joint_count()) {
    const Joint& joint = skeleton.joints[v.joint];
    p.extra["joint"] = joint.name;
    if (joint.limits && v.axis >= 0 && v.axis < 3) {
      p.extra["axis"] = std::string(1, "xyz"[EulerAxis(joint.limits->order, v.axis)]);
    }
  }
  p.extra["frame"] = v.frame;
  p.extra["angle_deg"] = Degrees(v.angle);
  p.extra["min_deg"] = Degrees(v.min);
  p.extra["max_deg"] = Degrees(v.max);
  p.extra["limit_violations"] = report.violations;
  return p;
}

Problem ApplyClipLimits(LimitPolicy policy, const Skeleton& stored, ParsedMotion& motion,
                        json& out) {
  std::optional<Clip> baked;
  if (motion.keys) {
    auto frames = BakeKeyframeClip(*motion.keys, stored);
    if (!frames.ok()) return FromStatus(frames.status());
    baked = std::move(frames).value();
    baked->description = motion.keys->description;
    baked->source_file = motion.keys->source_file;
    baked->content_hash = motion.keys->content_hash;
  }
  const bool had_keys = motion.keys.has_value();
  Clip& clip = baked ? *baked : motion.clip;
  FileReport file;  // the import's report fields, so that the answer reads as the CLI's
  file.path = motion.file_name;
  LimitReport limits;
  Status applied = ApplyLimitsToClip(policy, stored, clip, motion.keys, file, &limits);
  if (!applied.ok()) return LimitProblem(applied, stored, limits);
  // Clamped keys that no longer bake: the clamped frames are stored without keys.
  if (had_keys && !motion.keys) motion.clip = std::move(*baked);
  if (std::string summary = LimitSummary(file, policy); !summary.empty()) {
    file.notes.insert(file.notes.begin(), std::move(summary));
  }
  out = {{"policy", LimitPolicyName(policy)},
         {"limit_violations", file.limit_violations},
         {"first_violation", file.first_violation},
         {"clamped", file.clamped},
         {"notes", file.notes}};
  return {};
}

}  // namespace motionkb
