#include "app/sample_clip.h"

#include <cmath>
#include <string>
#include <utility>

#include "app/clip_views.h"
#include "base/angles.h"

namespace motionkb {
namespace {

using nlohmann::json;

json Vec(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }

// Euler angles are float: degrees by one float factor, as they always were printed.
constexpr auto kDegreesPerRadian = static_cast<float>(Degrees(1.0));

}  // namespace

void ComputeWorld(const Skeleton& skeleton, PoseBuffers& pose) {
  std::vector<int> parents;
  parents.reserve(skeleton.joints.size());
  for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
  pose.world.resize(pose.rotations.size());
  LocalToWorld(parents, pose.rotations, pose.translations, pose.world);
}

json PoseJson(const PoseBuffers& pose) {
  json rotations = json::array();
  for (const glm::quat& q : pose.rotations) rotations.push_back({q.x, q.y, q.z, q.w});
  json out = {{"root_position", Vec(pose.root)}, {"rotations", std::move(rotations)}};
  if (!pose.world.empty()) {
    json positions = json::array();
    for (const JointTransform& t : pose.world) positions.push_back(Vec(t.position));
    out["world_positions"] = std::move(positions);
  }
  return out;
}

Result<EulerOrder> SampleRequest::Validate(const SettingSpelling& spell) const {
  if (!std::isfinite(time)) {
    return Status::InvalidArgument(spell("time") + " must be a finite number of seconds");
  }
  const auto order = ParseEulerOrder(euler_order);
  if (!order) {
    return Status::InvalidArgument(spell("euler_order") + " '" + euler_order +
                                   "' is not one of XYZ, XZY, YXZ, YZX, ZXY, ZYX");
  }
  return *order;
}

Result<SampleOutcome> SampleStoredClip(Library& library, const SampleRequest& request,
                                       const SettingSpelling& spell) {
  auto order = request.Validate(spell);
  if (!order.ok()) return order.status();
  auto stored = LoadStoredClip(library, request.clip);
  if (!stored.ok()) return stored.status();
  SampleOutcome out;
  out.stored = std::move(stored).value();
  out.time = request.time;
  out.wrap = request.wrap;
  out.order = *order;
  const Skeleton& skeleton = out.stored.skeleton;
  out.pose = PoseBuffers(static_cast<size_t>(skeleton.joint_count()));
  MOTIONKB_RETURN_IF_ERROR(
      SamplePose(out.stored.clip, skeleton, request.time, request.wrap, out.pose.Span()));
  ComputeWorld(skeleton, out.pose);
  return out;
}

json SampleJson(const SampleOutcome& o) {
  const Clip& clip = o.stored.clip;
  json rows = json::array();
  for (size_t j = 0; j < o.pose.rotations.size(); ++j) {
    const glm::quat& q = o.pose.rotations[j];
    rows.push_back({{"name", o.stored.skeleton.joints[j].name},
                    {"rotation", {q.x, q.y, q.z, q.w}},
                    {"euler_deg", Vec(EulerFromQuat(o.order, q) * kDegreesPerRadian)},
                    {"world_position", Vec(o.pose.world[j].position)}});
  }
  return {{"clip", clip.name},
          {"time", o.time},
          {"wrap", o.wrap == TimeWrap::kLoop ? "loop" : "clamp"},
          {"fps", clip.fps},
          {"frame_count", clip.frame_count()},
          {"frame", o.time * clip.fps},
          {"root_position", Vec(o.pose.root)},
          {"euler_order", EulerOrderName(o.order)},
          {"joints", std::move(rows)}};
}

Status SampleTimesRequest::Validate(const SettingSpelling& spell) const {
  if (times.empty()) return Status::InvalidArgument(spell("times") + " holds no time");
  for (size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) {
      return Status::InvalidArgument(spell("times[" + std::to_string(i) + "]") +
                                     " must be a finite number of seconds");
    }
  }
  return Status::Ok();
}

Result<SampledTimes> SampleTimes(StoredClip stored, const SampleTimesRequest& request,
                                 const SettingSpelling& spell) {
  MOTIONKB_RETURN_IF_ERROR(request.Validate(spell));
  SampledTimes out;
  out.stored = std::move(stored);
  out.times = request.times;
  const Skeleton& skeleton = out.stored.skeleton;
  out.poses.reserve(request.times.size());
  for (const double t : request.times) {
    PoseBuffers& pose = out.poses.emplace_back(skeleton.joints.size());
    MOTIONKB_RETURN_IF_ERROR(SamplePose(out.stored.clip, skeleton, t, request.wrap, pose.Span()));
    if (request.world) ComputeWorld(skeleton, pose);
  }
  return out;
}

json SampledTimesJson(const SampledTimes& s) {
  json poses = json::array();
  for (size_t i = 0; i < s.poses.size(); ++i) {
    json entry = PoseJson(s.poses[i]);
    entry["time"] = s.times[i];
    poses.push_back(std::move(entry));
  }
  return {{"clip_id", s.stored.info.id},
          {"clip", s.stored.info.name},
          {"duration_seconds", s.stored.info.duration_seconds()},
          {"joints", JointNamesJson(s.stored.skeleton)},
          {"poses", std::move(poses)}};
}

}  // namespace motionkb
