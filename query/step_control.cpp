#include "query/step_control.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "motion/forward_kinematics.h"

namespace motionkb {
namespace {

std::string Fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

// "1 step", "7 steps".
std::string Steps(int n) { return std::to_string(n) + (n == 1 ? " step" : " steps"); }

std::string Range(double lo, double hi, int digits, const char* unit) {
  return Fixed(lo, digits) + ".." + Fixed(hi, digits) + " " + unit;
}

// The whole numbers of steps [first, last] that `fits` holds, as text ("4..9 steps fit" or
// "no whole number of steps fits").
std::string Fitting(int first, int last) {
  if (last < first) return "no whole number of steps fits";
  if (first == last) return std::to_string(first) + " step" + (first == 1 ? "" : "s") + " fit";
  return std::to_string(first) + ".." + std::to_string(last) + " steps fit";
}

}  // namespace

Result<FloorPath> MeasureFloorPath(const Skeleton& skeleton, const Clip& clip, int pelvis,
                                   int last) {
  if (last < 0 || last >= clip.frame_count() || pelvis < 0 || pelvis >= clip.joint_count) {
    return Status::InvalidArgument("the floor path's last frame or pelvis is outside the clip");
  }
  const int joints = clip.joint_count;
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * joints);
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(skeleton, clip, world));
  FloorPath out;
  out.points.resize(static_cast<size_t>(last) + 1);
  for (int f = 0; f <= last; ++f) {
    const glm::vec3& p = world[static_cast<size_t>(f) * joints + pelvis].position;
    out.points[f] = glm::dvec2(p.x, p.z);
  }
  const glm::dvec2 start = out.points.front(), end = out.points.back();
  const glm::dvec2 chord = end - start;
  out.travelled = std::hypot(chord.x, chord.y);
  const glm::dvec2 along = out.travelled > 1e-9 ? chord / out.travelled : glm::dvec2(0.0, 1.0);
  for (const glm::dvec2& p : out.points) {
    const glm::dvec2 d = p - start;
    out.lateral = std::max(out.lateral, std::abs(d.x * along.y - d.y * along.x));
  }
  return out;
}

