#include "query/path_motion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/motion_carrier.h"
#include "motion/retarget.h"
#include "query/foot_planting.h"
#include "query/motion_quality.h"
#include "query/path_curve.h"
#include "query/pose.h"
#include "query/start_stop.h"
#include "query/step_control.h"
#include "query/synthesis.h"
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
// A rest shorter than this is not used to turn or to change the standing pose.
constexpr double kShortestTurn = 0.3;
// The standing pose of one run becomes the next run's over at most this long.
constexpr double kStandBlendSeconds = 0.5;
// A contact is planted again when the path turns the body by more than this during it.
constexpr double kReplantTurn = 0.01;  // rad

std::string Fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Monotone piecewise cubic (Fritsch-Carlson) through increasing (t, tau) keys: the time warp
// of a run, continuous in rate so that a waypoint passed on time does not jolt the pace.
struct MonotoneWarp {
  std::vector<double> t, tau, slope;

  void Build() {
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
  double At(double x) const {
    if (t.empty()) return 0.0;
    if (x <= t.front()) return tau.front();
    if (x >= t.back()) return tau.back() + slope.back() * (x - t.back());
    const size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin()) - 1;
    const double h = t[i + 1] - t[i], u = (x - t[i]) / h;
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * tau[i] + (u3 - 2 * u2 + u) * h * slope[i] +
           (-2 * u3 + 3 * u2) * tau[i + 1] + (u3 - u2) * h * slope[i + 1];
  }
};

// One library cycle chosen for a motion type at a speed, with the clip it lives in.
struct ChosenCycle {
  std::unique_ptr<LoadedCycles> loaded;
  WeightedSegment source;
  const PreparedCycle& cycle() const { return loaded->cycles.front(); }
  bool is_walk() const { return source.gait == GaitClass::kWalk; }
};

// One piece of a run's straight motion, for the report and the states.
struct PieceSpan {
  std::string kind, motion;
  double tau0 = 0.0, tau1 = 0.0;  // s of the run's clip
  int64_t clip_id = 0;
  double speed = 0.0;
};

// A run: the stretches first..last between two rests, as one straight clip (lifted onto its
// motion carrier) and the keys that time it. Its travel frame, per frame: the carrier's floor
// path smoothed over kTravelWindow (the sway of a step cancels), the distance along that path,
// its heading, and the raw carrier's offset from it along and across. Bending onto the scene's
// path maps this frame onto the path's, so a fit that drifts or a transition that kinks its
// travel by a few degrees still follows the path.
struct StraightRun {
  int first = 0, last = 0;
  bool stops = true;
  Skeleton skeleton;
  Clip clip;                    // lifted
  std::vector<double> along;    // per frame: m along the smoothed path, plus the raw offset along
  std::vector<double> lateral;  // m, the raw carrier's offset to the left of the smoothed path
  std::vector<double> travel;   // rad, the smoothed path's heading
  MonotoneWarp warp;            // scene time -> clip time
  std::vector<PieceSpan> pieces;
  double s_start = 0.0;  // arc length of the run's first point
  int carrier = 0;       // the motion carrier the clip was lifted from
  Clip reference;        // the unlifted fit's first frame: the static joints above the carrier
};

struct Context {
  const PathBakeJob& job;
  const SceneCharacter& character;
  const CharacterSchedule& schedule;
  PathCurve curve;
  std::vector<double> point_s;  // per path point (the start first): its arc length on `curve`
  std::vector<std::string> warnings;
  double worst_source_skate_cm = 0.0;
  double worst_source_contact_cm = 0.0;
  std::vector<std::unique_ptr<ChosenCycle>> cycles;  // every cycle used, alive to the end
};

std::string Where(const Context& c, int stretch) {
  return "character '" + c.character.name + "' stretch " + std::to_string(stretch);
}

Status Prefixed(const Status& s, const std::string& where) {
  return Status(s.code(), where + ": " + s.message());
}

