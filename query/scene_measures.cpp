#include "query/scene_measures.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "base/angles.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/motion_carrier.h"

namespace motionkb {
namespace {

// The judge's thresholds (docs/scene.md, "Measures").
constexpr double kSmoothSeconds = 1.0;        // the pelvis averaged over this window for deviation
constexpr double kCornerAngle = 30.0 * kDeg;  // corners sharper than this are left out ...
constexpr double kCornerClearance = 1.0;      // ... within this many metres
constexpr double kEndClearance = 0.7;         // m: samples this near the first or last point too
constexpr double kRestSeconds = 0.5;          // at rest: over the last 0.5 s ...
constexpr double kRestSpeed = 0.1;            // ... slower than this (m/s) ...
constexpr double kRestDistance = 0.1;         // ... within this many metres of the last point

double DistanceToSegment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double f = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + f * ab));
}

double DistanceToPolyline(glm::dvec2 p, const std::vector<glm::dvec2>& line) {
  if (line.size() == 1) return glm::length(p - line[0]);
  double best = INFINITY;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    best = std::min(best, DistanceToSegment(p, line[i], line[i + 1]));
  }
  return best;
}

// The drawn polyline: the start, then each stretch's `to`. A meeting moves a character's last
// point (query/scene_timing.h): the schedule's points are used when they are the path's.
std::vector<glm::dvec2> DrawnPoints(const SceneCharacter& character, const CharacterPlan& plan) {
  if (plan.schedule.points.size() == character.path.size() + 1) return plan.schedule.points;
  std::vector<glm::dvec2> points = {character.from_state ? character.from_state->position
                                                         : character.start_position};
  for (const SceneStretch& s : character.path) points.push_back(s.to);
  return points;
}

// The interior points whose direction changes by more than kCornerAngle.
std::vector<glm::dvec2> SharpCorners(const std::vector<glm::dvec2>& line) {
  std::vector<glm::dvec2> corners;
  for (size_t i = 1; i + 1 < line.size(); ++i) {
    const glm::dvec2 in = line[i] - line[i - 1], out = line[i + 1] - line[i];
    if (glm::length(in) < 1e-9 || glm::length(out) < 1e-9) continue;
    const double cosine = glm::dot(in, out) / (glm::length(in) * glm::length(out));
    if (std::acos(std::clamp(cosine, -1.0, 1.0)) > kCornerAngle) corners.push_back(line[i]);
  }
  return corners;
}

// A centred moving average over `window` frames (odd), shortened at the clip's ends.
std::vector<glm::dvec2> Smoothed(const std::vector<glm::dvec2>& track, int half) {
  std::vector<glm::dvec2> out(track.size());
  std::vector<glm::dvec2> sum(track.size() + 1, glm::dvec2(0.0));
  for (size_t i = 0; i < track.size(); ++i) sum[i + 1] = sum[i] + track[i];
  const int n = static_cast<int>(track.size());
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - half), hi = std::min(n - 1, i + half);
    out[i] = (sum[hi + 1] - sum[lo]) / static_cast<double>(hi - lo + 1);
  }
  return out;
}

}  // namespace

Result<std::vector<glm::dvec2>> PelvisFloorTrack(const Skeleton& skeleton, const Clip& clip) {
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  // The feet's pelvis; a rig without detectable feet is followed by its motion carrier.
  int joint = DetectFeet(skeleton).pelvis;
  if (joint < 0) joint = FindMotionCarrier(skeleton, clip, -1);
  std::vector<glm::dvec2> track(clip.frame_count());
  for (int f = 0; f < clip.frame_count(); ++f) {
    const glm::vec3 p = CarrierWorld(skeleton, clip, f, joint).position;
    track[f] = {p.x, p.z};
  }
  return track;
}

