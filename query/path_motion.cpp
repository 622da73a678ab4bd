#include "query/path_motion.h"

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
#include "motion/forward_kinematics.h"
#include "motion/motion_carrier.h"
#include "motion/retarget.h"
#include "query/foot_planting.h"
#include "query/motion_quality.h"
#include "query/path_curve.h"
#include "query/path_run.h"
#include "query/pose.h"
#include "query/start_stop.h"
#include "query/step_control.h"
#include "query/synthesis.h"
#include "query/transition.h"

namespace motionkb {
namespace {

// A rest shorter than this is not used to turn or to change the standing pose.
constexpr double kShortestTurn = 0.3;
// The standing pose of one run becomes the next run's over at most this long.
constexpr double kStandBlendSeconds = 0.5;
// Corners sharper than this are warned of when the character does not rest there.
constexpr double kSharpestMovingTurn = 2.6179938779914944;  // 150 deg
// A contact is planted again when the path turns the body by more than this during it.
constexpr double kReplantTurn = 0.01;  // rad

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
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
Status PoseOf(const RunContext& c, const StraightRun& run, double tau,
              const double* heading_override, bool straight, Frame* out) {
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
  bool blending = false;  // one standing pose becoming the next run's
};

double TurnBetween(double from, double to, double u) {
  return from + HeadingDifference(from, to) * Smoothstep(u);
}

std::string Who(const SceneCharacter& character) { return "character '" + character.name + "'"; }

// The route the schedule walks (its corners rounded, any step aside), else the drawn points,
// as a curve with every remaining kink rounded; every path point found on it by its distance
// along (the stretches' lengths add up to it). stops[k]: the character rests at point k.
Status MakeRoute(const PathBakeJob& job, RunContext* c, std::vector<bool>* stops) {
  const SceneCharacter& character = *job.character;
  const CharacterSchedule& schedule = *job.schedule;
  const size_t n = character.path.size();
  const bool ends_stopped = character.end == SceneCharacter::End::kStop;
  const bool routed =
      schedule.route.size() >= 2 && schedule.route_distance.size() == schedule.route.size();
  std::vector<size_t> point_index(n + 1, 0);
  PathCurveRequest geometry;
  if (routed) {
    geometry.points = schedule.route;
    double along = 0.0;
    const std::vector<double>& d = schedule.route_distance;
    for (size_t k = 0; k < n; ++k) {
      along += schedule.stretches[k].length;
      const size_t hi =
          static_cast<size_t>(std::lower_bound(d.begin(), d.end(), along) - d.begin());
      size_t best = std::min(hi, d.size() - 1);
      if (best > 0 && std::abs(d[best - 1] - along) < std::abs(d[best] - along)) --best;
      point_index[k + 1] = std::max(best, point_index[k] + 1);
    }
    point_index[n] = geometry.points.size() - 1;
  } else {
    geometry.points = schedule.points;
    for (size_t k = 0; k <= n; ++k) point_index[k] = k;
  }
  const size_t route_points = geometry.points.size();
  geometry.stops.assign(route_points, false);
  geometry.timed.assign(route_points, false);
  stops->assign(n + 1, false);
  for (size_t k = 0; k < n; ++k) {
    (*stops)[k + 1] = schedule.stretches[k].stops || (k + 1 == n && ends_stopped);
    geometry.stops[point_index[k + 1]] = (*stops)[k + 1];
    geometry.timed[point_index[k + 1]] = character.path[k].arrive_at.has_value();
  }
  if (!ends_stopped) geometry.extend = 2.0 * std::max(schedule.stretches.back().speed, 0.5);
  // A sharp turn without a rest is taken by the moving root turning over a tight arc; beyond
  // kSharpestMovingTurn (or turning back) the body turns within a few frames: say so.
  for (size_t k = 1; k < n; ++k) {
    if ((*stops)[k]) continue;
    const glm::dvec2 in = schedule.points[k] - schedule.points[k - 1];
    const glm::dvec2 out = schedule.points[k + 1] - schedule.points[k];
    const double turn =
        std::abs(HeadingDifference(std::atan2(in.x, in.y), std::atan2(out.x, out.y)));
    if (turn > kSharpestMovingTurn) {
      c->warnings.push_back(Who(character) + ": waypoint " + std::to_string(k - 1) + " turns " +
                            std::to_string(static_cast<int>(std::lround(turn * 57.29578))) +
                            " deg without a rest; the body turns within a few frames there (give "
                            "it a wait to turn standing)");
    }
  }
  auto curve = BuildPathCurve(geometry);
  if (!curve.ok()) return Prefixed(curve.status(), Who(character));
  c->curve = std::move(curve).value();
  for (size_t k = 0; k <= n; ++k) c->point_s.push_back(c->curve.vertex_s[point_index[k]]);
  return Status::Ok();
}

// The runs (stretches between rests), all on the first run's skeleton.
Result<std::vector<StraightRun>> MakeRuns(RunContext& c, const std::vector<bool>& stops) {
  const size_t n = c.character.path.size();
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
  const Skeleton skeleton = runs.front().skeleton;
  for (StraightRun& run : runs) {
    if (run.skeleton.id != skeleton.id || run.clip.joint_count != skeleton.joint_count()) {
      // Another performer of the same rig: the run's frames are carried onto the first's.
      auto carried = CarryClipOnto(run.clip, run.skeleton, skeleton);
      if (!carried.ok()) return Prefixed(carried.status(), Who(c.character));
      run.clip = std::move(carried).value();
      run.skeleton = skeleton;
    }
  }
  return runs;
}

// Scratch poses of one frame.
struct FrameScratch {
  Frame a, b, mixed;
};

// The pose at scene time t (bent onto the route, or laid straight with `flat`), and what it
// shows. Before a run: standing (the start pose, or the previous run's end blending into this
// one's start), turning from the heading it arrived with to the one it leaves with (through
// `face`); in a run: its time warp; after the last: standing on the end point, turning to
// `face` (or the meeting's end_face) over a second.
Status PoseAtTime(const PathBakeJob& job, const RunContext& c, const std::vector<StraightRun>& runs,
                  double t, bool flat, FrameScratch* scratch, FrameSource* src) {
  const SceneCharacter& character = *job.character;
  size_t r = 0;
  while (r + 1 < runs.size() && t > runs[r].warp.t.back()) ++r;
  const StraightRun& run = runs[r];
  Frame& mixed = scratch->mixed;
  if (t < run.warp.t.front()) {
    const double leave_heading = c.curve.HeadingAt(run.s_start + 1e-4);
    if (r == 0) {
      const double first_depart = run.warp.t.front();
      const double window = std::min(1.0, first_depart);
      const double from = window >= kShortestTurn ? character.start_heading : leave_heading;
      const double u = window > 0.0 ? (t - (first_depart - window)) / window : 1.0;
      const double h = TurnBetween(from, leave_heading, u);
      MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, 0.0, &h, flat, &mixed));
      src->heading = h;
      return Status::Ok();
    }
    const StraightRun& prev = runs[r - 1];
    const double arrive = prev.warp.t.back(), depart = run.warp.t.front();
    const double arrive_heading = c.curve.HeadingAt(run.s_start - 1e-4);
    const std::optional<double>& face = character.path[prev.last].face;
    const double gap = depart - arrive, u = gap > 0.0 ? (t - arrive) / gap : 1.0;
    double h = 0.0;
    if (face) {
      h = u < 0.5 ? TurnBetween(arrive_heading, *face, 2.0 * u)
                  : TurnBetween(*face, leave_heading, 2.0 * u - 1.0);
    } else {
      h = TurnBetween(arrive_heading, leave_heading, u);
    }
    MOTIONKB_RETURN_IF_ERROR(PoseOf(c, prev, prev.clip.duration_seconds(), &h, flat, &scratch->a));
    MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, 0.0, &h, flat, &scratch->b));
    const double blend = std::min(kStandBlendSeconds, gap);
    const double w = blend > 0.0 ? Smoothstep((t - (depart - blend)) / blend) : 1.0;
    Mix(scratch->a, scratch->b, static_cast<float>(w), &mixed);
    src->heading = h;
    src->blending = w > 0.0 && w < 1.0;
    return Status::Ok();
  }
  if (t <= run.warp.t.back() || !run.stops) {
    src->run = static_cast<int>(r);
    src->tau = std::min(run.warp.At(t), run.clip.duration_seconds());
    MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, src->tau, nullptr, flat, &mixed));
    src->heading = mixed.heading;
    return Status::Ok();
  }
  const double arrive = run.warp.t.back();
  const double arrive_heading = c.curve.HeadingAt(c.point_s[run.last + 1] - 1e-4);
  const std::optional<double> face =
      job.schedule->end_face ? job.schedule->end_face : character.path[run.last].face;
  const double h = face ? TurnBetween(arrive_heading, *face, (t - arrive) / 1.0) : arrive_heading;
  MOTIONKB_RETURN_IF_ERROR(PoseOf(c, run, run.clip.duration_seconds(), &h, flat, &mixed));
  src->heading = h;
  return Status::Ok();
}

