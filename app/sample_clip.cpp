#include "app/sample_clip.h"

#include <cmath>
#include <utility>

#include "base/angles.h"

namespace motionkb {
namespace {

using nlohmann::json;

json Vec(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }

// Euler angles are float: degrees by one float factor, as they always were printed.
constexpr auto kDegreesPerRadian = static_cast<float>(Degrees(1.0));

}  // namespace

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
  const auto joints = static_cast<size_t>(skeleton.joint_count());
  out.rotations.resize(joints);
  out.translations.resize(joints);
  MOTIONKB_RETURN_IF_ERROR(SamplePose(out.stored.clip, skeleton, request.time, request.wrap,
                                      {&out.root, out.rotations, out.translations}));
  std::vector<int> parents;
  for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
  out.world.resize(joints);
  LocalToWorld(parents, out.rotations, out.translations, out.world);
  return out;
}

json SampleJson(const SampleOutcome& o) {
  const Clip& clip = o.stored.clip;
  json rows = json::array();
  for (size_t j = 0; j < o.rotations.size(); ++j) {
    const glm::quat& q = o.rotations[j];
    rows.push_back({{"name", o.stored.skeleton.joints[j].name},
                    {"rotation", {q.x, q.y, q.z, q.w}},
                    {"euler_deg", Vec(EulerFromQuat(o.order, q) * kDegreesPerRadian)},
                    {"world_position", Vec(o.world[j].position)}});
  }
  return {{"clip", clip.name},
          {"time", o.time},
          {"wrap", o.wrap == TimeWrap::kLoop ? "loop" : "clamp"},
          {"fps", clip.fps},
          {"frame_count", clip.frame_count()},
          {"frame", o.time * clip.fps},
          {"root_position", Vec(o.root)},
          {"euler_order", EulerOrderName(o.order)},
          {"joints", std::move(rows)}};
}

}  // namespace motionkb
