#include "app/synthesize_locomotion.h"

#include <cmath>
#include <string>
#include <utility>

#include "app/json_views.h"
#include "base/angles.h"
#include "motion/clip_analysis.h"
#include "motion/group_path.h"

namespace motionkb {

namespace {

// kInvalidArgument "<spelled setting><message>", naming it in `bad`.
Status Bad(const SettingSpelling& spell, const std::string& setting, const std::string& message,
           std::string* bad) {
  if (bad != nullptr) *bad = setting;
  return Status::InvalidArgument(spell(setting) + message);
}

}  // namespace

Result<SynthesisRequest> LocomotionRequest::Validate(const SettingSpelling& spell,
                                                     std::string* bad) const {
  SynthesisRequest request;
  for (size_t i = 0; i < types.size(); ++i) {
    auto normalized = NormalizeGroupPath(types[i]);
    if (!normalized.ok()) {
      return Bad(spell, "types[" + std::to_string(i) + "]", ": " + normalized.status().message(),
                 bad);
    }
    request.types.push_back(std::move(normalized).value());
  }
  request.tags = tags;
  if (!gait.empty()) {
    auto parsed = ParseGaitClass(gait);
    if (!parsed.ok()) return Bad(spell, "gait", ": " + parsed.status().message(), bad);
    request.gait = *parsed;
  }
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    return Bad(spell, "speed", " must be a positive number of m/s", bad);
  }
  if (!std::isfinite(turn_rate_deg)) {
    return Bad(spell, "turn_rate_deg", " must be a number of deg/s", bad);
  }
  if (!(duration >= 0.0) || !std::isfinite(duration)) {
    return Bad(spell, "duration", " must be a number of seconds >= 0", bad);
  }
  if (max_sources < 1 || max_sources > 3) {
    return Bad(spell, "max_sources", " must be 1, 2 or 3", bad);
  }
  request.speed = speed;
  request.turn_rate = Radians(turn_rate_deg);
  request.duration = duration;
  request.max_sources = max_sources;
  request.correct = correct;
  request.limits = limits;
  return request;
}

Result<LocomotionOutcome> SynthesizeLocomotion(Library& library, const ClipIndex& index,
                                               const LocomotionRequest& request,
                                               const SettingSpelling& spell, std::string* bad) {
  auto validated = request.Validate(spell, bad);
  if (!validated.ok()) return validated.status();
  auto result = Synthesize(library, index, *validated);
  if (!result.ok()) return result.status();
  LocomotionOutcome out{std::move(validated).value(), std::move(result).value()};
  Clip& clip = out.result.clip;
  clip.name = request.name;
  clip.tags["synthesized"] = "speed";
  clip.description =
      "synthesized: " + DescribeRequest(out.request, out.result.sources.front().gait) + " at " +
      std::to_string(out.request.speed) + " m/s";
  return out;
}

nlohmann::json LocomotionJson(const LocomotionOutcome& outcome) {
  return SynthesisJson(outcome.request, outcome.result);
}

}  // namespace motionkb