// The nearest cycle of `motion` (with the character's tags) to `speed`; a speed outside what
// the library covers is clamped into it, with a warning (the time warp then makes up the pace).
Result<const ChosenCycle*> ChooseCycle(Context& c, const std::string& motion, double speed,
                                       int stretch) {
  SynthesisRequest request;
  request.types = {motion};
  request.tags = c.character.tags;
  request.speed = speed;
  request.max_sources = 1;
  Coverage coverage;
  auto chosen = ChooseSources(*c.job.index, request, &coverage);
  if (!chosen.ok() && chosen.status().code() == StatusCode::kFailedPrecondition &&
      coverage.cycles > 0) {
    request.speed = std::clamp(speed, coverage.speed_min, coverage.speed_max);
    c.warnings.push_back(Where(c, stretch) + ": " + motion + " covers " +
                         Fixed(coverage.speed_min, 2) + ".." + Fixed(coverage.speed_max, 2) +
                         " m/s; " + Fixed(speed, 2) + " m/s asked, the nearest cycle is retimed");
    chosen = ChooseSources(*c.job.index, request, &coverage);
  }
  if (!chosen.ok()) return Prefixed(chosen.status(), Where(c, stretch));
  auto loaded = LoadCycles(*c.job.library, *chosen);
  if (!loaded.ok()) return Prefixed(loaded.status(), Where(c, stretch));
  auto out = std::make_unique<ChosenCycle>();
  out->loaded = std::make_unique<LoadedCycles>(std::move(loaded).value());
  out->source = chosen->front();
  c.worst_source_skate_cm = std::max(c.worst_source_skate_cm, out->loaded->worst_source_skate_cm);
  for (const auto& source : out->loaded->sources) {
    auto feet = c.job.library->FeetOf(source->skeleton);
    if (!feet.ok()) return Prefixed(feet.status(), Where(c, stretch));
    auto skate = MeasureFootSkate(source->skeleton, source->clip, *feet, source->analysis);
    if (!skate.ok()) return Prefixed(skate.status(), Where(c, stretch));
    c.worst_source_contact_cm = std::max(c.worst_source_contact_cm, skate->max_cm);
  }
  c.cycles.push_back(std::move(out));
  return c.cycles.back().get();
}

// The gait of the cycle ChooseCycle would take (unknown when there is none: ChooseCycle then
// names the error).
GaitClass GaitAt(const Context& c, const std::string& motion, double speed) {
  SynthesisRequest request;
  request.types = {motion};
  request.tags = c.character.tags;
  request.speed = speed;
  request.max_sources = 1;
  Coverage coverage;
  auto chosen = ChooseSources(*c.job.index, request, &coverage);
  if (!chosen.ok() && coverage.cycles > 0) {
    request.speed = std::clamp(speed, coverage.speed_min, coverage.speed_max);
    chosen = ChooseSources(*c.job.index, request, &coverage);
  }
  return chosen.ok() && !chosen->empty() ? chosen->front().gait : GaitClass::kUnknown;
}

