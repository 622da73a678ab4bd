#include "app/synthesize_locomotion.h"

#include <cmath>
#include <utility>

#include "app/json_views.h"
#include "base/angles.h"
#include "motion/clip_analysis.h"

namespace motionkb {

Result<SynthesisRequest> LocomotionRequest::Validate(const SettingSpelling& spell) const {
  SynthesisRequest request;
  request.types = types;
  request.tags = tags;
  if (!gait.empty()) {
    auto parsed = ParseGaitClass(gait);
    if (!parsed.ok())
      return Status::InvalidArgument(spell("gait") + ": " + parsed.status().message());
    request.gait = *parsed;
  }
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    return Status::InvalidArgument(spell("speed") + " must be a positive number of m/s");
  }
  if (!std::isfinite(turn_rate_deg)) {
    return Status::InvalidArgument(spell("turn_rate_deg") + " must be a number of deg/s");
  }
  if (!(duration >= 0.0) || !std::isfinite(duration)) {
    return Status::InvalidArgument(spell("duration") + " must be a number of seconds >= 0");
  }
  if (max_sources < 1 || max_sources > 3) {
    return Status::InvalidArgument(spell("max_sources") + " must be 1, 2 or 3");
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
                                               const SettingSpelling& spell) {
  auto validated = request.Validate(spell);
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
