#include "query/path_run.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "base/format.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/motion_carrier.h"
#include "motion/retarget.h"
#include "query/motion_quality.h"
#include "query/start_stop.h"
#include "query/step_control.h"
#include "query/transition.h"

namespace motionkb {
namespace {

// The window over which a run's travel is smoothed (as the deviation measure smooths it).
constexpr double kTravelWindow = 1.0;  // s
// A travel heading is taken from a smoothed chord at least this long (m).
constexpr double kShortestChord = 0.2;
// A crossfade between motion types lasts this long; the piece before it covers one more
// stride than its stretches so that it still has frames to fade from.
constexpr double kTransitionSeconds = 0.4;
// How far a fit's own pace may leave its cycle's (stride and cadence together, FitSteps).
constexpr double kMaxFitPace = 1.1;
// The request for the one cycle of `motion` (with the character's tags) nearest `speed`.
SynthesisRequest OneCycleRequest(const RunContext& c, const std::string& motion, double speed) {
  SynthesisRequest request;
  request.types = {motion};
  request.tags = c.character.tags;
  request.speed = speed;
  request.max_sources = 1;
  return request;
}

// The nearest cycle of `motion` (with the character's tags) to `speed`; a speed outside what
// the library covers is clamped into it, with a warning (the time warp then makes up the pace).
Result<const ChosenCycle*> ChooseCycle(RunContext& c, const std::string& motion, double speed,
                                       int stretch) {
  SynthesisRequest request = OneCycleRequest(c, motion, speed);
  Coverage coverage;
  auto chosen = ChooseSources(c.index, request, &coverage);
  if (!chosen.ok() && chosen.status().code() == StatusCode::kFailedPrecondition &&
      coverage.cycles > 0) {
    request.speed = std::clamp(speed, coverage.speed_min, coverage.speed_max);
    c.warnings.push_back(Where(c, stretch) + ": " + motion + " covers " +
                         FormatFixed(coverage.speed_min, 2) + ".." +
                         FormatFixed(coverage.speed_max, 2) + " m/s; " + FormatFixed(speed, 2) +
                         " m/s asked, the nearest cycle is retimed");
    chosen = ChooseSources(c.index, request, &coverage);
  }
  if (!chosen.ok()) return Prefixed(chosen.status(), Where(c, stretch));
  auto loaded = LoadCycles(c.library, *chosen);
  if (!loaded.ok()) return Prefixed(loaded.status(), Where(c, stretch));
  auto out = std::make_unique<ChosenCycle>();
  out->loaded = std::make_unique<LoadedCycles>(std::move(loaded).value());
  out->source = chosen->front();
  c.worst_source_skate_cm = std::max(c.worst_source_skate_cm, out->loaded->worst_source_skate_cm);
  for (const auto& source : out->loaded->sources) {
    auto feet = c.library.FeetOf(source->skeleton);
    if (!feet.ok()) return Prefixed(feet.status(), Where(c, stretch));
    auto skate = MeasureFootSkate(source->skeleton, source->clip, *feet, source->analysis);
    if (!skate.ok()) return Prefixed(skate.status(), Where(c, stretch));
    c.worst_source_contact_cm = std::max(c.worst_source_contact_cm, skate->max_cm);
    // What a viewer sees of the source cycle, for the plan's comparison (CompareToSources).
    const WeightedSegment& segment = out->source;
    auto body = MeasureBodyMotion(source->skeleton, source->clip, *feet, segment.first_frame,
                                  segment.last_frame);
    if (!body.ok()) return Prefixed(body.status(), Where(c, stretch));
    c.source_motions.push_back(std::move(body).value());
  }
  c.cycles.push_back(std::move(out));
  return c.cycles.back().get();
}

// The gait of the cycle ChooseCycle would take (unknown when there is none: ChooseCycle then
// names the error).
GaitClass GaitAt(const RunContext& c, const std::string& motion, double speed) {
  SynthesisRequest request = OneCycleRequest(c, motion, speed);
  Coverage coverage;
  auto chosen = ChooseSources(c.index, request, &coverage);
  if (!chosen.ok() && coverage.cycles > 0) {
    request.speed = std::clamp(speed, coverage.speed_min, coverage.speed_max);
    chosen = ChooseSources(c.index, request, &coverage);
  }
  return chosen.ok() && !chosen->empty() ? chosen->front().gait : GaitClass::kUnknown;
}

// One piece fit to a distance (and, when it can, a time): from and to standing for walks as
// asked, whole steps otherwise. A fit the time makes impossible is fit without it (the run's
// time warp keeps the timing).
Result<Clip> FitPiece(RunContext& c, const ChosenCycle& cycle, double distance, double time,
                      bool from_standing, bool to_standing, int stretch, PieceSpan* span) {
  StepRequest steps;
  steps.distance = distance;
  steps.hold_seconds = 0.0;
  steps.limits = c.limits;
  const double step_time = cycle.cycle().duration / 2.0;
  const bool standing = cycle.is_walk() && (from_standing || to_standing);
  if ((from_standing || to_standing) && !cycle.is_walk()) {
    c.warnings.push_back(Where(c, stretch) + ": a " + GaitClassName(cycle.source.gait) +
                         " has no standing pose; it starts or stops mid-stride");
  }
  // Each ramp of the start and the stop plays its step in twice a step's time.
  const double ramps = standing ? step_time * ((from_standing ? 1 : 0) + (to_standing ? 1 : 0)) : 0;
  // The fit's own time stays within kMaxFitPace of the cycle's pace: what more the schedule asks
  // (a start and a stop cost about a step's time each) the run's time warp makes up.
  const double natural = distance / std::max(cycle.cycle().stride / cycle.cycle().duration, 1e-3);
  const double asked =
      time > 0.0 ? std::clamp(time - ramps, natural / kMaxFitPace, natural * kMaxFitPace) : 0.0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    steps.time = attempt == 0 ? asked : 0.0;
    Result<Clip> clip = Status::Internal("unfit");
    if (standing) {
      StartStopJob job;
      job.cycle = &cycle.cycle();
      job.steps = steps;
      job.from_standing = from_standing;
      job.to_standing = to_standing;
      job.rest_before = 0.0;
      job.rest_after = 0.0;
      auto result = job.Run();
      if (result.ok()) {
        span->kind = from_standing && to_standing ? "start-stop" : from_standing ? "start" : "stop";
        clip = std::move(result->clip);
      } else {
        clip = result.status();
      }
    } else {
      auto result = FitSteps(cycle.cycle(), steps);
      if (result.ok()) {
        span->kind = "cycle";
        clip = std::move(result->clip);
      } else {
        clip = result.status();
      }
    }
    if (clip.ok() || attempt == 1 || steps.time == 0.0) {
      if (!clip.ok()) return Prefixed(clip.status(), Where(c, stretch));
      span->clip_id = cycle.source.clip_id;
      return clip;
    }
  }
  return Status::Internal(Where(c, stretch) + ": no fit");
}

// The travel frame of a run's lifted clip (StraightRun above).
void MeasureTravel(StraightRun* run) {
  const Clip& clip = run->clip;
  const int n = clip.frame_count();
  const int half = std::max(1, static_cast<int>(std::lround(kTravelWindow * clip.fps / 2.0)));
  std::vector<glm::dvec2> raw(n), smooth(n);
  for (int f = 0; f < n; ++f)
    raw[f] = glm::dvec2(clip.root_positions[f].x, clip.root_positions[f].z);
  for (int f = 0; f < n; ++f) {
    glm::dvec2 sum(0.0);
    const int lo = std::max(0, f - half), hi = std::min(n - 1, f + half);
    for (int g = lo; g <= hi; ++g) sum += raw[g];
    smooth[f] = sum / static_cast<double>(hi - lo + 1);
  }
  // Headings: of the smoothed path's chord over a window either side, where it is long enough
  // (a chord is steady where a tangent turns with every small sway left in the smoothed path);
  // carried over where the body stands (the first known one backwards to the start).
  run->travel.assign(n, 0.0);
  std::vector<bool> known(n, false);
  const int wide = std::max(1, static_cast<int>(std::lround(kTravelWindow * clip.fps)));
  for (int f = 0; f < n; ++f) {
    const glm::dvec2 d = smooth[std::min(n - 1, f + wide)] - smooth[std::max(0, f - wide)];
    if (glm::length(d) > kShortestChord) {
      run->travel[f] = std::atan2(d.x, d.y);
      known[f] = true;
    }
  }
  int first_known = -1;
  for (int f = 0; f < n && first_known < 0; ++f) {
    if (known[f]) first_known = f;
  }
  if (first_known < 0) {
    const glm::dvec2 d = raw.back() - raw.front();
    run->travel.assign(n, glm::length(d) > 1e-4 ? std::atan2(d.x, d.y) : 0.0);
  } else {
    double carry = run->travel[first_known];
    for (int f = 0; f < n; ++f) {
      if (known[f]) {
        // Unwrapped, so that interpolating between frames never goes the long way round.
        if (f > 0) run->travel[f] = carry + HeadingDifference(carry, run->travel[f]);
        carry = run->travel[f];
      } else {
        run->travel[f] = carry;
      }
    }
  }
  run->along.assign(n, 0.0);
  run->lateral.assign(n, 0.0);
  double arc = 0.0;
  for (int f = 0; f < n; ++f) {
    if (f > 0) arc += glm::length(smooth[f] - smooth[f - 1]);
    const double h = run->travel[f];
    const glm::dvec2 off = raw[f] - smooth[f];
    run->along[f] = arc + off.x * std::sin(h) + off.y * std::cos(h);
    run->lateral[f] = off.x * std::cos(h) - off.y * std::sin(h);
  }
  // Frame 0 is the run's first point.
  const double a0 = run->along.front();
  for (double& v : run->along) v -= a0;
}

// The clip time at which a run's pelvis has gone `distance` along its travel (the first
// crossing; the end when it never does).
double TimeAtDistance(const StraightRun& run, double distance) {
  const std::vector<double>& a = run.along;
  for (size_t f = 1; f < a.size(); ++f) {
    if (a[f] >= distance) {
      const double u = a[f] > a[f - 1] ? (distance - a[f - 1]) / (a[f] - a[f - 1]) : 1.0;
      return (static_cast<double>(f - 1) + std::clamp(u, 0.0, 1.0)) / run.clip.fps;
    }
  }
  return run.clip.duration_seconds();
}

// Left-foot step onsets of a clip, by its analysis.
Result<std::vector<int>> LeftOnsets(const Skeleton& skeleton, const SkeletonFeet& feet,
                                    const Clip& clip) {
  ClipAnalysis analysis;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, clip, feet, {}, &analysis));
  std::vector<int> out;
  for (const FootContact& contact : analysis.contacts) {
    if (contact.foot == Side::kLeft && contact.step && contact.first > 0)
      out.push_back(contact.first);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Distance along the travel of a lifted clip's carrier at a frame (the straight fits go along
// +Z from the origin; a transition re-aligns the next fit to the previous one's facing).
double TravelledAt(const Clip& lifted, int frame) {
  const glm::vec3 p = lifted.root_positions[frame] - lifted.root_positions.front();
  return std::hypot(p.x, p.z);
}

// Stretches of one run that one cycle plays: a motion type and its gait.
struct Group {
  int first = 0, last = 0;
  double length = 0.0, time = 0.0;  // m along the path, s scheduled
  const ChosenCycle* cycle = nullptr;
  double speed = 0.0;
};

// A piece fit carried onto the run's skeleton when its cycle is another performer's.
Result<Clip> OntoSkeleton(RunContext& c, Clip piece, const ChosenCycle& cycle,
                          const Skeleton& skeleton, int stretch) {
  if (piece.skeleton_id == skeleton.id) return piece;
  auto carried = CarryClipOnto(piece, *cycle.cycle().skeleton, skeleton);
  if (!carried.ok()) return Prefixed(carried.status(), Where(c, stretch));
  return carried;
}

// The groups' fits joined into one clip (unlifted), each switch a phase-aligned crossfade at
// the left onset nearest where the next group begins. `last_adjust` (m) lengthens the last
// group's fit: the crossfades move where the fits begin, and the last must end on its point.
Result<Clip> ComposeRun(RunContext& c, const std::vector<Group>& groups, bool stops,
                        double last_adjust, const Skeleton& skeleton, const SkeletonFeet& feet,
                        std::vector<PieceSpan>* pieces) {
  pieces->clear();
  Clip composed;
  double begins = 0.0;  // m along the travel where the current group is meant to begin
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const Group& g = groups[gi];
    const bool first_group = gi == 0, last_group = gi + 1 == groups.size();
    PieceSpan span;
    span.motion = c.character.path[g.first].motion;
    span.speed = g.speed;
    int switch_frame = -1;
    double distance = g.length;
    if (!first_group) {
      // Switch at the left onset of the composed motion nearest where this group begins, with a
      // crossfade's time of frames after it; the fit covers from there.
      const int carrier = FindMotionCarrier(skeleton, composed, feet.pelvis);
      const Clip lifted = LiftCarrier(skeleton, composed, carrier);
      auto onsets = LeftOnsets(skeleton, feet, composed);
      if (!onsets.ok()) return Prefixed(onsets.status(), Where(c, g.first));
      const int tail = static_cast<int>(std::ceil(kTransitionSeconds * composed.fps)) + 1;
      double best_error = 0.0;
      for (int f : *onsets) {
        if (f + tail >= composed.frame_count()) continue;
        const double error = std::abs(TravelledAt(lifted, f) - begins);
        if (switch_frame < 0 || error < best_error) {
          switch_frame = f;
          best_error = error;
        }
      }
      if (switch_frame < 0) {
        return Status::FailedPrecondition(Where(c, g.first) + ": no left step onset to switch to " +
                                          span.motion + " from");
      }
      distance = begins + g.length - TravelledAt(lifted, switch_frame);
    }
    if (last_group) distance += last_adjust;
    // One stride more when another group follows, for the crossfade to play out.
    const double extra = last_group ? 0.0 : g.cycle->cycle().stride;
    const double time = g.time * (distance + extra) / std::max(g.length, 1e-6);
    if (!(distance + extra > 0.1)) {
      return Status::InvalidArgument(Where(c, g.first) + ": " + FormatFixed(g.length, 2) +
                                     " m is too short to change to " + span.motion + " and back");
    }
    auto fit = FitPiece(c, *g.cycle, distance + extra, time, first_group, last_group && stops,
                        g.first, &span);
    if (!fit.ok()) return fit.status();
    auto piece = OntoSkeleton(c, std::move(fit).value(), *g.cycle, skeleton, g.first);
    if (!piece.ok()) return piece.status();
    if (first_group) {
      span.tau0 = 0.0;
      composed = std::move(piece).value();
    } else {
      TransitionOptions options;
      options.duration = kTransitionSeconds;
      TransitionInfo info;
      auto joined = Transition(composed, switch_frame, *piece, 0, skeleton, options, &info);
      if (!joined.ok()) return Prefixed(joined.status(), Where(c, g.first));
      PieceSpan fade;
      fade.kind = "transition";
      fade.motion = span.motion;
      fade.tau0 = switch_frame / composed.fps;
      fade.tau1 = (switch_frame + info.transition_frames) / composed.fps;
      fade.clip_id = span.clip_id;
      fade.speed = g.speed;
      pieces->back().tau1 = fade.tau0;
      pieces->push_back(fade);
      span.tau0 = fade.tau1;
      composed = std::move(joined).value();
      composed.skeleton_id = skeleton.id;
    }
    span.tau1 = composed.duration_seconds();
    pieces->push_back(span);
    begins += g.length;
  }
  return composed;
}

}  // namespace

