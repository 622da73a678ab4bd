#include "query/plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "base/format.h"
#include "motion/clip_analysis.h"
#include "query/motion_quality.h"
#include "query/path_motion.h"
#include "query/scene_measures.h"

namespace motionkb {
namespace {

// After the last leave a stopping character stands this long, so that its rest is in the
// frames (the stop is judged over the last 0.5 s).
constexpr double kEndStanding = 1.0;

const CharacterPlan* Find(const std::vector<CharacterPlan>& plans, const std::string& name) {
  for (const CharacterPlan& p : plans) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

// The achieved time at a waypoint (the pelvis's closest approach), or -1 when unknown.
double Achieved(const std::vector<CharacterPlan>& plans, const WaypointRef& ref) {
  const CharacterPlan* p = Find(plans, ref.character);
  if (p == nullptr) return -1.0;
  for (const WaypointReport& w : p->waypoints) {
    if (w.waypoint == ref.waypoint) return w.achieved_time;
  }
  return -1.0;
}

// What each constraint achieved, measured on the frames, one line each.
std::vector<std::string> SyncResults(const Scene& scene, const std::vector<CharacterPlan>& plans,
                                     const std::vector<PairDistance>& pairs) {
  std::vector<std::string> out;
  for (size_t i = 0; i < scene.sync.size(); ++i) {
    const std::string at = "sync[" + std::to_string(i) + "]";
    if (const auto* together = std::get_if<ArriveTogether>(&scene.sync[i])) {
      double lo = 1e300, hi = -1e300;
      for (const WaypointRef& ref : together->waypoints) {
        const double t = Achieved(plans, ref);
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      out.push_back(at + " arrive_together: spread " + FormatFixed((hi - lo) * scene.fps, 2) +
                    " frames (" + FormatFixed(hi - lo, 3) + " s)");
    } else if (const auto* meet = std::get_if<Meet>(&scene.sync[i])) {
      double closest = -1.0;
      for (const PairDistance& p : pairs) {
        if ((p.a == meet->characters[0] && p.b == meet->characters[1]) ||
            (p.a == meet->characters[1] && p.b == meet->characters[0])) {
          closest = p.closest;
        }
      }
      // At rest: the distance of the last frames.
      const CharacterPlan* a = Find(plans, meet->characters[0]);
      const CharacterPlan* b = Find(plans, meet->characters[1]);
      double end_distance = -1.0;
      if (a && b && !a->states.empty() && !b->states.empty()) {
        end_distance = glm::length(a->states.back().position - b->states.back().position);
      }
      out.push_back(at + " meet: at rest " + FormatFixed(end_distance, 3) + " m apart (asked " +
                    FormatFixed(meet->distance, 3) + "), closest " + FormatFixed(closest, 3) +
                    " m");
    } else if (const auto* after = std::get_if<StartAfter>(&scene.sync[i])) {
      const double reached = Achieved(plans, after->after);
      const CharacterPlan* p = Find(plans, after->character);
      const double starts = p ? p->schedule.start_moving : -1.0;
      out.push_back(at + " start_after: " + after->character + " starts at " +
                    FormatFixed(starts, 3) + " s, " + after->after.character +
                    " reaches waypoint " + std::to_string(after->after.waypoint) + " at " +
                    FormatFixed(reached, 3) + " s");
    }
  }
  return out;
}

// The waypoints of `name` a sync constraint names: their scheduled times are what the sync
// solved, so the frames pass them then.
std::vector<int> SyncedWaypoints(const Scene& scene, const std::string& name) {
  std::vector<int> out;
  for (const SyncConstraint& constraint : scene.sync) {
    if (const auto* together = std::get_if<ArriveTogether>(&constraint)) {
      for (const WaypointRef& ref : together->waypoints) {
        if (ref.character == name) out.push_back(ref.waypoint);
      }
    } else if (const auto* after = std::get_if<StartAfter>(&constraint)) {
      if (after->after.character == name) out.push_back(after->after.waypoint);
    }
  }
  return out;
}

// The scene's frames: it ends a second after the last character stops (a double, unbounded).
double SceneFrames(const std::vector<CharacterSchedule>& schedules, double fps) {
  double end_time = 0.0;
  for (const CharacterSchedule& s : schedules) {
    if (!s.stretches.empty()) {
      end_time = std::max(end_time, s.stretches.back().leave + kEndStanding);
    }
  }
  return std::ceil(end_time * fps - 1e-9) + 1.0;
}

}  // namespace

Status PlanJob::Validate() const {
  if (scene == nullptr || library == nullptr || index == nullptr || output == nullptr) {
    return Status::InvalidArgument("planning needs a scene, a library, its index and an output");
  }
  return scene->Validate();
}

Status PlanJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  const size_t count = scene->characters.size();
  // What the library reaches per stretch; one look-up per (type, tags) of a character.
  std::vector<std::vector<MotionRange>> ranges(count);
  for (size_t c = 0; c < count; ++c) {
    const SceneCharacter& ch = scene->characters[c];
    // Keyed by the type and the speed the stretch asks, which may choose the gait class.
    std::map<std::pair<std::string, std::optional<double>>, MotionRange> seen;
    for (size_t s = 0; s < ch.path.size(); ++s) {
      const std::string& motion = ch.path[s].motion;
      const std::optional<double> speed = StretchSpeedHint(ch, s);
      const std::pair<std::string, std::optional<double>> key{motion, speed};
      auto it = seen.find(key);
      if (it == seen.end()) {
        auto range = FindMotionRange(*index, motion, ch.tags, speed);
        if (!range.ok()) {
          return Status(range.status().code(), "characters[" + std::to_string(c) + "].path[" +
                                                   std::to_string(s) +
                                                   "].motion: " + range.status().message());
        }
        it = seen.emplace(key, std::move(range).value()).first;
      }
      ranges[c].push_back(it->second);
    }
  }
  auto schedules = ScheduleScene(*scene, ranges);
  if (!schedules.ok()) return schedules.status();
  // Bounded before the sync, which samples every schedule at the scene's fps, and after it.
  MOTIONKB_RETURN_IF_ERROR(limits.CheckFrames(SceneFrames(*schedules, scene->fps), 1, "the scene"));
  MOTIONKB_RETURN_IF_ERROR(SynchronizeSchedules(*scene, ranges, &*schedules));
  // One frame count for every character. Checked as a double first: a far arrive_at must be
  // refused, not overflow the conversion.
  const double frame_count = SceneFrames(*schedules, scene->fps);
  MOTIONKB_RETURN_IF_ERROR(limits.CheckFrames(frame_count, 1, "the scene"));
  const int frames = static_cast<int>(frame_count);
  int64_t joints_so_far = 0;  // every character's clip counts against one request's samples

  PlanResult result;
  result.fps = scene->fps;
  for (size_t c = 0; c < count; ++c) {
    const SceneCharacter& ch = scene->characters[c];
    CharacterBake bake;
    PathBakeJob job;
    job.character = &ch;
    job.schedule = &(*schedules)[c];
    job.library = library;
    job.index = index;
    job.fps = scene->fps;
    job.frames = frames;
    job.limits = limits;
    job.output = &bake;
    job.keyed_waypoints = SyncedWaypoints(*scene, ch.name);
    MOTIONKB_RETURN_IF_ERROR(job.Run());
    joints_so_far += bake.skeleton.joint_count();
    MOTIONKB_RETURN_IF_ERROR(
        limits.CheckFrames(frame_count, joints_so_far, "the scene's characters (all together)"));
    CharacterPlan plan;
    plan.name = ch.name;
    plan.skeleton = std::move(bake.skeleton);
    plan.clip = std::move(bake.clip);
    plan.schedule = (*schedules)[c];
    plan.segments = std::move(bake.segments);
    plan.states = std::move(bake.states);
    plan.worst_source_skate_cm = bake.worst_source_contact_cm;
    for (std::string& w : bake.warnings) result.warnings.push_back(std::move(w));
    MOTIONKB_RETURN_IF_ERROR(MeasureCharacter(ch, scene->fps, &plan));
    // Foot skate per contact of the written frames, by their own analysis.
    auto feet = library->FeetOf(plan.skeleton);
    if (!feet.ok()) return feet.status();
    ClipAnalysis analysis;
    MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(plan.skeleton, plan.clip, *feet, {}, &analysis));
    auto skate = MeasureFootSkate(plan.skeleton, plan.clip, *feet, analysis);
    if (!skate.ok()) return skate.status();
    plan.skate = std::move(skate).value();
    // What a viewer sees, against the source cycles (equal weights: each played its stretch).
    auto body = MeasureBodyMotion(plan.skeleton, plan.clip, *feet);
    if (!body.ok()) return body.status();
    if (!bake.source_motions.empty()) {
      const std::vector<double> weights(bake.source_motions.size(),
                                        1.0 / static_cast<double>(bake.source_motions.size()));
      auto viewer = CompareToSources(plan.skeleton, *body, bake.source_motions, weights);
      if (!viewer.ok()) return viewer.status();
      plan.viewer = std::move(viewer).value();
      for (const std::string& w : plan.viewer.warnings) {
        result.warnings.push_back("character '" + ch.name + "': " + w);
      }
    }
    result.characters.push_back(std::move(plan));
  }
  auto pairs = MeasurePairs(result.characters, scene->fps);
  if (!pairs.ok()) return pairs.status();
  result.pairs = std::move(pairs).value();
  result.sync_errors = SyncResults(*scene, result.characters, result.pairs);
  *output = std::move(result);
  return Status::Ok();
}

}  // namespace motionkb