// Every frame, bent onto the route (`world`) and laid straight (`straight`, where the contacts
// are found), both lifted.
Status AssembleFrames(const PathBakeJob& job, const RunContext& c,
                      const std::vector<StraightRun>& runs, const Skeleton& skeleton, int count,
                      Clip* world, Clip* straight, std::vector<FrameSource>* sources) {
  for (Clip* clip : {world, straight}) {
    clip->fps = job.fps;
    clip->skeleton_id = skeleton.id;
    clip->joint_count = skeleton.joint_count();
    clip->root_positions.resize(count);
    clip->rotations.resize(static_cast<size_t>(count) * skeleton.joint_count());
    clip->translations.resize(static_cast<size_t>(count) * skeleton.joint_count());
  }
  sources->assign(count, FrameSource{});
  FrameScratch scratch;
  for (int f = 0; f < count; ++f) {
    for (const bool flat : {false, true}) {
      MOTIONKB_RETURN_IF_ERROR(
          PoseAtTime(job, c, runs, f / job.fps, flat, &scratch, &(*sources)[f]));
      Store(scratch.mixed, f, flat ? straight : world);
    }
  }
  return Status::Ok();
}

// The contacts of the straight motion (`analysis`), planted again in `world` where the route
// turned the body during them, or one standing pose became the next (the feet would slide
// from one stance to the other).
Status Replant(const Skeleton& skeleton, const SkeletonFeet& feet, const Clip& straight,
               const ClipAnalysis& analysis, const std::vector<FrameSource>& sources, Clip* world) {
  const int count = world->frame_count();
  std::vector<double> heading(count);
  for (int f = 0; f < count; ++f) {
    const glm::quat q =
        world->rotations[static_cast<size_t>(f) * world->joint_count] *
        glm::inverse(straight.rotations[static_cast<size_t>(f) * straight.joint_count]);
    const glm::vec3 z = q * glm::vec3(0, 0, 1);
    heading[f] = std::atan2(z.x, z.z);
  }
  std::vector<PlantContact> contacts;
  for (const FootContact& contact : analysis.contacts) {
    double turned = 0.0;
    for (int f = contact.first + 1; f <= contact.last; ++f) {
      turned += std::abs(HeadingDifference(heading[f - 1], heading[f]));
    }
    bool blending = false;
    for (int f = contact.first; f <= contact.last && !blending; ++f) blending = sources[f].blending;
    if (turned > kReplantTurn || blending) {
      contacts.push_back({contact.foot, contact.first, contact.last, -1, {}, {}});
    }
  }
  if (contacts.empty()) return Status::Ok();
  return PlantFeet(skeleton, feet, contacts, {}, world);
}

