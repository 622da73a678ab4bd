#include "api/service/service_views.h"

#include <cmath>
#include <string>
#include <utility>

#include "api/service/server_internal.h"
#include "app/json_views.h"
#include "base/angles.h"
#include "motion/euler.h"

namespace motionkb {

using nlohmann::json;

json ClipJson(const ClipInfo& info, int64_t revision) {
  json out = ClipSummaryJson(info);
  const std::string base = "/v1/clips/" + std::to_string(info.id);
  out["joint_count"] = info.joint_count;
  out["has_translations"] = info.has_translations;
  out["description"] = info.description;
  out["source_file"] = info.source_file;
  out["content_hash"] = info.content_hash;
  out["frames_bytes"] = info.frames_bytes;
  out["revision"] = revision;
  out["etag"] = ClipETag(info.id, revision);
  out["links"] = {{"self", base},
                  {"frames", base + "/frames"},
                  {"revisions", base + "/revisions"},
                  {"export", base + "/export"},
                  {"skeleton", "/v1/skeletons/" + std::to_string(info.skeleton_id)}};
  return out;
}

json SkeletonJson(const Skeleton& skeleton, int64_t clip_count) {
  json joints = json::array();
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    json limits = nullptr;
    if (joint.limits) {
      limits = {{"order", std::string(EulerOrderName(joint.limits->order))},
                {"min_deg",
                 {Degrees(joint.limits->min[0]), Degrees(joint.limits->min[1]),
                  Degrees(joint.limits->min[2])}},
                {"max_deg",
                 {Degrees(joint.limits->max[0]), Degrees(joint.limits->max[1]),
                  Degrees(joint.limits->max[2])}}};
    }
    joints.push_back({{"index", j},
                      {"name", joint.name},
                      {"parent", joint.parent},
                      {"offset", {joint.offset.x, joint.offset.y, joint.offset.z}},
                      {"limits", std::move(limits)}});
  }
  json sites = json::array();
  for (const EndSite& site : skeleton.end_sites) {
    sites.push_back(
        {{"parent", site.parent}, {"offset", {site.offset.x, site.offset.y, site.offset.z}}});
  }
  return {{"id", skeleton.id},
          {"name", skeleton.name},
          {"joint_count", skeleton.joint_count()},
          {"unit_scale", skeleton.unit_scale},
          {"clip_count", clip_count},
          {"joints", std::move(joints)},
          {"end_sites", std::move(sites)}};
}

json FactValue(float value, bool angle) {
  if (std::isnan(value)) return nullptr;
  return angle ? Degrees(value) : static_cast<double>(value);
}

// Facts with angles in degrees (*_deg), unmeasured ones null.
json FactsJson(const MotionFacts& f) {
  return {{"speed", FactValue(f.speed)},
          {"stride", FactValue(f.stride)},
          {"cadence", FactValue(f.cadence)},
          {"turn_rate_deg", FactValue(f.turn_rate, true)},
          {"travel_heading_deg", FactValue(f.travel_heading, true)},
          {"travel_direction_deg", FactValue(f.travel_direction, true)},
          {"vertical_range", FactValue(f.vertical_range)}};
}

json AnalysisJson(const ClipAnalysis& a) {
  json segments = json::array();
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    const GaitCycle& c = a.cycles[i];
    segments.push_back({{"index", i},
                        {"foot", c.foot == Side::kLeft ? "left" : "right"},
                        {"first_frame", c.first},
                        {"last_frame", c.last},
                        {"gait", GaitClassName(c.gait)},
                        {"facts", FactsJson(c.facts)}});
  }
  return {{"version", a.version},
          {"gait", GaitClassName(a.gait)},
          {"feet", FeetSourceName(a.feet)},
          {"note", a.note},
          {"leg_length", FactValue(a.leg_length)},
          {"facts", FactsJson(a.facts)},
          {"speed_min", FactValue(a.speed_min)},
          {"speed_max", FactValue(a.speed_max)},
          {"facing_start_deg", FactValue(a.facing_start, true)},
          {"facing_end_deg", FactValue(a.facing_end, true)},
          {"turn_angle_deg", FactValue(a.turn_angle, true)},
          {"step_count", a.step_count},
          {"contacts", a.contacts.size()},
          {"segments", std::move(segments)}};
}

// A pose as JSON: root_position, rotations [J][4] ([x, y, z, w]) and, with `world`, each
// joint's world position [J][3] (translations[0] must hold the root position).
json PoseJson(const Skeleton& skeleton, PoseBuffers& pose, bool world) {
  json rotations = json::array();
  for (const glm::quat& q : pose.rotations) rotations.push_back({q.x, q.y, q.z, q.w});
  json out = {{"root_position", {pose.root.x, pose.root.y, pose.root.z}},
              {"rotations", std::move(rotations)}};
  if (world) {
    std::vector<int> parents;
    parents.reserve(skeleton.joints.size());
    for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
    LocalToWorld(parents, pose.rotations, pose.translations, pose.world);
    json positions = json::array();
    for (const JointTransform& t : pose.world) {
      positions.push_back({t.position.x, t.position.y, t.position.z});
    }
    out["world_positions"] = std::move(positions);
  }
  return out;
}

json JointNamesJson(const Skeleton& skeleton) {
  json names = json::array();
  for (const Joint& joint : skeleton.joints) names.push_back(joint.name);
  return names;
}

}  // namespace motionkb
