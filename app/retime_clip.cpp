#include "app/retime_clip.h"

#include <cmath>
#include <utility>

#include "app/measure_quality.h"
#include "query/retime.h"

namespace motionkb {

Status RetimeRequest::Validate(const SettingSpelling& spell) const {
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    return Status::InvalidArgument(spell("duration") + " must be a positive number of seconds");
  }
  return Status::Ok();
}

Result<RetimeOutcome> RetimeStoredClip(Library& library, const RetimeRequest& request,
                                       const SettingSpelling& spell) {
  MOTIONKB_RETURN_IF_ERROR(request.Validate(spell));
  auto source = LoadStoredClip(library, request.clip);
  if (!source.ok()) return source.status();
  auto clip = RetimeClip(source->clip, source->skeleton, request.duration);
  if (!clip.ok()) {
    return Status(clip.status().code(), request.clip + ": " + clip.status().message());
  }
  auto source_quality = MeasureMotionQuality(source->skeleton, source->clip);
  if (!source_quality.ok()) return source_quality.status();
  auto quality = MeasureMotionQuality(source->skeleton, *clip);
  if (!quality.ok()) return quality.status();
  return RetimeOutcome{std::move(source).value(), request.duration, std::move(clip).value(),
                       std::move(source_quality).value(), std::move(quality).value()};
}

nlohmann::json RetimeJson(const RetimeOutcome& o) {
  return {{"clip", o.source.info.name},
          {"source_duration", o.source.clip.duration_seconds()},
          {"duration", o.duration},
          {"frames", o.clip.frame_count()},
          {"source_quality", MotionQualityJson(o.source.skeleton, o.source_quality)},
          {"quality", MotionQualityJson(o.source.skeleton, o.quality)}};
}

}  // namespace motionkb