Result<StepResult> FitSteps(const PreparedCycle& cycle, const StepRequest& request) {
  const double distance = request.distance;
  if (!(distance > 0.0) || !std::isfinite(distance)) {
    return Status::InvalidArgument("distance must be a positive number of metres");
  }
  if (request.steps < 0) return Status::InvalidArgument("steps must be >= 0 (0: choose)");
  if (!(request.time >= 0.0) || !std::isfinite(request.time)) {
    return Status::InvalidArgument("time must be a number of seconds >= 0 (0: the cycle's pace)");
  }
  // The cycle's travel per cycle once its turn is removed: its twist's local velocity.
  const double travel = std::hypot(cycle.twist_x, cycle.twist_z);
  if (cycle.clip == nullptr || !(cycle.stride > 0.0) || !(travel > 0.0) ||
      !(cycle.duration > 0.0)) {
    return Status::InvalidArgument("the cycle does not travel (stride 0)");
  }
  StepResult out;
  out.cycle_step = travel / 2.0;
  out.cycle_cadence = 120.0 / cycle.duration;
  out.removed_turn = cycle.twist_turn / cycle.duration;
  const double lo = request.min_step > 0.0 ? request.min_step : 0.8 * out.cycle_step;
  const double hi = request.max_step > 0.0 ? request.max_step : 1.2 * out.cycle_step;
  if (!(lo <= hi)) {
    return Status::InvalidArgument("the step range " + Range(lo, hi, 2, "m") + " is empty");
  }
  const double clo = request.min_cadence > 0.0 ? request.min_cadence : 0.8 * out.cycle_cadence;
  const double chi = request.max_cadence > 0.0 ? request.max_cadence : 1.2 * out.cycle_cadence;
  if (!(clo <= chi)) {
    return Status::InvalidArgument("the cadence range " + Range(clo, chi, 1, "steps/min") +
                                   " is empty");
  }
  out.min_step = lo;
  out.max_step = hi;
  out.min_cadence = clo;
  out.max_cadence = chi;
  const double time = request.time;
  // The step counts whose step D / N lies in the step range ...
  const int fewest = std::max(1, static_cast<int>(std::ceil(distance / hi - 1e-9)));
  const int most = static_cast<int>(std::floor(distance / lo + 1e-9));
  // ... and, with a time, whose cadence 60 N / T lies in the cadence range.
  int first = fewest, last = most;
  if (time > 0.0) {
    first = std::max(first, static_cast<int>(std::ceil(clo * time / 60.0 - 1e-9)));
    last = std::min(last, static_cast<int>(std::floor(chi * time / 60.0 + 1e-9)));
  }
  const std::string steps_text = "whole steps of " + Range(lo, hi, 2, "m");
  const std::string asked =
      Fixed(distance, 2) + " m" +
      (time > 0.0 ? " in " + Fixed(time, 2) + " s (" + Fixed(distance / time, 2) + " m/s)" : "");
  int n = request.steps;
  if (n > 0) {
    const double step = distance / n;
    if (step < lo - 1e-9 || step > hi + 1e-9) {
      return Status::InvalidArgument(Fixed(distance, 2) + " m in " + Steps(n) + " is " +
                                     Fixed(step, 3) + " m a step, outside the step range " +
                                     Range(lo, hi, 3, "m") + " (" + Fitting(fewest, most) + ")");
    }
    const double cadence = time > 0.0 ? 60.0 * n / time : out.cycle_cadence;
    if (time > 0.0 && (cadence < clo - 1e-9 || cadence > chi + 1e-9)) {
      return Status::InvalidArgument(Steps(n) + " in " + Fixed(time, 2) + " s is " +
                                     Fixed(cadence, 1) + " steps/min, outside the cadence range " +
                                     Range(clo, chi, 1, "steps/min") + " (" + asked + ": " +
                                     Fitting(first, last) + ")");
    }
  } else if (last < first) {
    if (time <= 0.0) {
      return Status::InvalidArgument(Fixed(distance, 2) + " m cannot be covered in " + steps_text);
    }
    return Status::InvalidArgument(
        asked + " cannot be covered in " + steps_text + " at " + Range(clo, chi, 1, "steps/min") +
        " (the step range needs " + std::to_string(fewest) + ".." + std::to_string(most) +
        " steps, the cadence range " +
        std::to_string(static_cast<int>(std::ceil(clo * time / 60.0))) + ".." +
        std::to_string(static_cast<int>(chi * time / 60.0)) + ")");
  } else if (time <= 0.0) {
    n = std::clamp(static_cast<int>(std::lround(distance / out.cycle_step)), first, last);
  } else {
    // Stride and cadence change together: the N nearest the cycle's own step and cadence in
    // ratio, minimising ln(step / s0)^2 + ln(cadence / c0)^2 (convex in ln N; its minimum is
    // the geometric mean of the counts each alone would give).
    const double ideal = std::sqrt(distance / out.cycle_step * time * out.cycle_cadence / 60.0);
    auto cost = [&](int k) {
      const double a = std::log(distance / k / out.cycle_step);
      const double b = std::log(60.0 * k / time / out.cycle_cadence);
      return a * a + b * b;
    };
    const int below = std::clamp(static_cast<int>(std::floor(ideal)), first, last);
    const int above = std::clamp(below + 1, first, last);
    n = cost(above) < cost(below) ? above : below;
  }
  out.steps = n;
  out.step_length = distance / n;

  BlendOptions options;
  options.hold_seconds = request.hold_seconds;
  options.extra_turn = -cycle.twist_turn;  // straight: the cycle's own turn removed
  // Retime so that the N-th onset (phase N / 2) falls on a whole frame: at the cycle's own
  // pace, or at the asked time.
  const double fps = cycle.clip->fps;
  const double natural = 0.5 * n * cycle.duration;
  const double seconds = time > 0.0 ? time : natural;
  MOTIONKB_RETURN_IF_ERROR(request.limits.CheckFrames(
      (seconds + std::max(0.0, request.hold_seconds)) * fps + 1.0, cycle.clip->joint_count,
      "distance " + Fixed(distance, 2) + " m in " + Steps(n)));
  const int frames = std::max(1, static_cast<int>(std::lround(seconds * fps)));
  options.time_scale = frames / (natural * fps);
  options.duration = frames / fps;
  options.travel_scale = out.step_length / out.cycle_step;
  const float weight = 1.0f;
  FloorPath path;
  for (int round = 0; round < 4; ++round) {
    auto clip = BlendCycles(std::span(&cycle, 1), std::span(&weight, 1), options, &out.info);
    if (!clip.ok()) return clip.status();
    auto measured =
        MeasureFloorPath(*cycle.skeleton, *clip, cycle.feet.pelvis, out.info.moving_frames - 1);
    if (!measured.ok()) return measured.status();
    out.clip = std::move(clip).value();
    path = std::move(measured).value();
    out.end_error = std::abs(path.travelled - distance);
    if (out.end_error < 0.002 || !(path.travelled > 0.0)) break;
    options.travel_scale *= distance / path.travelled;
  }
  out.travelled = path.travelled;
  out.lateral = path.lateral;
  out.travel_scale = options.travel_scale;
  out.time_scale = options.time_scale;
  out.stride = out.info.stride;
  out.step = out.info.stride / 2.0;
  out.cadence = 120.0 / out.info.cycle_duration;
  out.time = (out.info.moving_frames - 1) / fps;
  // The pelvis's offsets at the two ends can make the correction stretch the step past D / N;
  // a result outside the range is refused rather than reported as in it.
  if (out.step < lo * 0.99 || out.step > hi * 1.01) {
    return Status::InvalidArgument("reaching " + Fixed(distance, 2) + " m in " + Steps(n) +
                                   " needs a step of " + Fixed(out.step, 3) +
                                   " m, outside the step range " + Range(lo, hi, 3, "m"));
  }
  return out;
}

}  // namespace motionkb
