#include "query/scene_timing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "base/angles.h"
#include "base/format.h"
#include "base/statistics.h"
#include "query/search.h"

namespace motionkb {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Corner cutting (docs/scene.md, "Corners"): how far the rounded route may pass from a point.
constexpr double kMaxCut = 0.3;       // m
constexpr double kMaxTimedCut = 0.1;  // m, at a timed waypoint: the judge asks 0.15 m there
constexpr double kArcPiece = 5.0 * kDeg;
// Relative slack when a time or speed is compared with a bound: the bounds are float32 facts,
// and a value equal to one of them as printed must count as inside.
constexpr double kBoundSlack = 1e-6;
// An asked speed this close (relative) to the cycles' range is taken: a user asking 2.9 m/s of
// a run measured at 2.9000144 means that run, and the bake's fit retimes by far more (10%).
constexpr double kAskedSpeedTolerance = 0.01;

std::string DescribeTags(const std::vector<TagFilter>& tags) {
  std::string text;
  for (const TagFilter& tag : tags) {
    text += (text.empty() ? "" : " ") + tag.key + (tag.value ? "=" + *tag.value : "");
  }
  return text;
}

// The speeds a stretch may take: its type's cycles'.
struct SpeedBounds {
  double lo = 0.0, hi = kInf;
};
SpeedBounds BoundsOf(const MotionRange& range) { return {range.min_speed, range.max_speed}; }

// The route of one character: the points with rounded corners, and where along it each point
// (its arc's middle) lies.
struct Route {
  std::vector<glm::dvec2> points;
  std::vector<double> distance;     // along `points`
  std::vector<double> point_at;     // per path point (start included): distance along
  std::vector<double> radius, cut;  // per path point: the corner's arc (0: none)
};

void Append(Route& route, glm::dvec2 p) {
  if (!route.points.empty()) {
    const double step = glm::length(p - route.points.back());
    if (step < 1e-12) return;
    route.distance.push_back(route.distance.back() + step);
  } else {
    route.distance.push_back(0.0);
  }
  route.points.push_back(p);
}

// Rounds the corner at pts[i] with an arc tangent to both stretches. The radius is the one the
// library's turn rate allows at the stretch speed (v / max turn rate), tightened so that the
// arc passes at most `max_cut` from the point and uses at most half of either stretch.
void RoundCorner(const std::vector<glm::dvec2>& pts, size_t i, double speed, double turn_rate,
                 double max_cut, Route& route) {
  const glm::dvec2 in = pts[i] - pts[i - 1], out = pts[i + 1] - pts[i];
  const double len_in = glm::length(in), len_out = glm::length(out);
  const glm::dvec2 u_in = in / len_in, u_out = out / len_out;
  const double theta = std::acos(std::clamp(glm::dot(u_in, u_out), -1.0, 1.0));
  const double half = theta / 2.0;
  if (theta < 1e-6 || std::cos(half) < 1e-9) {  // straight on, or a reversal: no arc
    Append(route, pts[i]);
    route.point_at.push_back(route.distance.back());
    route.radius.push_back(0.0);
    route.cut.push_back(0.0);
    return;
  }
  const double c = std::cos(half);
  double r = turn_rate > 0.0 ? speed / turn_rate : kInf;
  r = std::min(r, max_cut * c / (1.0 - c));  // cut = r (1 / cos(half) - 1)
  r = std::min(r, 0.5 * std::min(len_in, len_out) / std::tan(half));
  const double t = r * std::tan(half);
  const glm::dvec2 a = pts[i] - t * u_in, b = pts[i] + t * u_out;
  glm::dvec2 normal(-u_in.y, u_in.x);
  if (glm::dot(normal, u_out) < 0.0) normal = -normal;
  const glm::dvec2 centre = a + r * normal;
  const double a0 = std::atan2(a.y - centre.y, a.x - centre.x);
  const double sweep = WrapAngle(std::atan2(b.y - centre.y, b.x - centre.x) - a0);
  int pieces = static_cast<int>(std::ceil(std::abs(sweep) / kArcPiece));
  pieces += pieces % 2;  // even, so that the middle is a route point
  for (int k = 0; k <= pieces; ++k) {
    const double phi = a0 + sweep * k / pieces;
    Append(route, centre + r * glm::dvec2(std::cos(phi), std::sin(phi)));
    if (k == pieces / 2) route.point_at.push_back(route.distance.back());
  }
  route.radius.push_back(r);
  route.cut.push_back(r * (1.0 / c - 1.0));
}

// `speeds[s]`: the speed assumed for stretch s when sizing the corner arcs.
Route MakeRoute(const SceneCharacter& ch, const std::vector<glm::dvec2>& pts,
                const std::vector<MotionRange>& ranges, const std::vector<double>& speeds,
                const std::vector<bool>& may_wait) {
  Route route;
  Append(route, pts[0]);
  route.point_at.push_back(0.0);
  route.radius.push_back(0.0);
  route.cut.push_back(0.0);
  for (size_t i = 1; i + 1 < pts.size(); ++i) {
    const SceneStretch& in = ch.path[i - 1];
    if (in.wait > 0.0 || (i - 1 < may_wait.size() && may_wait[i - 1])) {
      // It stops there (or may): it turns standing, the route goes through the point.
      Append(route, pts[i]);
      route.point_at.push_back(route.distance.back());
      route.radius.push_back(0.0);
      route.cut.push_back(0.0);
      continue;
    }
    const double speed = std::min(speeds[i - 1], speeds[i]);
    const double turn = std::min(ranges[i - 1].max_turn_rate, ranges[i].max_turn_rate);
    RoundCorner(pts, i, speed, turn, in.arrive_at ? kMaxTimedCut : kMaxCut, route);
  }
  Append(route, pts.back());
  route.point_at.push_back(route.distance.back());
  route.radius.push_back(0.0);
  route.cut.push_back(0.0);
  return route;
}

// The motion types of stretches [first, last], as a message names them ("walk", "walk and run").
std::string TypesOf(const SceneCharacter& ch, size_t first, size_t last) {
  std::vector<std::string> names;
  for (size_t s = first; s <= last; ++s) {
    if (std::find(names.begin(), names.end(), ch.path[s].motion) == names.end()) {
      names.push_back(ch.path[s].motion);
    }
  }
  std::string text;
  for (size_t k = 0; k < names.size(); ++k) {
    text += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + names[k];
  }
  return text;
}

// The one speed v such that the free stretches, each at v clamped to its bounds, take `time`
// in all: the stretches share the time in proportion to length where their bounds allow.
// Requires sum(L / hi) <= time <= sum(L / lo).
double SolveSharedSpeed(const std::vector<double>& lengths, const std::vector<SpeedBounds>& bounds,
                        double time) {
  auto time_at = [&](double v) {
    double total = 0.0;
    for (size_t k = 0; k < lengths.size(); ++k) {
      total += lengths[k] / std::clamp(v, bounds[k].lo, bounds[k].hi);
    }
    return total;
  };
  double lo = kInf, hi = 0.0;
  for (const SpeedBounds& b : bounds) {
    lo = std::min(lo, b.lo);
    hi = std::max(hi, b.hi);
  }
  lo = std::max(lo, 1e-9);
  for (int k = 0; k < 200 && hi - lo > 1e-12 * hi; ++k) {  // time_at falls as v grows
    const double mid = 0.5 * (lo + hi);
    (time_at(mid) > time ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Whether the character may stand and wait at point k (-1: the start) to be on time: where it
// is at rest anyway (the start, unless it starts from a moving state; a wait) or where the sync
// allows it.
bool MayRest(const SceneCharacter& ch, const std::vector<bool>& may_wait, bool from_moving, int k) {
  if (k < 0) return !from_moving;
  return ch.path[k].wait > 0.0 || (static_cast<size_t>(k) < may_wait.size() && may_wait[k]);
}

// The speeds of stretches [first, last] where `last` has an arrival time and the character
// leaves point first - 1 at `clock`: the free stretches (no `speed`) share the time in proportion
// to length within their ranges; when even the slowest would be early, the character waits the
// difference at the latest point of the span where it may rest (pre_wait[s]: before stretch s).
Status TimeSpan(const SceneCharacter& ch, const std::vector<SpeedBounds>& bounds,
                const std::vector<double>& lengths, const std::vector<bool>& may_wait,
                bool from_moving, size_t first, size_t last, double clock,
                std::vector<double>& speed, std::vector<double>& pre_wait,
                std::vector<std::string>& notes) {
  double fixed = 0.0, earliest = 0.0, latest = 0.0;
  std::vector<double> free_lengths;
  std::vector<SpeedBounds> free_bounds;
  for (size_t s = first; s <= last; ++s) {
    if (s < last) fixed += ch.path[s].wait;
    if (ch.path[s].speed) {
      fixed += lengths[s] / *ch.path[s].speed;
    } else {
      free_lengths.push_back(lengths[s]);
      free_bounds.push_back(bounds[s]);
      earliest += lengths[s] / bounds[s].hi;
      latest += bounds[s].lo > 0.0 ? lengths[s] / bounds[s].lo : kInf;
    }
  }
  const double asked = *ch.path[last].arrive_at;
  double share = asked - clock - fixed;  // the free stretches' time
  int rest = -2;                         // the latest point of the span where it may wait
  for (int k = static_cast<int>(last) - 1; k >= static_cast<int>(first) - 1 && rest == -2; --k) {
    if (MayRest(ch, may_wait, from_moving, k)) rest = k;
  }
  const double slack = kBoundSlack * std::max(1.0, asked);
  if (share < earliest - slack || (share > latest + slack && rest == -2)) {
    const std::string range =
        free_lengths.empty() ? "at " + FormatFixed(clock + fixed, 1) + " s (the speeds are fixed)"
        : std::isfinite(latest)
            ? "between " + FormatFixed(clock + fixed + earliest, 1) + " s and " +
                  FormatFixed(clock + fixed + latest, 1) + " s"
            : "at " + FormatFixed(clock + fixed + earliest, 1) + " s at the earliest";
    return Status::InvalidArgument(ch.name + ": waypoint " + std::to_string(last) + " asked at " +
                                   FormatFixed(asked, 1) + " s; " + TypesOf(ch, first, last) +
                                   " reaches it " + range);
  }
  share = std::max(share, earliest);
  if (share > latest + slack) {
    const double extra = share - latest;
    pre_wait[rest + 1] += extra;
    share = latest;
    notes.push_back("waits " + FormatFixed(extra, 2) + " s more at " +
                    (rest < 0 ? std::string("the start") : "waypoint " + std::to_string(rest)) +
                    " to reach waypoint " + std::to_string(last) + " at " + FormatFixed(asked, 2) +
                    " s (the slowest " + TypesOf(ch, first, last) + " would be early)");
  }
  const double v = free_lengths.empty()
                       ? 0.0
                       : SolveSharedSpeed(free_lengths, free_bounds, std::min(share, latest));
  for (size_t s = first; s <= last; ++s) {
    speed[s] = ch.path[s].speed ? *ch.path[s].speed : std::clamp(v, bounds[s].lo, bounds[s].hi);
  }
  return Status::Ok();
}

}  // namespace

Result<CharacterSchedule> ScheduleCharacter(const SceneCharacter& ch,
                                            const std::vector<MotionRange>& ranges,
                                            const std::vector<bool>& may_wait) {
  const size_t n = ch.path.size();
  if (n == 0) return Status::InvalidArgument(ch.name + ": the path has no stretch");
  if (ranges.size() != n) {
    return Status::InvalidArgument(ch.name + ": " + std::to_string(ranges.size()) +
                                   " motion ranges for " + std::to_string(n) + " stretches");
  }
  CharacterSchedule out;
  out.name = ch.name;
  const bool from_moving = ch.from_state && glm::length(ch.from_state->velocity) > 0.05;
  out.points.push_back(ch.from_state ? ch.from_state->position : ch.start_position);
  for (const SceneStretch& s : ch.path) out.points.push_back(s.to);
  const double t0 = ch.from_state ? ch.from_state->time : ch.start_time;

  std::vector<SpeedBounds> bounds(n);
  std::vector<double> assumed(n);  // for the corner arcs, before the timing is solved
  for (size_t s = 0; s < n; ++s) {
    const MotionRange& range = ranges[s];
    if (!(range.min_speed > 0.0) || !(range.min_speed <= range.typical_speed) ||
        !(range.typical_speed <= range.max_speed) || !std::isfinite(range.max_speed) ||
        !std::isfinite(range.max_turn_rate) || range.max_turn_rate < 0.0) {
      return Status::InvalidArgument(ch.name + ": stretch " + std::to_string(s) +
                                     ": the range of '" + ch.path[s].motion +
                                     "' is not 0 < min <= typical <= max speed (FindMotionRange)");
    }
    bounds[s] = BoundsOf(range);
    const SceneStretch& st = ch.path[s];
    if (st.speed && (*st.speed < bounds[s].lo * (1.0 - kAskedSpeedTolerance) ||
                     *st.speed > bounds[s].hi * (1.0 + kAskedSpeedTolerance))) {
      return Status::InvalidArgument(ch.name + ": stretch " + std::to_string(s) + " asks " +
                                     FormatFixed(*st.speed, 2) + " m/s; " + st.motion +
                                     " reaches " + FormatFixed(ranges[s].min_speed, 2) + " to " +
                                     FormatFixed(ranges[s].max_speed, 2) + " m/s");
    }
    assumed[s] = st.speed.value_or(ranges[s].typical_speed);
  }
  const Route route = MakeRoute(ch, out.points, ranges, assumed, may_wait);
  out.route = route.points;
  out.route_distance = route.distance;
  out.stretches.resize(n);
  std::vector<double> lengths(n);
  for (size_t s = 0; s < n; ++s) {
    StretchSchedule& st = out.stretches[s];
    lengths[s] = st.length = route.point_at[s + 1] - route.point_at[s];
    st.corner_radius = route.radius[s + 1];
    st.cut = route.cut[s + 1];
  }

  // Spans: from a point whose leaving time is known to the next timed waypoint (or the end).
  std::vector<double> speed = assumed, pre_wait(n, 0.0);
  double clock = t0;  // when the character leaves the span's first point
  size_t first = 0;
  while (first < n) {
    size_t last = first;
    while (last < n && !ch.path[last].arrive_at) ++last;
    if (last == n) break;  // the rest at the typical speeds (or `speed`)
    MOTIONKB_RETURN_IF_ERROR(TimeSpan(ch, bounds, lengths, may_wait, from_moving, first, last,
                                      clock, speed, pre_wait, out.adjustments));
    clock = *ch.path[last].arrive_at + ch.path[last].wait;
    first = last + 1;
  }
  clock = t0;
  for (size_t s = 0; s < n; ++s) {
    StretchSchedule& st = out.stretches[s];
    clock += pre_wait[s];
    if (s == 0) out.start_moving = clock;
    if (s > 0) out.stretches[s - 1].leave = clock;
    st.speed = speed[s];
    st.depart = clock;
    // A timed arrival is the asked time exactly, not a sum of rounded pieces.
    st.arrive = ch.path[s].arrive_at ? *ch.path[s].arrive_at : clock + lengths[s] / speed[s];
    st.leave = st.arrive + ch.path[s].wait;
    clock = st.leave;
  }
  for (size_t s = 0; s < n; ++s) {
    StretchSchedule& st = out.stretches[s];
    st.stops = st.leave > st.arrive + 1e-12 || (s + 1 == n && ch.end == SceneCharacter::End::kStop);
  }
  return out;
}

std::optional<double> StretchSpeedHint(const SceneCharacter& character, size_t s) {
  const std::vector<SceneStretch>& path = character.path;
  if (s >= path.size()) return std::nullopt;
  if (path[s].speed) return path[s].speed;
  size_t last = s;  // the span's timed end
  while (last < path.size() && !path[last].arrive_at) ++last;
  if (last == path.size()) return std::nullopt;
  size_t first = s;  // the span's first stretch: after the previous timed point
  while (first > 0 && !path[first - 1].arrive_at) --first;
  double t = first > 0 ? *path[first - 1].arrive_at + path[first - 1].wait
                       : (character.from_state ? character.from_state->time : character.start_time);
  glm::dvec2 from = first > 0 ? path[first - 1].to
                              : (character.from_state ? character.from_state->position
                                                      : character.start_position);
  double length = 0.0;  // of the span's stretches without a speed of their own
  for (size_t k = first; k <= last; ++k) {
    const double piece = glm::length(path[k].to - from);
    from = path[k].to;
    if (path[k].speed) {
      t += piece / *path[k].speed;  // a stretch with its own speed takes its own time
    } else {
      length += piece;
    }
    if (k < last) t += path[k].wait;
  }
  const double time = *path[last].arrive_at - t;
  if (!(time > 0.0) || !(length > 0.0)) return std::nullopt;
  return length / time;
}

Result<MotionRange> FindMotionRange(const ClipIndex& index, const std::string& motion,
                                    const std::vector<TagFilter>& tags,
                                    std::optional<double> speed) {
  SearchQuery query;
  query.types = {motion};
  query.with_tags = tags;
  query.gaits = {GaitClass::kWalk, GaitClass::kRun};
  query.level = SearchLevel::kSegments;
  query.limit = std::max<int>(1, static_cast<int>(std::min<size_t>(index.entry_count(), 1 << 30)));
  MOTIONKB_RETURN_IF_ERROR(ValidateQuery(query));
  auto found = Search(index, query);
  if (!found.ok()) return found.status();

  MotionRange range;
  range.motion = motion;
  std::vector<double> speeds;
  range.min_speed = range.min_step = range.min_cadence = kInf;
  range.max_speed = range.max_step = range.max_cadence = -kInf;
  // One gait class, as the synthesis blends one (see the header), so that a group holding
  // walks and a run does not report the gap between them.
  auto moving = [](const SearchHit& hit) {
    const double v = hit.facts[static_cast<int>(Fact::kSpeed)];
    return std::isfinite(v) && v > 0.0;  // a cycle that goes nowhere is no gait
  };
  size_t walks = 0, runs = 0;
  // How far each class's speeds are from the asked one (0 inside its range).
  double walk_lo = kInf, walk_hi = -kInf, run_lo = kInf, run_hi = -kInf;
  for (const SearchHit& hit : found->hits) {
    if (!moving(hit)) continue;
    const double v = hit.facts[static_cast<int>(Fact::kSpeed)];
    const bool run = hit.gait == GaitClass::kRun;
    ++(run ? runs : walks);
    double& lo = run ? run_lo : walk_lo;
    double& hi = run ? run_hi : walk_hi;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  GaitClass gait = runs > walks ? GaitClass::kRun : GaitClass::kWalk;
  if (speed && walks > 0 && runs > 0) {
    const double walk_gap = std::max({0.0, walk_lo - *speed, *speed - walk_hi});
    const double run_gap = std::max({0.0, run_lo - *speed, *speed - run_hi});
    if (walk_gap != run_gap) gait = run_gap < walk_gap ? GaitClass::kRun : GaitClass::kWalk;
  }
  for (const SearchHit& hit : found->hits) {
    if (!moving(hit) || hit.gait != gait) continue;
    const double v = hit.facts[static_cast<int>(Fact::kSpeed)];
    speeds.push_back(v);
    range.min_speed = std::min(range.min_speed, v);
    range.max_speed = std::max(range.max_speed, v);
    const double stride = hit.facts[static_cast<int>(Fact::kStride)];
    if (std::isfinite(stride)) {
      range.min_step = std::min(range.min_step, stride / 2.0);
      range.max_step = std::max(range.max_step, stride / 2.0);
    }
    const double cadence = hit.facts[static_cast<int>(Fact::kCadence)];
    if (std::isfinite(cadence)) {
      range.min_cadence = std::min(range.min_cadence, cadence);
      range.max_cadence = std::max(range.max_cadence, cadence);
    }
    const double turn = hit.facts[static_cast<int>(Fact::kTurnRate)];
    if (std::isfinite(turn)) range.max_turn_rate = std::max(range.max_turn_rate, std::abs(turn));
  }
  if (speeds.empty()) {
    std::string text = "no gait cycle is of type '" + motion + "'";
    const std::string with = DescribeTags(tags);
    if (!with.empty()) text += " with " + with;
    std::string nearest;
    for (const std::string& g : NearestGroups(index, motion)) {
      nearest += (nearest.empty() ? "" : ", ") + g;
    }
    if (!nearest.empty()) text += "; nearest groups: " + nearest;
    return Status::NotFound(text);
  }
  range.cycles = speeds.size();
  range.typical_speed = Median(std::move(speeds));
  if (!std::isfinite(range.min_step)) range.min_step = range.max_step = 0.0;
  if (!std::isfinite(range.min_cadence)) range.min_cadence = range.max_cadence = 0.0;
  return range;
}

Result<std::vector<CharacterSchedule>> ScheduleScene(
    const Scene& scene, const std::vector<std::vector<MotionRange>>& ranges) {
  if (ranges.size() != scene.characters.size()) {
    return Status::InvalidArgument(std::to_string(ranges.size()) + " range lists for " +
                                   std::to_string(scene.characters.size()) + " characters");
  }
  std::vector<CharacterSchedule> schedules;
  schedules.reserve(scene.characters.size());
  for (size_t c = 0; c < scene.characters.size(); ++c) {
    auto one = ScheduleCharacter(scene.characters[c], ranges[c], {});
    if (!one.ok()) return one.status();
    schedules.push_back(std::move(one).value());
  }
  return schedules;
}

double ScheduledDistance(const CharacterSchedule& schedule, double t) {
  double along = 0.0, begin = 0.0;
  for (const StretchSchedule& st : schedule.stretches) {
    if (t < st.depart) break;
    if (t < st.arrive && st.arrive > st.depart) {
      return begin + st.length * (t - st.depart) / (st.arrive - st.depart);
    }
    begin += st.length;
    along = begin;
  }
  return along;
}

glm::dvec2 RoutePoint(const CharacterSchedule& schedule, double along) {
  if (schedule.route.empty()) return schedule.points.empty() ? glm::dvec2(0.0) : schedule.points[0];
  const std::vector<double>& d = schedule.route_distance;
  if (along <= 0.0) return schedule.route.front();
  if (along >= d.back()) return schedule.route.back();
  const size_t hi = std::upper_bound(d.begin(), d.end(), along) - d.begin();
  const size_t lo = hi - 1;
  const double f = (along - d[lo]) / (d[hi] - d[lo]);
  return schedule.route[lo] + f * (schedule.route[hi] - schedule.route[lo]);
}

glm::dvec2 ScheduledPosition(const CharacterSchedule& schedule, double t) {
  return RoutePoint(schedule, ScheduledDistance(schedule, t));
}

}  // namespace motionkb
