#include "query/start_stop.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <string>
#include <vector>

#include "base/format.h"
#include "motion/clip_analysis.h"
#include "query/foot_planting.h"
#include "query/pose.h"

namespace motionkb {
namespace {

// The integral over [0, x] (x in 0..1) of 1 - smoothstep(u) = 1 - 3u^2 + 2u^3: the time a ramp
// of unit length loses against full speed; 1/2 over the whole ramp.
double RampLoss(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x - x * x * x + 0.5 * x * x * x * x;
}

// The warp: output time tau (0..end) to the fit's time. Its rate is
// cruise x smoothstep(tau / ramp_in) x smoothstep((end - tau) / ramp_out) (each factor 1 when
// its ramp is 0), and ramp_in + ramp_out <= end, so the two ramps do not overlap.
struct Warp {
  double end = 0.0, ramp_in = 0.0, ramp_out = 0.0, cruise = 1.0;
  double At(double tau) const {
    double lost = 0.0;
    if (ramp_in > 0.0) lost += ramp_in * RampLoss(tau / ramp_in);
    if (ramp_out > 0.0) lost += ramp_out * (0.5 - RampLoss((end - tau) / ramp_out));
    return cruise * (tau - lost);
  }
};

// Plants the feet again during the contacts of the result that overlap the start or the stop.
// Played slowly, the trailing foot's push-off at the start and the leading foot's landing at
// the stop move slowly enough for the analysis (and a viewer) to see them as on the floor while
// they still slide; held still there (query/foot_planting.h), they do not. The walk between
// keeps the fit's own planting.
Status PlantSlowContacts(const Skeleton& skeleton, const SkeletonFeet& feet,
                         const StartStopResult& out, const Warp& warp, Clip* clip) {
  ClipAnalysis analysis;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, *clip, feet, {}, &analysis));
  const double fps = clip->fps;
  const int start_end = out.rest_frames_before + static_cast<int>(std::ceil(warp.ramp_in * fps));
  const int stop_begin =
      out.rest_frames_before + static_cast<int>(std::floor((warp.end - warp.ramp_out) * fps));
  std::vector<PlantContact> contacts;
  for (const FootContact& c : analysis.contacts) {
    const bool in_start = warp.ramp_in > 0.0 && c.first <= start_end;
    const bool in_stop = warp.ramp_out > 0.0 && c.last >= stop_begin;
    if (in_start || in_stop) contacts.push_back({c.foot, c.first, c.last, -1, {}, {}});
  }
  // A held foot is let go over 0.2 s, not the default few frames: after a slow push-off the
  // correction to fade is larger than a walk's.
  PlantOptions options;
  options.ramp_frames = std::max(options.ramp_frames, static_cast<int>(std::lround(0.2 * fps)));
  return PlantFeet(skeleton, feet, contacts, options, clip);
}

}  // namespace

Status StartStopJob::Validate() const {
  if (cycle == nullptr || cycle->clip == nullptr || cycle->skeleton == nullptr) {
    return Status::InvalidArgument("starting and stopping need a prepared walk cycle");
  }
  if (!from_standing && !to_standing) {
    return Status::InvalidArgument("neither from standing nor to standing: use FitSteps");
  }
  for (const auto& [name, value] :
       {std::pair{"rest_before", rest_before}, std::pair{"rest_after", rest_after}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Status::InvalidArgument(std::string(name) + " must be a number of seconds >= 0");
    }
  }
  const int needed = (from_standing ? 1 : 0) + (to_standing ? 1 : 0);
  if (steps.steps > 0 && steps.steps < needed) {
    return Status::InvalidArgument(
        std::to_string(steps.steps) + (steps.steps == 1 ? " step is" : " steps are") +
        " too few to start from standing and stop to standing: the start and the stop take " +
        std::to_string(needed));
  }
  // Standing is the double-support pose at a contact onset: a walk has one there (the other
  // foot is still down, or just rolling onto its toe), a run is in flight between its contacts.
  if (cycle->cycle.gait != GaitClass::kWalk) {
    return Status::FailedPrecondition(
        "the " + std::string(GaitClassName(cycle->cycle.gait)) + " cycle of clip '" +
        cycle->source_clip->name +
        "' has no double-support pose to stand in (both feet are never down together): start "
        "from and stop to standing from a walk");
  }
  return Status::Ok();
}