// A state every whole second and at the last frame, from the written frames (`track`: the
// pelvis on the floor) and what each frame shows; phases between the straight motion's left
// onsets.
std::vector<CharacterState> States(const PathBakeJob& job, const std::vector<StraightRun>& runs,
                                   const std::vector<FrameSource>& sources,
                                   const std::vector<glm::dvec2>& track,
                                   const ClipAnalysis& analysis) {
  const int count = static_cast<int>(track.size());
  const double fps = job.fps;
  std::vector<int> onsets;
  for (const FootContact& contact : analysis.contacts) {
    if (contact.foot == Side::kLeft && contact.step) onsets.push_back(contact.first);
  }
  std::sort(onsets.begin(), onsets.end());
  std::vector<int> state_frames;
  for (int f = 0; f < count; f += std::max(1, static_cast<int>(std::lround(fps)))) {
    state_frames.push_back(f);
  }
  if (state_frames.back() != count - 1) state_frames.push_back(count - 1);
  std::vector<CharacterState> out;
  for (int f : state_frames) {
    CharacterState s;
    s.time = f / fps;
    s.position = track[f];
    const int f0 = std::max(0, f - 1), f1 = std::min(count - 1, f + 1);
    if (f1 > f0) s.velocity = (track[f1] - track[f0]) * (fps / (f1 - f0));
    const FrameSource& src = sources[f];
    s.heading = src.heading;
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
        if (s.time > job.schedule->stretches[k].depart) s.stretch = k;
      }
      if (glm::length(s.velocity) < 0.05) s.motion = "stand";
    } else {
      for (size_t k = 0; k < job.schedule->stretches.size(); ++k) {
        if (s.time >= job.schedule->stretches[k].arrive) s.stretch = static_cast<int>(k);
      }
    }
    auto next = std::upper_bound(onsets.begin(), onsets.end(), f);
    if (next != onsets.end() && next != onsets.begin()) {
      const int o0 = *(next - 1), o1 = *next;
      s.phase = static_cast<double>(f - o0) / (o1 - o0);
    }
    out.push_back(s);
  }
  return out;
}