void MonotoneWarp::Build() {
  const size_t n = t.size();
  slope.assign(n, 0.0);
  if (n < 2) return;
  std::vector<double> d(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) d[i] = (tau[i + 1] - tau[i]) / (t[i + 1] - t[i]);
  slope[0] = d[0];
  slope[n - 1] = d[n - 2];
  for (size_t i = 1; i + 1 < n; ++i) {
    slope[i] = d[i - 1] * d[i] <= 0.0 ? 0.0 : (d[i - 1] + d[i]) / 2.0;
  }
  for (size_t i = 0; i + 1 < n; ++i) {
    if (d[i] == 0.0) {
      slope[i] = slope[i + 1] = 0.0;
      continue;
    }
    const double a = slope[i] / d[i], b = slope[i + 1] / d[i];
    const double h = std::hypot(a, b);
    if (h > 3.0) {
      slope[i] = 3.0 * a / h * d[i];
      slope[i + 1] = 3.0 * b / h * d[i];
    }
  }
}

double MonotoneWarp::At(double x) const {
  if (t.empty()) return 0.0;
  if (x <= t.front()) return tau.front();
  if (x >= t.back()) return tau.back() + slope.back() * (x - t.back());
  const size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin()) - 1;
  const double h = t[i + 1] - t[i], u = (x - t[i]) / h;
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * tau[i] + (u3 - 2 * u2 + u) * h * slope[i] +
         (-2 * u3 + 3 * u2) * tau[i + 1] + (u3 - u2) * h * slope[i + 1];
}