Status MeasureCharacter(const SceneCharacter& character, double fps, CharacterPlan* plan) {
  if (plan == nullptr) return Status::InvalidArgument("no plan to measure");
  if (!(fps > 0.0) || std::abs(plan->clip.fps - fps) > 1e-6 * fps) {
    return Status::InvalidArgument(character.name + ": the clip is at " +
                                   std::to_string(plan->clip.fps) + " fps, the scene at " +
                                   std::to_string(fps));
  }
  auto measured = PelvisFloorTrack(plan->skeleton, plan->clip);
  if (!measured.ok()) return measured.status();
  const std::vector<glm::dvec2>& track = *measured;
  if (track.empty()) return Status::InvalidArgument(character.name + ": the clip has no frames");
  const std::vector<glm::dvec2> line = DrawnPoints(character, *plan);
  const int n = static_cast<int>(track.size());

  // Deviation: the smoothed pelvis against the polyline, away from sharp corners and the ends.
  const std::vector<glm::dvec2> smooth =
      Smoothed(track, static_cast<int>(std::lround(kSmoothSeconds * fps / 2.0)));
  const std::vector<glm::dvec2> corners = SharpCorners(line);
  double sum = 0.0, worst = 0.0;
  int samples = 0;
  for (const glm::dvec2& p : smooth) {
    if (glm::length(p - line.front()) <= kEndClearance) continue;
    if (glm::length(p - line.back()) <= kEndClearance) continue;
    const bool near_corner = std::any_of(corners.begin(), corners.end(), [&](glm::dvec2 c) {
      return glm::length(p - c) <= kCornerClearance;
    });
    if (near_corner) continue;
    const double d = DistanceToPolyline(p, line);
    sum += d;
    worst = std::max(worst, d);
    ++samples;
  }
  plan->mean_deviation = samples > 0 ? sum / samples : 0.0;
  plan->max_deviation = worst;

  // Waypoints in order: each one's closest approach at or after the previous one's.
  plan->waypoints.clear();
  int from = 0;
  for (size_t w = 0; w < character.path.size(); ++w) {
    const glm::dvec2 point = line[w + 1];
    int best = from;
    for (int f = from; f < n; ++f) {
      if (glm::length(track[f] - point) < glm::length(track[best] - point)) best = f;
    }
    WaypointReport report;
    report.waypoint = static_cast<int>(w);
    report.asked_time = character.path[w].arrive_at.value_or(-1.0);
    report.achieved_time = best / fps;
    report.closest_distance = glm::length(track[best] - point);
    plan->waypoints.push_back(report);
    from = best;
  }

  // At rest on the last point: the net move over the last 0.5 s, and the last frame's place.
  const int window = static_cast<int>(std::lround(kRestSeconds * fps));
  const bool long_enough = n > window;
  const double speed =
      long_enough ? glm::length(track[n - 1] - track[n - 1 - window]) / (window / fps) : INFINITY;
  plan->stopped =
      long_enough && speed < kRestSpeed && glm::length(track[n - 1] - line.back()) <= kRestDistance;
  return Status::Ok();
}

Result<std::vector<PairDistance>> MeasurePairs(std::span<const CharacterPlan> characters,
                                               double fps) {
  if (!(fps > 0.0)) return Status::InvalidArgument("fps must be positive");
  std::vector<std::vector<glm::dvec2>> tracks;
  for (const CharacterPlan& c : characters) {
    auto track = PelvisFloorTrack(c.skeleton, c.clip);
    if (!track.ok()) return Status(track.status().code(), c.name + ": " + track.status().message());
    if (track->empty()) return Status::InvalidArgument(c.name + ": the clip has no frames");
    tracks.push_back(std::move(track).value());
  }
  std::vector<PairDistance> pairs;
  for (size_t a = 0; a < tracks.size(); ++a) {
    for (size_t b = a + 1; b < tracks.size(); ++b) {
      // A character whose clip ends first stays where it ended.
      const size_t frames = std::max(tracks[a].size(), tracks[b].size());
      PairDistance pair{characters[a].name, characters[b].name, INFINITY, 0.0};
      for (size_t f = 0; f < frames; ++f) {
        const glm::dvec2 pa = tracks[a][std::min(f, tracks[a].size() - 1)];
        const glm::dvec2 pb = tracks[b][std::min(f, tracks[b].size() - 1)];
        const double d = glm::length(pa - pb);
        if (d < pair.closest) {
          pair.closest = d;
          pair.time = f / fps;
        }
      }
      pairs.push_back(pair);
    }
  }
  return pairs;
}

}  // namespace motionkb