// Per run its pieces in output frames (the first and last frame showing them), the rests
// between as "stand".
std::vector<PlannedSegment> Segments(const SceneCharacter& character,
                                     const std::vector<StraightRun>& runs,
                                     const std::vector<FrameSource>& sources) {
  const int count = static_cast<int>(sources.size());
  const std::string stand = character.stand.value_or("stand");
  auto frame_of = [&](int run, double tau, bool last) {
    int found = -1;
    for (int f = 0; f < count; ++f) {
      if (sources[f].run != run) continue;
      if (!last && sources[f].tau >= tau - 1e-9) return f;
      if (last && sources[f].tau <= tau + 1e-9) found = f;
    }
    return found;
  };
  std::vector<PlannedSegment> out;
  int previous_end = -1;
  for (size_t r = 0; r < runs.size(); ++r) {
    for (const PieceSpan& piece : runs[r].pieces) {
      const int f0 = frame_of(static_cast<int>(r), piece.tau0, false);
      const int f1 = frame_of(static_cast<int>(r), piece.tau1, true);
      if (f0 < 0 || f1 < f0) continue;
      if (f0 > previous_end + 1)
        out.push_back({"stand", stand, previous_end + 1, f0 - 1, {}, {}, 0.0});
      out.push_back({piece.kind, piece.motion, f0, f1, {piece.clip_id}, {1.0}, piece.speed});
      previous_end = f1;
    }
  }
  if (previous_end + 1 < count)
    out.push_back({"stand", stand, previous_end + 1, count - 1, {}, {}, 0.0});
  return out;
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
    return Status::InvalidArgument(who + ": fps " + FormatFixed(fps, 3) + " is outside (0, 240]");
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
      return Status::InvalidArgument(
          who + " stretch " + std::to_string(k) + ": scheduled times are not increasing (depart " +
          FormatFixed(s.depart, 3) + ", arrive " + FormatFixed(s.arrive, 3) + ", leave " +
          FormatFixed(s.leave, 3) + ")");
    }
    previous = s.leave;
  }
  if (frames < 0) return Status::InvalidArgument(who + ": negative frame count");
  return Status::Ok();
}

