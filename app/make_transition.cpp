#include "app/make_transition.h"

#include <cmath>
#include <utility>

#include "app/measure_quality.h"
#include "base/angles.h"

namespace motionkb {
namespace {

using nlohmann::json;

// kInvalidArgument "<spelled setting> <message>", naming it in `bad`.
Status Bad(const SettingSpelling& spell, const char* setting, const std::string& message,
           std::string* bad) {
  if (bad != nullptr) *bad = setting;
  return Status::InvalidArgument(spell(setting) + " " + message);
}

json ClipAtFrameJson(const ClipInfo& info, int frame) {
  return {{"clip", info.name}, {"clip_id", info.id}, {"frame", frame}};
}

}  // namespace

Result<TransitionOptions> TransitionSettings::Validate(const SettingSpelling& spell,
                                                       std::string* bad) const {
  auto parsed = ParseTransitionMethod(method);
  if (!parsed.ok()) {
    if (bad != nullptr) *bad = "method";
    return Status::InvalidArgument(spell("method") + ": " + parsed.status().message());
  }
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    return Bad(spell, "duration", "must be a positive number of seconds", bad);
  }
  if (!(half_life >= 0.0) || !std::isfinite(half_life)) {
    return Bad(spell, "half_life", "must be a number of seconds >= 0", bad);
  }
  if (half_life > 0.0 && *parsed != TransitionMethod::kInertialize) {
    return Bad(spell, "half_life", "applies to " + spell("method") + " inertialize", bad);
  }
  if (head_frames < -1) {
    return Bad(spell, "head_frames", "must be a number of frames >= 0 (or -1: all)", bad);
  }
  if (tail_frames < -1) {
    return Bad(spell, "tail_frames", "must be a number of frames >= 0 (or -1: all)", bad);
  }
  TransitionOptions options;
  options.method = *parsed;
  options.duration = duration;
  options.half_life = half_life;
  options.phase_align = phase_align;
  options.head_frames = head_frames;
  options.tail_frames = tail_frames;
  return options;
}

Result<TransitionOutcome> MakeTransition(StoredClip from, int from_frame, StoredClip to,
                                         int to_frame, const TransitionOptions& options) {
  TransitionOutcome out;
  auto clip = TransitionAcross(from.clip, from_frame, from.skeleton, to.clip, to_frame, to.skeleton,
                               options, &out.info);
  if (!clip.ok()) return clip.status();
  auto quality = MeasureMotionQuality(from.skeleton, *clip);
  if (!quality.ok()) return quality.status();
  out.clip = std::move(clip).value();
  out.clip.description = "transition: " + from.info.name + "@" + std::to_string(from_frame) +
                         " -> " + to.info.name + "@" + std::to_string(to_frame) + " by " +
                         TransitionMethodName(options.method);
  out.quality = std::move(quality).value();
  out.from = std::move(from);
  out.to = std::move(to);
  out.from_frame = from_frame;
  out.to_frame = to_frame;
  out.options = options;
  return out;
}

Result<TransitionOutcome> MakeTransition(Library& library, const TransitionRequest& request,
                                         const SettingSpelling& spell, std::string* bad) {
  auto options = request.settings.Validate(spell, bad);
  if (!options.ok()) return options.status();
  auto from = LoadStoredClip(library, request.from_clip);
  if (!from.ok()) return from.status();
  auto to = LoadStoredClip(library, request.to_clip);
  if (!to.ok()) return to.status();
  return MakeTransition(std::move(from).value(), request.from_frame, std::move(to).value(),
                        request.to_frame, *options);
}

json TransitionFactsJson(const TransitionOptions& options, const TransitionInfo& info, int frames) {
  const bool inertialize = options.method == TransitionMethod::kInertialize;
  return {{"method", TransitionMethodName(options.method)},
          {"duration", options.duration},
          {"half_life",
           inertialize ? json(options.half_life > 0.0 ? options.half_life : options.duration / 4.0)
                       : json(nullptr)},
          {"phase_aligned", info.phase_aligned},
          {"frames", frames},
          {"switch_frame", info.switch_frame},
          {"transition_frames", info.transition_frames},
          {"heading_change_deg", Degrees(info.heading_change)},
          {"offset_m", {info.offset_x, info.offset_z}},
          {"drift_m", {info.drift_x, info.drift_z}}};
}

json TransitionJson(const TransitionOutcome& o) {
  json out = TransitionFactsJson(o.options, o.info, o.clip.frame_count());
  out["from"] = ClipAtFrameJson(o.from.info, o.from_frame);
  out["to"] = ClipAtFrameJson(o.to.info, o.to_frame);
  out["quality"] = MotionQualityJson(o.from.skeleton, o.quality);
  return out;
}

}  // namespace motionkb