Result<StartStopResult> StartStopJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  StartStopResult out;
  StepRequest request = steps;
  request.hold_seconds = 0.0;  // the rest after is added here, after the stop
  auto fit = FitSteps(*cycle, request);
  if (!fit.ok()) return fit.status();
  out.walk = std::move(fit).value();
  const int n = out.walk.steps;
  const int needed = (from_standing ? 1 : 0) + (to_standing ? 1 : 0);
  if (n < needed) {
    return Status::InvalidArgument(
        FormatFixed(steps.distance, 2) + " m is " + std::to_string(n) +
        (n == 1 ? " step" : " steps") +
        ", too few to start from standing and stop to standing: the start and the stop take " +
        std::to_string(needed));
  }
  const Clip& walk = out.walk.clip;
  const Skeleton& skeleton = *cycle->skeleton;
  const double fps = walk.fps;
  const int walk_last = out.walk.info.moving_frames - 1;
  const double walk_seconds = walk_last / fps;
  // One step of the fit lasts half its cycle; a ramp runs at half speed on average, so it
  // lasts two steps' time to cover one.
  const double step_seconds = 0.5 * out.walk.info.cycle_duration;
  Warp warp;
  warp.ramp_in = from_standing ? 2.0 * step_seconds : 0.0;
  warp.ramp_out = to_standing ? 2.0 * step_seconds : 0.0;
  const double ideal = walk_seconds + 0.5 * (warp.ramp_in + warp.ramp_out);
  const int last = std::max(1, static_cast<int>(std::lround(ideal * fps)));
  warp.end = last / fps;
  // The ramps fit in (N >= the steps they take), but for a frame's rounding.
  const double ramps = warp.ramp_in + warp.ramp_out;
  if (ramps > warp.end) {
    warp.ramp_in *= warp.end / ramps;
    warp.ramp_out *= warp.end / ramps;
  }
  warp.cruise = walk_seconds / (warp.end - 0.5 * (warp.ramp_in + warp.ramp_out));

  out.rest_frames_before = from_standing ? static_cast<int>(std::lround(rest_before * fps)) : 0;
  out.moving_frames = last + 1;
  out.rest_frames_after = static_cast<int>(std::lround(rest_after * fps));
  const int total = out.rest_frames_before + out.moving_frames + out.rest_frames_after;
  MOTIONKB_RETURN_IF_ERROR(steps.limits.CheckFrames(
      total, walk.joint_count,
      "starting and stopping over " + FormatFixed(steps.distance, 2) + " m"));
  out.cruise_rate = warp.cruise;
  out.start_seconds = warp.ramp_in;
  out.stop_seconds = warp.ramp_out;
  out.arrival_time = (out.rest_frames_before + last) / fps;

  const int joints = walk.joint_count;
  Clip& clip = out.clip;
  clip.fps = fps;
  clip.joint_count = joints;
  clip.skeleton_id = walk.skeleton_id;
  clip.root_positions.resize(total);
  clip.rotations.resize(static_cast<size_t>(total) * joints);
  const bool translations = walk.has_translations();
  if (translations) clip.translations.resize(clip.rotations.size());
  std::vector<glm::vec3> translation(joints);
  for (int f = 0; f < total; ++f) {
    // The rests show the fit's first and last frames exactly (SamplePose gives a frame's
    // values bit for bit at its time).
    const int m = f - out.rest_frames_before;
    const double t = m <= 0 ? 0.0 : m >= last ? walk_seconds : warp.At(m / fps);
    PoseSpan span{&clip.root_positions[f],
                  std::span(clip.rotations.data() + static_cast<size_t>(f) * joints, joints),
                  translations ? std::span(translation) : std::span<glm::vec3>()};
    MOTIONKB_RETURN_IF_ERROR(SamplePose(walk, skeleton, t, TimeWrap::kClamp, span));
    if (translations) {
      translation[0] = glm::vec3(0.0f);
      std::copy(translation.begin(), translation.end(),
                clip.translations.begin() + static_cast<std::ptrdiff_t>(f) * joints);
    }
    if (f > 0) {
      for (int j = 0; j < joints; ++j) {
        glm::quat& q = clip.rotations[static_cast<size_t>(f) * joints + j];
        if (glm::dot(q, clip.rotations[static_cast<size_t>(f - 1) * joints + j]) < 0.0f) q = -q;
      }
    }
  }

  MOTIONKB_RETURN_IF_ERROR(PlantSlowContacts(skeleton, cycle->feet, out, warp, &clip));

  auto path = MeasureFloorPath(skeleton, clip, cycle->feet.pelvis, total - 1);
  if (!path.ok()) return path.status();
  out.travelled = path->travelled;
  out.end_error = std::abs(path->travelled - steps.distance);
  out.lateral = path->lateral;
  for (int f = 1; f < total; ++f) {
    out.peak_speed =
        std::max(out.peak_speed, glm::length(path->points[f] - path->points[f - 1]) * fps);
  }
  const int window = std::min(total - 1, static_cast<int>(std::lround(0.5 * fps)));
  if (window > 0) {
    auto mean_speed = [&](int a) {
      double sum = 0.0;
      for (int f = a + 1; f <= a + window; ++f) {
        sum += glm::length(path->points[f] - path->points[f - 1]);
      }
      return sum * fps / window;
    };
    out.start_speed = mean_speed(0);
    out.end_speed = mean_speed(total - 1 - window);
  }
  return out;
}

}  // namespace motionkb
