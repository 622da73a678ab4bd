#include "app/clip_views.h"

#include <string>

#include "app/json_numbers.h"
#include "app/json_views.h"
#include "motion/euler.h"

namespace motionkb {

using json_numbers::DegreesJson;
using json_numbers::Number;
using nlohmann::json;

namespace {

const char* FootName(Side side) { return side == Side::kLeft ? "left" : "right"; }

std::string JointName(const Skeleton& skeleton, int joint) {
  return joint >= 0 ? skeleton.joints[joint].name : "";
}

json Vec3Json(const glm::vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

json FactsJson(const MotionFacts& f) {
  return {{"speed", Number(f.speed)},
          {"stride", Number(f.stride)},
          {"cadence", Number(f.cadence)},
          {"turn_rate_deg", DegreesJson(f.turn_rate)},
          {"travel_heading_deg", DegreesJson(f.travel_heading)},
          {"travel_direction_deg", DegreesJson(f.travel_direction)},
          {"vertical_range", Number(f.vertical_range)}};
}

json AnalysisJson(const ClipAnalysis& a) {
  json spans = json::array();
  for (const FootContact& c : a.contacts) {
    spans.push_back({{"foot", FootName(c.foot)},
                     {"first_frame", c.first},
                     {"last_frame", c.last},
                     {"step", c.step}});
  }
  json segments = json::array();
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    const GaitCycle& c = a.cycles[i];
    segments.push_back({{"index", i},
                        {"foot", FootName(c.foot)},
                        {"first_frame", c.first},
                        {"last_frame", c.last},
                        {"gait", GaitClassName(c.gait)},
                        {"gait_class", GaitClassName(c.gait)},
                        {"facts", FactsJson(c.facts)}});
  }
  json out = {{"version", a.version},
              {"gait", GaitClassName(a.gait)},
              {"gait_class", GaitClassName(a.gait)},
              {"feet", FeetSourceName(a.feet)},
              {"note", a.note},
              {"leg_length", Number(a.leg_length)},
              {"ground_height", Number(a.ground_height)},
              {"facts", FactsJson(a.facts)},
              {"speed_min", Number(a.speed_min)},
              {"speed_max", Number(a.speed_max)},
              {"facing_start_deg", DegreesJson(a.facing_start)},
              {"facing_end_deg", DegreesJson(a.facing_end)},
              {"turn_angle_deg", DegreesJson(a.turn_angle)},
              {"step_count", a.step_count},
              {"max_flight_seconds", Number(a.max_flight_seconds)},
              {"contacts", a.contacts.size()},
              {"contact_spans", std::move(spans)},
              {"segments", std::move(segments)}};
  // The clip's facts flat as well, as `show --json` has always given them.
  const json facts = FactsJson(a.facts);
  for (auto it = facts.begin(); it != facts.end(); ++it) out[it.key()] = *it;
  return out;
}

json FeetJson(const Skeleton& skeleton, const SkeletonFeet& feet) {
  return {{"source", FeetSourceName(feet.source)},
          {"left_foot", JointName(skeleton, feet.left.foot)},
          {"left_toe", JointName(skeleton, feet.left.toe)},
          {"right_foot", JointName(skeleton, feet.right.foot)},
          {"right_toe", JointName(skeleton, feet.right.toe)},
          {"left_hip", JointName(skeleton, feet.left.hip)},
          {"right_hip", JointName(skeleton, feet.right.hip)},
          {"pelvis", JointName(skeleton, feet.pelvis)},
          {"note", feet.note}};
}

json ClipJson(const ClipInfo& info, int64_t revision) {
  json out = ClipSummaryJson(info);
  out["joint_count"] = info.joint_count;
  out["has_translations"] = info.has_translations;
  out["description"] = info.description;
  out["source_file"] = info.source_file;
  out["content_hash"] = info.content_hash;
  out["frames_bytes"] = info.frames_bytes;
  out["revision"] = revision;
  return out;
}

json LimitsJson(const std::optional<JointLimits>& limits) {
  if (!limits) return nullptr;
  json min = json::array();
  json max = json::array();
  for (int i = 0; i < 3; ++i) {
    min.push_back(static_cast<double>(limits->min[i]) * json_numbers::kDegPerRad);
    max.push_back(static_cast<double>(limits->max[i]) * json_numbers::kDegPerRad);
  }
  return {{"order", std::string(EulerOrderName(limits->order))},
          {"min_deg", std::move(min)},
          {"max_deg", std::move(max)}};
}

json SkeletonJson(const Skeleton& skeleton, int64_t clip_count) {
  json joints = json::array();
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    joints.push_back({{"index", j},
                      {"name", joint.name},
                      {"parent", joint.parent},
                      {"offset", Vec3Json(joint.offset)},
                      {"limits", LimitsJson(joint.limits)}});
  }
  json sites = json::array();
  for (const EndSite& site : skeleton.end_sites) {
    sites.push_back({{"parent", site.parent}, {"offset", Vec3Json(site.offset)}});
  }
  return {{"id", skeleton.id},
          {"name", skeleton.name},
          {"joint_count", skeleton.joint_count()},
          {"unit_scale", skeleton.unit_scale},
          {"clip_count", clip_count},
          {"joints", std::move(joints)},
          {"end_sites", std::move(sites)}};
}

json SkeletonSummaryJson(const SkeletonInfo& info) {
  return {{"id", info.id},
          {"name", info.name},
          {"joint_count", info.joint_count},
          {"unit_scale", info.unit_scale},
          {"clip_count", info.clip_count},
          {"joints", info.joint_count},
          {"clips", info.clip_count}};
}

json JointNamesJson(const Skeleton& skeleton) {
  json names = json::array();
  for (const Joint& joint : skeleton.joints) names.push_back(joint.name);
  return names;
}

json ClipDetailJson(const ClipDetail& detail) {
  json out = ClipJson(detail.info, detail.revision);
  out["frames"] = detail.info.frame_count;
  out["seconds"] = detail.info.duration_seconds();
  out["skeleton"] = SkeletonJson(detail.skeleton, detail.skeleton_clip_count);
  out["feet"] = detail.feet ? FeetJson(detail.skeleton, *detail.feet) : json(detail.feet_error);
  out["analysis"] = detail.analysis ? AnalysisJson(*detail.analysis) : json(nullptr);
  return out;
}

}  // namespace motionkb