std::string Where(const RunContext& c, int stretch) {
  return "character '" + c.character.name + "' stretch " + std::to_string(stretch);
}

Status Prefixed(const Status& s, const std::string& where) {
  return Status(s.code(), where + ": " + s.message());
}

// A per-frame value of a run at clip time tau, linear between frames.
double AtTime(const std::vector<double>& values, double fps, double tau) {
  const double x = std::clamp(tau * fps, 0.0, static_cast<double>(values.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), values.size() - 1);
  const size_t j = std::min(i + 1, values.size() - 1);
  return values[i] + (values[j] - values[i]) * (x - static_cast<double>(i));
}

// The straight motion of one run: its stretches grouped by motion type and gait, each group
// fit to its length and time from one cycle chosen at its speed, joined by crossfades; the
// last fit corrected until the run ends within 2 cm of its length.
Result<StraightRun> BuildRun(RunContext& c, int first, int last, bool stops) {
  const CharacterSchedule& sched = c.schedule;
  const std::vector<SceneStretch>& path = c.character.path;
  StraightRun run;
  run.first = first;
  run.last = last;
  run.stops = stops;
  run.s_start = c.point_s[first];
  std::vector<Group> groups;
  // Stretches go together while their motion type and the gait its nearest cycle has at their
  // speed stay the same (a type may hold walks and runs: the sample library's locomotion).
  GaitClass previous_gait = GaitClass::kUnknown;
  for (int k = first; k <= last; ++k) {
    const GaitClass gait = GaitAt(c, path[k].motion, sched.stretches[k].speed);
    if (groups.empty() || path[k].motion != path[groups.back().last].motion ||
        gait != previous_gait) {
      groups.push_back({k, k});
    }
    groups.back().last = k;
    previous_gait = gait;
  }
  double run_length = 0.0;
  for (Group& g : groups) {
    const double s0 = c.point_s[g.first];
    const double s1 = g.last == last && !stops ? c.curve.length() : c.point_s[g.last + 1];
    g.length = s1 - s0;
    g.time = sched.stretches[g.last].arrive - sched.stretches[g.first].depart;
    if (g.last == last && !stops) {
      // The extension after a passed end point goes at the last stretch's speed.
      g.time +=
          (c.curve.length() - c.point_s[g.last + 1]) / std::max(sched.stretches[g.last].speed, 0.1);
    }
    g.speed = g.time > 0.0 ? g.length / g.time : sched.stretches[g.first].speed;
    auto chosen = ChooseCycle(c, path[g.first].motion, g.speed, g.first);
    if (!chosen.ok()) return chosen.status();
    g.cycle = *chosen;
    run_length += g.length;
  }
  const Skeleton& skeleton = *groups.front().cycle->cycle().skeleton;
  auto found = c.library.FeetOf(skeleton);
  if (!found.ok()) return Prefixed(found.status(), Where(c, first));
  const SkeletonFeet feet = *found;
  Clip composed;
  double adjust = 0.0;
  for (int round = 0; round < 3; ++round) {
    auto made = ComposeRun(c, groups, stops, adjust, skeleton, feet, &run.pieces);
    if (!made.ok()) return made.status();
    composed = std::move(made).value();
    if (groups.size() == 1) break;  // one fit ends where it was asked to
    const int carrier = FindMotionCarrier(skeleton, composed, feet.pelvis);
    const double error = run_length - TravelledAt(LiftCarrier(skeleton, composed, carrier),
                                                  composed.frame_count() - 1);
    if (std::abs(error) < 0.02) break;
    adjust += error;
  }
  run.carrier = FindMotionCarrier(skeleton, composed, feet.pelvis);
  run.reference = composed;
  run.reference.root_positions.resize(1);
  run.reference.rotations.resize(composed.joint_count);
  if (composed.has_translations()) run.reference.translations.resize(composed.joint_count);
  run.clip = LiftCarrier(skeleton, composed, run.carrier);
  run.skeleton = skeleton;
  MeasureTravel(&run);
  // The keys: the run leaves its first point when scheduled, passes its timed waypoints (and
  // those the job names) at their scheduled times and comes to rest when scheduled.
  const double depart = std::max(sched.stretches[first].depart, sched.start_moving);
  run.warp.t.push_back(depart);
  run.warp.tau.push_back(0.0);
  for (int k = first; k <= last; ++k) {
    const bool keyed =
        (k == last && stops) || path[k].arrive_at.has_value() ||
        std::find(c.keyed_waypoints.begin(), c.keyed_waypoints.end(), k) != c.keyed_waypoints.end();
    if (!keyed && k != last) continue;
    const double t = sched.stretches[k].arrive;
    const double tau = (k == last && stops) ? run.clip.duration_seconds()
                                            : TimeAtDistance(run, c.point_s[k + 1] - run.s_start);
    if (t > run.warp.t.back() + 1e-6 && tau > run.warp.tau.back() + 1e-6) {
      run.warp.t.push_back(t);
      run.warp.tau.push_back(tau);
    }
  }
  if (!stops) {  // on past the end point at the last pace, to the extension's end
    const size_t n = run.warp.t.size();
    const double rate = n >= 2 ? (run.warp.tau[n - 1] - run.warp.tau[n - 2]) /
                                     (run.warp.t[n - 1] - run.warp.t[n - 2])
                               : 1.0;
    const double rest = run.clip.duration_seconds() - run.warp.tau.back();
    if (rest > 1e-6 && rate > 0.0) {
      run.warp.t.push_back(run.warp.t.back() + rest / rate);
      run.warp.tau.push_back(run.clip.duration_seconds());
    }
  }
  run.warp.Build();
  return run;
}

}  // namespace motionkb
