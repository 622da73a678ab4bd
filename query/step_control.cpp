#include "query/step_control.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "db/forward_kinematics.h"

namespace motionkb {
namespace {

std::string Fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

// Floor-plane distance of the pelvis between frame 0 and `last`.
Result<double> PelvisTravel(const Skeleton& skeleton, const Clip& clip, int pelvis, int last) {
  std::vector<JointTransform> a(clip.joint_count), b(clip.joint_count);
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPose(skeleton, clip, 0, a));
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPose(skeleton, clip, last, b));
  const glm::vec3 d = b[pelvis].position - a[pelvis].position;
  return std::hypot(static_cast<double>(d.x), static_cast<double>(d.z));
}

}  // namespace

Result<StepResult> FitSteps(const PreparedCycle& cycle, const StepRequest& request) {
  const double distance = request.distance;
  if (!(distance > 0.0) || !std::isfinite(distance)) {
    return Status::InvalidArgument("distance must be a positive number of metres");
  }
  if (request.steps < 0) return Status::InvalidArgument("steps must be >= 0 (0: choose)");
  if (cycle.clip == nullptr || !(cycle.stride > 0.0)) {
    return Status::InvalidArgument("the cycle does not travel (stride 0)");
  }
  StepResult out;
  out.cycle_step = cycle.stride / 2.0;
  const double lo = request.min_step > 0.0 ? request.min_step : 0.8 * out.cycle_step;
  const double hi = request.max_step > 0.0 ? request.max_step : 1.2 * out.cycle_step;
  if (!(lo <= hi)) {
    return Status::InvalidArgument("the step range " + Fixed(lo, 2) + ".." + Fixed(hi, 2) +
                                   " m is empty");
  }
  int n = request.steps;
  if (n == 0) {
    const int fewest = std::max(1, static_cast<int>(std::ceil(distance / hi - 1e-9)));
    const int most = static_cast<int>(std::floor(distance / lo + 1e-9));
    if (most < fewest) {
      return Status::InvalidArgument(Fixed(distance, 2) +
                                     " m cannot be covered in whole steps of " + Fixed(lo, 2) +
                                     ".." + Fixed(hi, 2) + " m");
    }
    n = std::clamp(static_cast<int>(std::lround(distance / out.cycle_step)), fewest, most);
  }
  out.steps = n;
  out.step_length = distance / n;

  BlendOptions options;
  options.hold_seconds = request.hold_seconds;
  // Retime so that the N-th onset (phase N / 2) falls on a whole frame.
  const double fps = cycle.clip->fps;
  const double seconds = 0.5 * n * cycle.duration;
  MOTIONKB_RETURN_IF_ERROR(request.limits.CheckFrames(
      (seconds + std::max(0.0, request.hold_seconds)) * fps + 1.0, cycle.clip->joint_count,
      "distance " + std::to_string(distance) + " m in " + std::to_string(n) + " steps"));
  const int frames = std::max(1, static_cast<int>(std::lround(seconds * fps)));
  options.time_scale = frames / (seconds * fps);
  options.duration = frames / fps;
  options.travel_scale = out.step_length / out.cycle_step;
  const float weight = 1.0f;
  for (int round = 0; round < 4; ++round) {
    auto clip = BlendCycles(std::span(&cycle, 1), std::span(&weight, 1), options, &out.info);
    if (!clip.ok()) return clip.status();
    auto travelled =
        PelvisTravel(*cycle.skeleton, *clip, cycle.feet.pelvis, out.info.moving_frames - 1);
    if (!travelled.ok()) return travelled.status();
    out.clip = std::move(clip).value();
    out.travelled = *travelled;
    out.end_error = std::abs(out.travelled - distance);
    if (out.end_error < 0.002 || !(out.travelled > 0.0)) break;
    options.travel_scale *= distance / out.travelled;
  }
  out.travel_scale = options.travel_scale;
  out.time_scale = options.time_scale;
  return out;
}

}  // namespace motionkb