Status PathBakeJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  RunContext c{*library, *index, limits, keyed_waypoints, *character, *schedule, {}, {}, {}, 0.0,
               0.0,      {},     {}};
  std::vector<bool> stops;
  MOTIONKB_RETURN_IF_ERROR(MakeRoute(*this, &c, &stops));
  auto made = MakeRuns(c, stops);
  if (!made.ok()) return made.status();
  const std::vector<StraightRun>& runs = *made;
  const Skeleton& skeleton = runs.front().skeleton;
  auto feet_found = library->FeetOf(skeleton);
  if (!feet_found.ok()) return Prefixed(feet_found.status(), Who(*character));
  const SkeletonFeet feet = *feet_found;

  // Frames: to the last leave, one more second standing when the character stops.
  const bool ends_stopped = character->end == SceneCharacter::End::kStop;
  const double end_time =
      schedule->stretches.back().leave +
      (ends_stopped ? 1.0 : runs.back().warp.t.back() - schedule->stretches.back().arrive);
  // Checked as a double before the conversion, so a far schedule is refused, not overflowed.
  const double wanted = frames > 0 ? frames : std::ceil(end_time * fps) + 1.0;
  MOTIONKB_RETURN_IF_ERROR(limits.CheckFrames(wanted, skeleton.joint_count(), Who(*character)));
  const int count = static_cast<int>(wanted);
  const double first_depart = runs.front().warp.t.front();
  if (std::abs(HeadingDifference(character->start_heading, c.curve.HeadingAt(0.0))) > 0.09 &&
      first_depart < kShortestTurn) {
    c.warnings.push_back(Who(*character) +
                         ": no time to turn from its start heading before it leaves; it starts "
                         "facing its first stretch");
  }
  if (character->from_state && glm::length(character->from_state->velocity) > 0.05) {
    c.warnings.push_back(Who(*character) +
                         ": starts from standing at its reported state's position, not from "
                         "the motion it reports (replanning continuity is not baked yet)");
  }
  Clip world, straight;
  std::vector<FrameSource> sources;
  MOTIONKB_RETURN_IF_ERROR(
      AssembleFrames(*this, c, runs, skeleton, count, &world, &straight, &sources));
  ClipAnalysis analysis;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, straight, feet, {}, &analysis));
  MOTIONKB_RETURN_IF_ERROR(Replant(skeleton, feet, straight, analysis, sources, &world));
  CharacterBake out;
  out.skeleton = skeleton;
  out.clip = std::move(world);
  out.clip.name = character->name;
  out.worst_source_skate_cm = c.worst_source_skate_cm;
  out.worst_source_contact_cm = c.worst_source_contact_cm;
  out.source_motions = std::move(c.source_motions);
  // Back onto the rig: the static joints above the carrier as the first run's fit had them.
  MOTIONKB_RETURN_IF_ERROR(
      LowerCarrier(skeleton, runs.front().reference, runs.front().carrier, &out.clip));
  std::vector<glm::dvec2> track(count);
  std::vector<JointTransform> all(static_cast<size_t>(count) * skeleton.joint_count());
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(skeleton, out.clip, all));
  for (int f = 0; f < count; ++f) {
    const glm::vec3 p = all[static_cast<size_t>(f) * skeleton.joint_count() + feet.pelvis].position;
    track[f] = glm::dvec2(p.x, p.z);
  }
  out.states = States(*this, runs, sources, track, analysis);
  out.segments = Segments(*character, runs, sources);
  out.warnings = std::move(c.warnings);
  *output = std::move(out);
  return Status::Ok();
}

}  // namespace motionkb
