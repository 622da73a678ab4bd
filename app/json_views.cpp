#include "app/json_views.h"

#include <cmath>

#include "app/json_numbers.h"

namespace motionkb {

using nlohmann::json;

using json_numbers::DegreesJson;
using json_numbers::Number;

json TagsJson(const std::map<std::string, std::string>& tags) {
  json out = json::object();
  for (const auto& [key, value] : tags) out[key] = value;
  return out;
}

json GroupJson(const GroupNode& node) {
  json children = json::array();
  for (const GroupNode& child : node.children) children.push_back(GroupJson(child));
  return {{"path", node.path},
          {"name", node.name},
          {"description", node.description},
          {"clips", node.clips},
          {"own_clips", node.own_clips},
          {"frames", node.frames},
          {"seconds", node.seconds},
          {"children", std::move(children)}};
}

json ClipSummaryJson(const ClipInfo& info) {
  return {{"id", info.id},
          {"name", info.name},
          {"group", info.group},
          {"skeleton_id", info.skeleton_id},
          {"frame_count", info.frame_count},
          {"fps", info.fps},
          {"duration_seconds", info.duration_seconds()},
          {"tags", TagsJson(info.tags)}};
}

json FactsJson(const std::array<float, kFactCount>& facts) {
  const auto at = [&](Fact fact) { return facts[static_cast<int>(fact)]; };
  return {{"speed", Number(at(Fact::kSpeed))},
          {"stride", Number(at(Fact::kStride))},
          {"cadence", Number(at(Fact::kCadence))},
          {"turn_rate_deg", DegreesJson(at(Fact::kTurnRate))},
          {"travel_heading_deg", DegreesJson(at(Fact::kTravelHeading))},
          {"travel_direction_deg", DegreesJson(at(Fact::kTravelDirection))},
          {"duration", Number(at(Fact::kDuration))}};
}

json SearchHitJson(const SearchHit& hit, int rank) {
  return {{"rank", rank},
          {"score", hit.score},
          {"kind", hit.kind == EntryKind::kClip ? "clip" : "segment"},
          {"clip", hit.clip_name},
          {"clip_id", hit.clip_id},
          {"group", hit.group},
          {"segment", hit.segment},
          {"first_frame", hit.first_frame},
          {"last_frame", hit.last_frame},
          {"gait_class", GaitClassName(hit.gait)},
          {"facts", FactsJson(hit.facts)}};
}

json SearchResultJson(const SearchResult& result) {
  json hits = json::array();
  for (size_t i = 0; i < result.hits.size(); ++i) {
    hits.push_back(SearchHitJson(result.hits[i], static_cast<int>(i + 1)));
  }
  json unknown = json::array();
  for (const UnknownType& type : result.unknown_types) {
    unknown.push_back({{"type", type.type}, {"nearest", type.nearest}});
  }
  return {{"matched", result.matched},
          {"hits", std::move(hits)},
          {"unknown_types", std::move(unknown)}};
}

std::string UnknownTypeMessage(const UnknownType& unknown) {
  std::string out = "no group is of type '" + unknown.type + "'";
  if (unknown.nearest.empty()) return out + "; the library has no groups";
  out += unknown.nearest.size() == 1 ? "; the nearest is " : "; the nearest are ";
  for (size_t i = 0; i < unknown.nearest.size(); ++i) {
    if (i > 0) out += ", ";
    out += "'" + unknown.nearest[i] + "'";
  }
  return out;
}

json SynthSourceJson(const WeightedSegment& source) {
  return {{"clip", source.clip_name},
          {"clip_id", source.clip_id},
          {"segment", source.segment},
          {"first_frame", source.first_frame},
          {"last_frame", source.last_frame},
          {"speed", source.speed},
          {"turn_rate_deg", DegreesJson(source.turn_rate)},
          {"weight", source.weight}};
}

json ViewerJson(const Skeleton& skeleton, const AgainstSources& v) {
  const FacingTravelReport& f = v.result.facing;
  const int j = v.worst_joint;
  const bool named = j >= 0 && j < skeleton.joint_count();
  return {
      {"facing_vs_travel_deg",
       {{"median", f.median_rad * json_numbers::kDegPerRad},
        {"p95", f.p95_rad * json_numbers::kDegPerRad},
        {"max", f.max_rad * json_numbers::kDegPerRad},
        {"max_frame", f.max_frame},
        {"frames", f.frames},
        {"sources_median", v.sources_facing_median_rad * json_numbers::kDegPerRad},
        {"sources_max", v.sources_facing_max_rad * json_numbers::kDegPerRad}}},
      {"facing_step_deg",
       {{"max", f.max_facing_step_rad * json_numbers::kDegPerRad},
        {"frame", f.max_facing_step_frame},
        {"sources_max", v.sources_facing_step_rad * json_numbers::kDegPerRad}}},
      {"joint_step_deg",
       {{"joint", named ? json(skeleton.joints[j].name) : json(nullptr)},
        {"max", named ? json(v.result.joint_steps[j] * json_numbers::kDegPerRad) : json(nullptr)},
        {"sources_max",
         named ? json(v.sources_joint_steps[j] * json_numbers::kDegPerRad) : json(nullptr)},
        {"joints_over", v.joints_over}}},
      {"worse_than_sources", v.worse()},
      {"warnings", v.warnings}};
}

json SynthesisJson(const SynthesisRequest& request, const SynthesisResult& r) {
  json sources = json::array();
  for (const WeightedSegment& s : r.sources) sources.push_back(SynthSourceJson(s));
  const double speed_error = (r.measured_speed - request.speed) / request.speed;
  const double turn_error = r.measured_turn_rate - request.turn_rate;
  const GaitClass gait = r.sources.empty() ? GaitClass::kUnknown : r.sources.front().gait;
  return {{"gait_class", GaitClassName(gait)},
          {"target", {{"speed", request.speed}, {"turn_rate_deg", DegreesJson(request.turn_rate)}}},
          {"coverage",
           {{"cycles", r.coverage.cycles},
            {"speed_min", r.coverage.speed_min},
            {"speed_max", r.coverage.speed_max},
            {"turn_rate_min_deg", DegreesJson(r.coverage.turn_min)},
            {"turn_rate_max_deg", DegreesJson(r.coverage.turn_max)}}},
          {"sources", std::move(sources)},
          {"measured",
           {{"speed", Number(r.measured_speed)},
            {"turn_rate_deg", DegreesJson(r.measured_turn_rate)},
            {"speed_error_pct", Number(100.0 * speed_error)},
            {"turn_rate_error_deg", DegreesJson(turn_error)}}},
          {"correction",
           {{"rounds", r.corrections},
            {"time_scale", r.time_scale},
            {"travel_scale", r.travel_scale},
            {"extra_turn_deg_per_cycle", DegreesJson(r.extra_turn)}}},
          {"cycle",
           {{"duration", r.info.cycle_duration},
            {"stride", r.info.stride},
            {"cadence", Number(120.0 / r.info.cycle_duration)}}},
          {"frames", r.clip.frame_count()},
          {"fps", r.clip.fps},
          {"foot_skate_cm",
           {{"mean", Number(r.skate.mean_cm)},
            {"max", Number(r.skate.max_cm)},
            {"contacts", r.skate.contacts},
            {"worst_source_mean", Number(r.worst_source_skate_cm)}}},
          {"viewer", ViewerJson(r.skeleton, r.viewer)}};
}

std::string LimitSummary(const FileReport& file, LimitPolicy policy) {
  if (file.limit_violations == 0) return "";
  const std::string count = std::to_string(file.limit_violations) + " joint angle" +
                            (file.limit_violations == 1 ? "" : "s");
  std::string line =
      file.path + ": " + count +
      (policy == LimitPolicy::kClamp ? " clamped into their joint limits"
                                     : " outside their joint limits (stored as they are)");
  if (!file.first_violation.empty()) line += "; first: " + file.first_violation;
  return line;
}

void AddLimitFields(const FileReport& file, json& entry) {
  if (file.limit_violations == 0) return;
  entry["limit_violations"] = file.limit_violations;
  entry["first_violation"] = file.first_violation;
  entry["clamped"] = file.clamped;
}

json ImportReportJson(const ImportReport& report, LimitPolicy policy, const ShownText& shown) {
  const auto show = [&](std::string text) { return shown ? shown(std::move(text)) : text; };
  json results = json::array();
  for (const FileReport& file : report.files) {
    json entry = {{"file", show(file.path)}, {"ok", file.ok}, {"bytes", file.bytes}};
    if (file.ok) {
      entry["clip"] = file.clip_name;
      entry["clips"] = file.clips;
      entry["group"] = file.group;
      entry["frames"] = file.frames;
      entry["unchanged"] = file.unchanged;
      entry["unit"] = file.unit;
      entry["unit_scale"] = file.unit_scale;
      entry["unit_detected"] = file.unit_detected;
      json notes = json::array();
      for (const std::string& note : file.notes) notes.push_back(show(note));
      // What the limits policy did, as the text report prints it (also as limit_violations,
      // first_violation and clamped).
      if (std::string limits = LimitSummary(file, policy); !limits.empty()) {
        notes.push_back(show(std::move(limits)));
      }
      entry["notes"] = std::move(notes);
      AddLimitFields(file, entry);
    } else {
      entry["error"] = show(file.error);
    }
    results.push_back(std::move(entry));
  }
  json out = {{"files", report.files.size()},
              {"clips", report.clips},
              {"unchanged", report.unchanged},
              {"failed", report.failed},
              {"skipped", report.skipped.size()},
              {"frames", report.frames},
              {"bytes", report.bytes},
              {"seconds", report.seconds},
              {"stopped_early", report.stopped_early},
              {"committed", report.commit_status.ok()},
              {"limits", LimitPolicyName(policy)},
              {"results", std::move(results)}};
  json skipped = json::array();
  for (const SkippedFile& file : report.skipped) {
    skipped.push_back({{"file", show(file.path)}, {"reason", file.reason}});
  }
  out["skipped_files"] = std::move(skipped);
  if (!report.commit_status.ok()) out["error"] = show(report.commit_status.message());
  return out;
}

}  // namespace motionkb
