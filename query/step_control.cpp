#include "query/step_control.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/format.h"
#include "motion/forward_kinematics.h"

namespace motionkb {
namespace {

// "1 step", "7 steps".
std::string Steps(int n) { return std::to_string(n) + (n == 1 ? " step" : " steps"); }

std::string Range(double lo, double hi, int digits, const char* unit) {
  return FormatFixed(lo, digits) + ".." + FormatFixed(hi, digits) + " " + unit;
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

namespace {

// The step and cadence ranges in effect and the whole step counts they allow: [fewest, most]
// by the step range alone, [first, last] by both (the cadence range only with a time).
struct StepCounts {
  double lo = 0.0, hi = 0.0;    // m, the step range
  double clo = 0.0, chi = 0.0;  // steps/min, the cadence range
  int fewest = 0, most = 0;
  int first = 0, last = 0;
};

// Checks the request against the cycle, sets the cycle's own step, cadence and turn and the
// ranges in effect in *out, and returns the counts they allow.
Result<StepCounts> ResolveRanges(const PreparedCycle& cycle, const StepRequest& request,
                                 StepResult* out) {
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
  out->cycle_step = travel / 2.0;
  out->cycle_cadence = 120.0 / cycle.duration;
  out->removed_turn = cycle.twist_turn / cycle.duration;
  StepCounts c;
  c.lo = request.min_step > 0.0 ? request.min_step : 0.8 * out->cycle_step;
  c.hi = request.max_step > 0.0 ? request.max_step : 1.2 * out->cycle_step;
  if (!(c.lo <= c.hi)) {
    return Status::InvalidArgument("the step range " + Range(c.lo, c.hi, 2, "m") + " is empty");
  }
  c.clo = request.min_cadence > 0.0 ? request.min_cadence : 0.8 * out->cycle_cadence;
  c.chi = request.max_cadence > 0.0 ? request.max_cadence : 1.2 * out->cycle_cadence;
  if (!(c.clo <= c.chi)) {
    return Status::InvalidArgument("the cadence range " + Range(c.clo, c.chi, 1, "steps/min") +
                                   " is empty");
  }
  out->min_step = c.lo;
  out->max_step = c.hi;
  out->min_cadence = c.clo;
  out->max_cadence = c.chi;
  const double time = request.time;
  // The step counts whose step D / N lies in the step range ...
  c.fewest = std::max(1, static_cast<int>(std::ceil(distance / c.hi - 1e-9)));
  c.most = static_cast<int>(std::floor(distance / c.lo + 1e-9));
  // ... and, with a time, whose cadence 60 N / T lies in the cadence range.
  c.first = c.fewest;
  c.last = c.most;
  if (time > 0.0) {
    c.first = std::max(c.first, static_cast<int>(std::ceil(c.clo * time / 60.0 - 1e-9)));
    c.last = std::min(c.last, static_cast<int>(std::floor(c.chi * time / 60.0 + 1e-9)));
  }
  return c;
}

// The number of steps: the asked one when it fits both ranges; else, without a time, the
// count nearest the cycle's own step; with a time, the count nearest the cycle's step and
// cadence together. kInvalidArgument naming the ranges and the counts that fit otherwise.
Result<int> ChooseStepCount(const StepRequest& request, const StepResult& out,
                            const StepCounts& c) {
  const double distance = request.distance;
  const double time = request.time;
  const std::string steps_text = "whole steps of " + Range(c.lo, c.hi, 2, "m");
  const std::string asked = FormatFixed(distance, 2) + " m" +
                            (time > 0.0 ? " in " + FormatFixed(time, 2) + " s (" +
                                              FormatFixed(distance / time, 2) + " m/s)"
                                        : "");
  const int n = request.steps;
  if (n > 0) {
    const double step = distance / n;
    if (step < c.lo - 1e-9 || step > c.hi + 1e-9) {
      return Status::InvalidArgument(FormatFixed(distance, 2) + " m in " + Steps(n) + " is " +
                                     FormatFixed(step, 3) + " m a step, outside the step range " +
                                     Range(c.lo, c.hi, 3, "m") + " (" + Fitting(c.fewest, c.most) +
                                     ")");
    }
    const double cadence = time > 0.0 ? 60.0 * n / time : out.cycle_cadence;
    if (time > 0.0 && (cadence < c.clo - 1e-9 || cadence > c.chi + 1e-9)) {
      return Status::InvalidArgument(
          Steps(n) + " in " + FormatFixed(time, 2) + " s is " + FormatFixed(cadence, 1) +
          " steps/min, outside the cadence range " + Range(c.clo, c.chi, 1, "steps/min") + " (" +
          asked + ": " + Fitting(c.first, c.last) + ")");
    }
    return n;
  }
  if (c.last < c.first) {
    if (time <= 0.0) {
      return Status::InvalidArgument(FormatFixed(distance, 2) + " m cannot be covered in " +
                                     steps_text);
    }
    return Status::InvalidArgument(
        asked + " cannot be covered in " + steps_text + " at " +
        Range(c.clo, c.chi, 1, "steps/min") + " (the step range needs " + std::to_string(c.fewest) +
        ".." + std::to_string(c.most) + " steps, the cadence range " +
        std::to_string(static_cast<int>(std::ceil(c.clo * time / 60.0))) + ".." +
        std::to_string(static_cast<int>(c.chi * time / 60.0)) + ")");
  }
  if (time <= 0.0) {
    return std::clamp(static_cast<int>(std::lround(distance / out.cycle_step)), c.first, c.last);
  }
  // Stride and cadence change together: the N nearest the cycle's own step and cadence in
  // ratio, minimising ln(step / s0)^2 + ln(cadence / c0)^2 (convex in ln N; its minimum is
  // the geometric mean of the counts each alone would give).
  const double ideal = std::sqrt(distance / out.cycle_step * time * out.cycle_cadence / 60.0);
  auto cost = [&](int k) {
    const double a = std::log(distance / k / out.cycle_step);
    const double b = std::log(60.0 * k / time / out.cycle_cadence);
    return a * a + b * b;
  };
  const int below = std::clamp(static_cast<int>(std::floor(ideal)), c.first, c.last);
  const int above = std::clamp(below + 1, c.first, c.last);
  return cost(above) < cost(below) ? above : below;
}

// The cycle blended straight (its own turn removed) over out->steps steps, retimed so that
// the N-th onset falls on a whole frame, its travel corrected until the pelvis ends within
// 2 mm of the distance (four rounds at most); the result and its measures into *out.
Status BlendStraight(const PreparedCycle& cycle, const StepRequest& request, StepResult* out) {
  const double distance = request.distance;
  const double time = request.time;
  const int n = out->steps;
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
      "distance " + FormatFixed(distance, 2) + " m in " + Steps(n)));
  const int frames = std::max(1, static_cast<int>(std::lround(seconds * fps)));
  options.time_scale = frames / (natural * fps);
  options.duration = frames / fps;
  options.travel_scale = out->step_length / out->cycle_step;
  const float weight = 1.0f;
  FloorPath path;
  for (int round = 0; round < 4; ++round) {
    auto clip = BlendCycles(std::span(&cycle, 1), std::span(&weight, 1), options, &out->info);
    if (!clip.ok()) return clip.status();
    auto measured =
        MeasureFloorPath(*cycle.skeleton, *clip, cycle.feet.pelvis, out->info.moving_frames - 1);
    if (!measured.ok()) return measured.status();
    out->clip = std::move(clip).value();
    path = std::move(measured).value();
    out->end_error = std::abs(path.travelled - distance);
    if (out->end_error < 0.002 || !(path.travelled > 0.0)) break;
    options.travel_scale *= distance / path.travelled;
  }
  out->travelled = path.travelled;
  out->lateral = path.lateral;
  out->travel_scale = options.travel_scale;
  out->time_scale = options.time_scale;
  out->stride = out->info.stride;
  out->step = out->info.stride / 2.0;
  out->cadence = 120.0 / out->info.cycle_duration;
  out->time = (out->info.moving_frames - 1) / fps;
  return Status::Ok();
}

}  // namespace

Result<StepResult> FitSteps(const PreparedCycle& cycle, const StepRequest& request) {
  StepResult out;
  auto counts = ResolveRanges(cycle, request, &out);
  if (!counts.ok()) return counts.status();
  auto n = ChooseStepCount(request, out, *counts);
  if (!n.ok()) return n.status();
  out.steps = *n;
  out.step_length = request.distance / out.steps;
  MOTIONKB_RETURN_IF_ERROR(BlendStraight(cycle, request, &out));
  // The pelvis's offsets at the two ends can make the correction stretch the step past D / N;
  // a result outside the range is refused rather than reported as in it.
  const double lo = counts->lo, hi = counts->hi;
  if (out.step < lo * 0.99 || out.step > hi * 1.01) {
    return Status::InvalidArgument("reaching " + FormatFixed(request.distance, 2) + " m in " +
                                   Steps(out.steps) + " needs a step of " +
                                   FormatFixed(out.step, 3) + " m, outside the step range " +
                                   Range(lo, hi, 3, "m"));
  }
  return out;
}

}  // namespace motionkb