// One piece fit to a distance (and, when it can, a time): from and to standing for walks as
// asked, whole steps otherwise. A fit the time makes impossible is fit without it (the run's
// time warp keeps the timing).
Result<Clip> FitPiece(Context& c, const ChosenCycle& cycle, double distance, double time,
                      bool from_standing, bool to_standing, int stretch, PieceSpan* span) {
  StepRequest steps;
  steps.distance = distance;
  steps.hold_seconds = 0.0;
  steps.limits = c.job.limits;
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

// A per-frame value of a run at clip time tau, linear between frames.
double AtTime(const std::vector<double>& values, double fps, double tau) {
  const double x = std::clamp(tau * fps, 0.0, static_cast<double>(values.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), values.size() - 1);
  const size_t j = std::min(i + 1, values.size() - 1);
  return values[i] + (values[j] - values[i]) * (x - static_cast<double>(i));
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
Result<Clip> OntoSkeleton(Context& c, Clip piece, const ChosenCycle& cycle,
                          const Skeleton& skeleton, int stretch) {
  if (piece.skeleton_id == skeleton.id) return piece;
  auto carried = CarryClipOnto(piece, *cycle.cycle().skeleton, skeleton);
  if (!carried.ok()) return Prefixed(carried.status(), Where(c, stretch));
  return carried;
}

// The groups' fits joined into one clip (unlifted), each switch a phase-aligned crossfade at
// the left onset nearest where the next group begins. `last_adjust` (m) lengthens the last
// group's fit: the crossfades move where the fits begin, and the last must end on its point.
Result<Clip> ComposeRun(Context& c, const std::vector<Group>& groups, bool stops,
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
      return Status::InvalidArgument(Where(c, g.first) + ": " + Fixed(g.length, 2) +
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

// The straight motion of one run: its stretches grouped by motion type and gait, each group
// fit to its length and time from one cycle chosen at its speed, joined by crossfades; the
// last fit corrected until the run ends within 2 cm of its length.
Result<StraightRun> BuildRun(Context& c, int first, int last, bool stops) {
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
  auto found = c.job.library->FeetOf(skeleton);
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
    const bool keyed = (k == last && stops) || path[k].arrive_at.has_value() ||
                       std::find(c.job.keyed_waypoints.begin(), c.job.keyed_waypoints.end(), k) !=
                           c.job.keyed_waypoints.end();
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

// A posed frame in world space: the lifted root (joint 0 = carrier) and the local values.
struct Frame {
  glm::vec3 root{0.0f};
  double heading = 0.0;  // the body's heading the frame was turned to
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
};

// A run's pose at clip time tau, bent onto the path (or, with `straight`, laid along +Z at its
// arc length, the frames the contacts are found on). heading_override: the body's heading
// instead of the path's (turning while at rest).
Status PoseOf(const Context& c, const StraightRun& run, double tau, const double* heading_override,
              bool straight, Frame* out) {
  const int joints = run.clip.joint_count;
  out->rotations.resize(joints);
  out->translations.resize(joints);
  PoseSpan span{&out->root, out->rotations, out->translations};
  MOTIONKB_RETURN_IF_ERROR(SamplePose(run.clip, run.skeleton, tau, TimeWrap::kClamp, span));
  const double fps = run.clip.fps;
  const double s = run.s_start + AtTime(run.along, fps, tau);
  const double lateral = AtTime(run.lateral, fps, tau);
  const double travel = AtTime(run.travel, fps, tau);
  const double heading = heading_override ? *heading_override : c.curve.HeadingAt(s);
  out->heading = heading;
  const glm::dvec2 at = straight ? glm::dvec2(0.0, s) : c.curve.At(s);
  const double h = straight ? 0.0 : heading;
  // The body turned from its travel frame's heading onto the path's, the sway kept sideways.
  const glm::quat onto = glm::angleAxis(static_cast<float>(h - travel), glm::vec3(0, 1, 0));
  const double side_x = lateral * std::cos(h), side_z = -lateral * std::sin(h);
  out->root =
      glm::vec3(static_cast<float>(at.x + side_x), out->root.y, static_cast<float>(at.y + side_z));
  out->rotations[0] = glm::normalize(onto * out->rotations[0]);
  out->translations[0] = out->root;
  return Status::Ok();
}

void Mix(const Frame& a, const Frame& b, float w, Frame* out) {
  out->root = glm::mix(a.root, b.root, w);
  out->heading = a.heading;
  out->rotations.resize(a.rotations.size());
  out->translations.resize(a.translations.size());
  for (size_t j = 0; j < a.rotations.size(); ++j) {
    out->rotations[j] = FastSlerp(a.rotations[j], b.rotations[j], w);
    out->translations[j] = glm::mix(a.translations[j], b.translations[j], w);
  }
}

void Store(const Frame& f, int frame, Clip* clip) {
  const size_t j0 = static_cast<size_t>(frame) * clip->joint_count;
  clip->root_positions[frame] = f.root;
  for (int j = 0; j < clip->joint_count; ++j) {
    clip->rotations[j0 + j] = f.rotations[j];
    clip->translations[j0 + j] = j == 0 ? glm::vec3(0.0f) : f.translations[j];
  }
}

// What a frame shows, for the states and the report.
struct FrameSource {
  int run = -1;      // -1: not moving
  double tau = 0.0;  // clip time of that run
  double heading = 0.0;
};

double TurnBetween(double from, double to, double u) {
  return from + HeadingDifference(from, to) * Smoothstep(u);
}

}  // namespace

Status PathBakeJob::Validate() const {
  const std::string who = character ? "character '" + character->name + "'" : "character";
  if (character == nullptr || schedule == nullptr || library == nullptr || index == nullptr ||
      output == nullptr) {
    return Status::InvalidArgument(who +
                                   ": baking needs the character, its schedule, the library, "
                                   "its index and an output");
  }
  if (!(fps > 0.0 && fps <= 240.0)) {
    return Status::InvalidArgument(who + ": fps " + Fixed(fps, 3) + " is outside (0, 240]");
  }
  if (character->path.empty() || schedule->stretches.size() != character->path.size() ||
      schedule->points.size() != character->path.size() + 1) {
    return Status::InvalidArgument(who + ": the schedule does not match the path (" +
                                   std::to_string(schedule->stretches.size()) + " stretches for " +
                                   std::to_string(character->path.size()) + ")");
  }
  double previous = schedule->start_moving;
  if (!std::isfinite(previous))
    return Status::InvalidArgument(who + ": start_moving is not finite");
  for (size_t k = 0; k < schedule->stretches.size(); ++k) {
    const StretchSchedule& s = schedule->stretches[k];
    if (!std::isfinite(s.depart) || !std::isfinite(s.arrive) || !std::isfinite(s.leave) ||
        s.arrive <= s.depart || s.leave < s.arrive || s.depart < previous - 1e-9) {
      return Status::InvalidArgument(who + " stretch " + std::to_string(k) +
                                     ": scheduled times are not increasing (depart " +
                                     Fixed(s.depart, 3) + ", arrive " + Fixed(s.arrive, 3) +
                                     ", leave " + Fixed(s.leave, 3) + ")");
    }
    previous = s.leave;
  }
  if (frames < 0) return Status::InvalidArgument(who + ": negative frame count");
  return Status::Ok();
}

Status PathBakeJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  Context c{*this, *character, *schedule, {}, {}, {}, 0.0, 0.0, {}};
  const size_t n = character->path.size();
  const bool ends_stopped = character->end == SceneCharacter::End::kStop;
  // The route the schedule walks (its corners rounded, any step aside), else the drawn points;
  // every path point found on it by its distance along (the stretches' lengths add up to it).
  const bool routed =
      schedule->route.size() >= 2 && schedule->route_distance.size() == schedule->route.size();
  std::vector<size_t> point_index(n + 1, 0);
  PathCurveRequest geometry;
  if (routed) {
    geometry.points = schedule->route;
    double along = 0.0;
    const std::vector<double>& d = schedule->route_distance;
    for (size_t k = 0; k < n; ++k) {
      along += schedule->stretches[k].length;
      const size_t hi =
          static_cast<size_t>(std::lower_bound(d.begin(), d.end(), along) - d.begin());
      size_t best = std::min(hi, d.size() - 1);
      if (best > 0 && std::abs(d[best - 1] - along) < std::abs(d[best] - along)) --best;
      point_index[k + 1] = std::max(best, point_index[k] + 1);
    }
    point_index[n] = geometry.points.size() - 1;
  } else {
    geometry.points = schedule->points;
    for (size_t k = 0; k <= n; ++k) point_index[k] = k;
  }
  const size_t route_points = geometry.points.size();
  geometry.stops.assign(route_points, false);
  geometry.timed.assign(route_points, false);
  std::vector<bool> stops(n + 1, false);
  for (size_t k = 0; k < n; ++k) {
    stops[k + 1] = schedule->stretches[k].stops || (k + 1 == n && ends_stopped);
    geometry.stops[point_index[k + 1]] = stops[k + 1];
    geometry.timed[point_index[k + 1]] = character->path[k].arrive_at.has_value();
  }
  if (!ends_stopped) geometry.extend = 2.0 * std::max(schedule->stretches.back().speed, 0.5);
  auto curve = BuildPathCurve(geometry);
  if (!curve.ok()) return Prefixed(curve.status(), "character '" + character->name + "'");
  c.curve = std::move(curve).value();
  for (size_t k = 0; k <= n; ++k) c.point_s.push_back(c.curve.vertex_s[point_index[k]]);

  // The runs: stretches between rests.
  std::vector<StraightRun> runs;
  for (size_t k = 0, first = 0; k < n; ++k) {
    const bool rest = stops[k + 1];
    if (rest || k + 1 == n) {
      auto run = BuildRun(c, static_cast<int>(first), static_cast<int>(k), rest);
      if (!run.ok()) return run.status();
      runs.push_back(std::move(run).value());
      first = k + 1;
    }
  }
  const Skeleton& skeleton = runs.front().skeleton;
  for (StraightRun& run : runs) {
    if (run.skeleton.id != skeleton.id || run.clip.joint_count != skeleton.joint_count()) {
      // Another performer of the same rig: the run's frames are carried onto the first's.
      auto carried = CarryClipOnto(run.clip, run.skeleton, skeleton);
      if (!carried.ok()) return Prefixed(carried.status(), "character '" + character->name + "'");
      run.clip = std::move(carried).value();
      run.skeleton = skeleton;
    }
  }
  auto feet_found = library->FeetOf(skeleton);
  if (!feet_found.ok()) return Prefixed(feet_found.status(), "character '" + character->name + "'");
  const SkeletonFeet feet = *feet_found;

  // Frames: to the last leave, one more second standing when the character stops.
  const double last_leave = schedule->stretches.back().leave;
  const double end_time =
      last_leave +
      (ends_stopped ? 1.0 : runs.back().warp.t.back() - schedule->stretches.back().arrive);
  const int count = frames > 0 ? frames : static_cast<int>(std::ceil(end_time * fps)) + 1;
  MOTIONKB_RETURN_IF_ERROR(
      limits.CheckFrames(count, skeleton.joint_count(), "character '" + character->name + "'"));

  Clip world, straight;
  for (Clip* clip : {&world, &straight}) {
    clip->fps = fps;
    clip->skeleton_id = skeleton.id;
    clip->joint_count = skeleton.joint_count();
    clip->root_positions.resize(count);
    clip->rotations.resize(static_cast<size_t>(count) * skeleton.joint_count());
    clip->translations.resize(static_cast<size_t>(count) * skeleton.joint_count());
  }
  std::vector<FrameSource> sources(count);
  // Headings of the rests: the body turns, standing, from the heading it arrives with to the one
  // it leaves with (or to `face` and then on).
  const double start_path_heading = c.curve.HeadingAt(0.0);
  const double first_depart = runs.front().warp.t.front();
  if (std::abs(HeadingDifference(character->start_heading, start_path_heading)) > 0.09 &&
      first_depart < kShortestTurn) {
    c.warnings.push_back("character '" + character->name +
                         "': no time to turn from its start heading before it leaves; it starts "
                         "facing its first stretch");
  }
  if (character->from_state && glm::length(character->from_state->velocity) > 0.05) {
    c.warnings.push_back("character '" + character->name +
                         "': starts from standing at its reported state's position, not from "
                         "the motion it reports (replanning continuity is not baked yet)");
  }
  Frame a, b, mixed;
  for (int f = 0; f < count; ++f) {
    const double t = f / fps;
    FrameSource& src = sources[f];
    size_t r = 0;
    while (r + 1 < runs.size() && t > runs[r].warp.t.back()) ++r;
    const StraightRun& run = runs[r];
    for (int pass = 0; pass < 2; ++pass) {
      const bool flat = pass == 1;
      if (t < run.warp.t.front()) {
        // Before the run: standing (the start pose, or the previous run's end turning into
        // this one's start).
        const double leave_heading = c.curve.HeadingAt(run.s_start + 1e-4);
        if (r == 0) {
          const double window = std::min(1.0, first_depart);
          const double from = window >= kShortestTurn ? character->start_heading : leave_heading;
          const double u = window > 0.0 ? (t - (first_depart - window)) / window : 1.0;
          const double h = TurnBetween(from, leave_heading, u);
          MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, 0.0, &h, flat, &mixed));
          src.heading = h;
        } else {
          const StraightRun& prev = runs[r - 1];
          const double arrive = prev.warp.t.back(), depart = run.warp.t.front();
          const double arrive_heading = c.curve.HeadingAt(run.s_start - 1e-4);
          const std::optional<double>& face = character->path[prev.last].face;
          const double gap = depart - arrive, u = gap > 0.0 ? (t - arrive) / gap : 1.0;
          double h = 0.0;
          if (face) {
            h = u < 0.5 ? TurnBetween(arrive_heading, *face, 2.0 * u)
                        : TurnBetween(*face, leave_heading, 2.0 * u - 1.0);
          } else {
            h = TurnBetween(arrive_heading, leave_heading, u);
          }
          MOTIONKB_RETURN_IF_ERROR(PoseOf(c, prev, prev.clip.duration_seconds(), &h, flat, &a));
          MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, 0.0, &h, flat, &b));
          const double blend = std::min(kStandBlendSeconds, gap);
          const double w = blend > 0.0 ? Smoothstep((t - (depart - blend)) / blend) : 1.0;
          Mix(a, b, static_cast<float>(w), &mixed);
          src.heading = h;
        }
      } else if (t <= run.warp.t.back() || !run.stops) {
        src.run = static_cast<int>(r);
        src.tau = std::min(run.warp.At(t), run.clip.duration_seconds());
        MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, src.tau, nullptr, flat, &mixed));
        src.heading = mixed.heading;
      } else {
        // After the last run: standing on the end point, turned to `face` over a second.
        const double arrive = run.warp.t.back();
        const double arrive_heading = c.curve.HeadingAt(c.point_s[run.last + 1] - 1e-4);
        const std::optional<double> face =
            schedule->end_face ? schedule->end_face : character->path[run.last].face;
        const double h =
            face ? TurnBetween(arrive_heading, *face, (t - arrive) / 1.0) : arrive_heading;
        MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, run.clip.duration_seconds(), &h, flat, &mixed));
        src.heading = h;
      }
      Store(mixed, f, flat ? &straight : &world);
    }
  }

  // The contacts of the straight motion, planted again where the path turned the body.
  {
    ClipAnalysis analysis;
    MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, straight, feet, {}, &analysis));
    std::vector<PlantContact> contacts;
    std::vector<double> heading(count);
    for (int f = 0; f < count; ++f) {
      const glm::quat q =
          world.rotations[static_cast<size_t>(f) * world.joint_count] *
          glm::inverse(straight.rotations[static_cast<size_t>(f) * straight.joint_count]);
      const glm::vec3 z = q * glm::vec3(0, 0, 1);
      heading[f] = std::atan2(z.x, z.z);
    }
    for (const FootContact& contact : analysis.contacts) {
      double turned = 0.0;
      for (int f = contact.first + 1; f <= contact.last; ++f) {
        turned += std::abs(HeadingDifference(heading[f - 1], heading[f]));
      }
      if (turned > kReplantTurn)
        contacts.push_back({contact.foot, contact.first, contact.last, -1, {}, {}});
    }
    if (!contacts.empty())
      MOTIONKB_RETURN_IF_ERROR(PlantFeet(skeleton, feet, contacts, {}, &world));
    // Phases from the straight motion's left onsets (linear between them).
    std::vector<int> onsets;
    for (const FootContact& contact : analysis.contacts) {
      if (contact.foot == Side::kLeft && contact.step) onsets.push_back(contact.first);
    }
    std::sort(onsets.begin(), onsets.end());
    CharacterBake out;
    out.skeleton = skeleton;
    out.clip = std::move(world);
    out.clip.name = character->name;
    out.worst_source_skate_cm = c.worst_source_skate_cm;
    out.worst_source_contact_cm = c.worst_source_contact_cm;
    // Back onto the rig: the static joints above the carrier as the first run's fit had them.
    MOTIONKB_RETURN_IF_ERROR(
        LowerCarrier(skeleton, runs.front().reference, runs.front().carrier, &out.clip));
    // States: every whole second and the last frame.
    std::vector<glm::dvec2> track(count);
    {
      std::vector<JointTransform> all(static_cast<size_t>(count) * skeleton.joint_count());
      MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(skeleton, out.clip, all));
      for (int f = 0; f < count; ++f) {
        const glm::vec3 p =
            all[static_cast<size_t>(f) * skeleton.joint_count() + feet.pelvis].position;
        track[f] = glm::dvec2(p.x, p.z);
      }
    }
    std::vector<int> state_frames;
    for (int f = 0; f < count; f += static_cast<int>(std::lround(fps))) state_frames.push_back(f);
    if (state_frames.back() != count - 1) state_frames.push_back(count - 1);
    for (int f : state_frames) {
      CharacterState s;
      s.time = f / fps;
      s.position = track[f];
      const int f0 = std::max(0, f - 1), f1 = std::min(count - 1, f + 1);
      if (f1 > f0) s.velocity = (track[f1] - track[f0]) * (fps / (f1 - f0));
      s.heading = sources[f].heading;
      const FrameSource& src = sources[f];
      s.motion = "stand";
      if (src.run >= 0) {
        const StraightRun& run = runs[src.run];
        for (const PieceSpan& piece : run.pieces) {
          if (src.tau >= piece.tau0 - 1e-9 && src.tau <= piece.tau1 + 1e-9) {
            s.motion = piece.motion;
            s.clip_id = piece.clip_id;
            break;
          }
        }
        s.stretch = run.first;
        for (int k = run.first; k <= run.last; ++k) {
          if (s.time > schedule->stretches[k].depart) s.stretch = k;
        }
        if (glm::length(s.velocity) < 0.05) s.motion = "stand";
      } else {
        for (size_t k = 0; k < n; ++k) {
          if (s.time >= schedule->stretches[k].arrive) s.stretch = static_cast<int>(k);
        }
      }
      auto next = std::upper_bound(onsets.begin(), onsets.end(), f);
      if (next != onsets.end() && next != onsets.begin()) {
        const int o0 = *(next - 1), o1 = *next;
        s.phase = static_cast<double>(f - o0) / (o1 - o0);
      }
      out.states.push_back(s);
    }
    // Segments: per run, its pieces in output frames (the first and last frame showing them),
    // and the rests between as "stand".
    auto frame_of = [&](int run, double tau, bool last) {
      int found = -1;
      for (int f = 0; f < count; ++f) {
        if (sources[f].run != run) continue;
        if (!last && sources[f].tau >= tau - 1e-9) return f;
        if (last && sources[f].tau <= tau + 1e-9) found = f;
      }
      return found;
    };
    int previous_end = -1;
    for (size_t r = 0; r < runs.size(); ++r) {
      for (const PieceSpan& piece : runs[r].pieces) {
        const int f0 = frame_of(static_cast<int>(r), piece.tau0, false);
        const int f1 = frame_of(static_cast<int>(r), piece.tau1, true);
        if (f0 < 0 || f1 < f0) continue;
        if (f0 > previous_end + 1) {
          out.segments.push_back({"stand",
                                  character->stand.value_or("stand"),
                                  previous_end + 1,
                                  f0 - 1,
                                  {piece.clip_id},
                                  {1.0},
                                  0.0});
        }
        out.segments.push_back(
            {piece.kind, piece.motion, f0, f1, {piece.clip_id}, {1.0}, piece.speed});
        previous_end = f1;
      }
    }
    if (previous_end + 1 < count) {
      out.segments.push_back(
          {"stand", character->stand.value_or("stand"), previous_end + 1, count - 1, {}, {}, 0.0});
    }
    out.warnings = std::move(c.warnings);
    *output = std::move(out);
  }
  return Status::Ok();
}

}  // namespace motionkb
