// The synchronization controller (query/scene_timing.h; docs/scene.md, "How conflicts are
// solved"). The constraints are applied as edits to a working copy of the scene (a start time,
// an arrival time, a point where a character may wait, a meeting's end points), each edited
// character rescheduled with ScheduleCharacter; collisions are then solved by priority-ordered
// reservation: in priority order each character's sampled track (the scene's fps) is fitted
// against the reserved tracks of all before it, by a delay (slower within its range, then
// waiting before the conflict) or, when no delay helps, by a step aside of its route.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>
#include <variant>
#include <vector>

#include "base/angles.h"
#include "base/format.h"
#include "query/scene_timing.h"

namespace motionkb {
namespace {

constexpr double kClearance = 0.5;          // m between pelvises
constexpr double kMaxAside = 0.5;           // m, the largest step aside
constexpr double kDelayStep = 0.1;          // s, the delays tried
constexpr double kMaxDelay = 10.0;          // s, the most the conflicts may delay one character
constexpr double kAsideRamp = 1.0;          // m over which the offset comes and goes
constexpr double kAsideSample = 0.1;        // m between route points where it is moved
constexpr int kMaxSyncPasses = 32;          // constraint passes before "does not settle"
constexpr double kConflictMargin = 2.0;     // s after a conflict that its solution keeps clear
constexpr int kMaxReservePasses = 4;        // priority passes before "does not settle"
constexpr int kMaxRoundsPerCharacter = 64;  // conflicts one character solves in a pass
constexpr int kNoLimit = 1 << 30;           // frames: a check to the end of every track

struct StepAside {
  double along = 0.0;      // m along the route at the conflict
  glm::dvec2 offset{0.0};  // m, on the floor: at most kMaxAside long
  double hold = 0.0;       // m either side of `along` at the full offset
};

class Controller {
 public:
  Controller(const Scene& scene, const std::vector<std::vector<MotionRange>>& ranges,
             std::vector<CharacterSchedule>* schedules)
      : scene_(scene), ranges_(ranges), schedules_(*schedules), work_(scene.characters) {
    for (size_t c = 0; c < work_.size(); ++c) {
      index_[work_[c].name] = static_cast<int>(c);
      may_wait_.emplace_back(work_[c].path.size(), false);
      asides_.emplace_back();
      notes_.emplace_back(schedules_[c].adjustments);
    }
  }

  Status Run() {
    MOTIONKB_RETURN_IF_ERROR(ApplyMeets());
    MOTIONKB_RETURN_IF_ERROR(ApplyTimingConstraints());
    MOTIONKB_RETURN_IF_ERROR(SolveConflicts());
    for (size_t c = 0; c < schedules_.size(); ++c) schedules_[c].adjustments = notes_[c];
    return Status::Ok();
  }

 private:
  Result<int> Find(const std::string& name, const std::string& where) const {
    auto it = index_.find(name);
    if (it == index_.end()) return Status::InvalidArgument(where + ": no character '" + name + "'");
    return it->second;
  }
  Status CheckWaypoint(int c, int w, const std::string& where) const {
    if (w < 0 || static_cast<size_t>(w) >= work_[c].path.size()) {
      return Status::InvalidArgument(where + ": " + work_[c].name + " has no waypoint " +
                                     std::to_string(w));
    }
    return Status::Ok();
  }

  // Schedules character c again from its edited scene, keeping its steps aside.
  Status Reschedule(int c, const std::string& why) {
    auto one = ScheduleCharacter(work_[c], ranges_[c], may_wait_[c]);
    if (!one.ok()) return Status(one.status().code(), why + ": " + one.status().message());
    const std::optional<double> face = schedules_[c].end_face;
    schedules_[c] = std::move(one).value();
    schedules_[c].end_face = face;
    for (const StepAside& a : asides_[c]) Displace(schedules_[c], a);
    return Status::Ok();
  }

  // meet: both end `distance` apart around `at`, facing each other along the line of their
  // approach (from the point before each one's last), at rest, arriving together.
  Status ApplyMeets() {
    for (size_t k = 0; k < scene_.sync.size(); ++k) {
      const auto* meet = std::get_if<Meet>(&scene_.sync[k]);
      if (meet == nullptr) continue;
      const std::string where = "sync[" + std::to_string(k) + "].meet";
      auto a = Find(meet->characters[0], where);
      if (!a.ok()) return a.status();
      auto b = Find(meet->characters[1], where);
      if (!b.ok()) return b.status();
      if (*a == *b) return Status::InvalidArgument(where + ": a character cannot meet itself");
      const CharacterSchedule& sa = schedules_[*a];
      const CharacterSchedule& sb = schedules_[*b];
      glm::dvec2 axis = sb.points[sb.points.size() - 2] - sa.points[sa.points.size() - 2];
      if (glm::length(axis) < 1e-9) axis = sb.points.back() - sa.points.back();
      if (glm::length(axis) < 1e-9) axis = {0.0, 1.0};
      axis = glm::normalize(axis);
      const glm::dvec2 end_a = meet->at - 0.5 * meet->distance * axis;
      const glm::dvec2 end_b = meet->at + 0.5 * meet->distance * axis;
      for (const auto& [c, end, facing] :
           {std::tuple{*a, end_a, axis}, std::tuple{*b, end_b, -axis}}) {
        SceneCharacter& ch = work_[c];
        const glm::dvec2 from =
            ch.path.size() > 1 ? ch.path[ch.path.size() - 2].to : schedules_[c].points.front();
        if (glm::length(end - from) < 1e-3) {
          return Status::InvalidArgument(where + ": " + ch.name +
                                         "'s last stretch would have no length");
        }
        ch.path.back().to = end;
        ch.end = SceneCharacter::End::kStop;
        schedules_[c].end_face = std::atan2(facing.x, facing.y);
        notes_[c].push_back("meet: ends at (" + FormatFixed(end.x, 2) + ", " +
                            FormatFixed(end.y, 2) + ") facing " + work_[c == *a ? *b : *a].name);
        MOTIONKB_RETURN_IF_ERROR(Reschedule(c, where));
      }
      meet_pairs_.emplace_back(*a, *b);
      ArriveTogether together;
      together.waypoints = {{meet->characters[0], static_cast<int>(work_[*a].path.size()) - 1},
                            {meet->characters[1], static_cast<int>(work_[*b].path.size()) - 1}};
      implied_.emplace_back(where, together);
    }
    return Status::Ok();
  }

  // start_after and arrive_together (and the meetings' arrivals) until nothing changes: each
  // only ever moves times later, so this settles unless the constraints chase each other.
  Status ApplyTimingConstraints() {
    for (int pass = 0; pass < kMaxSyncPasses; ++pass) {
      bool changed = false;
      for (size_t k = 0; k < scene_.sync.size(); ++k) {
        const std::string where = "sync[" + std::to_string(k) + "]";
        if (const auto* after = std::get_if<StartAfter>(&scene_.sync[k])) {
          MOTIONKB_RETURN_IF_ERROR(ApplyStartAfter(*after, where + ".start_after", &changed));
        } else if (const auto* together = std::get_if<ArriveTogether>(&scene_.sync[k])) {
          MOTIONKB_RETURN_IF_ERROR(
              ApplyArriveTogether(*together, where + ".arrive_together", &changed));
        }
      }
      for (const auto& [where, together] : implied_) {
        MOTIONKB_RETURN_IF_ERROR(ApplyArriveTogether(together, where, &changed));
      }
      if (!changed) return Status::Ok();
    }
    return Status::InvalidArgument("sync: the constraints do not settle (they delay each other)");
  }

  Status ApplyStartAfter(const StartAfter& after, const std::string& where, bool* changed) {
    auto b = Find(after.character, where);
    if (!b.ok()) return b.status();
    auto a = Find(after.after.character, where);
    if (!a.ok()) return a.status();
    MOTIONKB_RETURN_IF_ERROR(CheckWaypoint(*a, after.after.waypoint, where));
    if (*a == *b) return Status::InvalidArgument(where + ": a character cannot wait for itself");
    const double t = schedules_[*a].stretches[after.after.waypoint].arrive;
    if (std::abs(schedules_[*b].start_moving - t) <= 1e-9) return Status::Ok();
    SceneCharacter& ch = work_[*b];
    if (ch.from_state) {
      if (glm::length(ch.from_state->velocity) > 0.05) {
        return Status::InvalidArgument(where + ": " + ch.name +
                                       " starts from a moving state and cannot wait for " +
                                       work_[*a].name);
      }
      ch.from_state->time = t;
    }
    ch.start_time = t;
    MOTIONKB_RETURN_IF_ERROR(Reschedule(*b, where));
    if (std::abs(schedules_[*b].start_moving - t) > 1e-9) {
      return Status::InvalidArgument(where + ": " + ch.name + " cannot start at " +
                                     FormatFixed(t, 2) + " s, when " + work_[*a].name +
                                     " reaches waypoint " + std::to_string(after.after.waypoint));
    }
    notes_[*b].push_back("start_after: starts moving at " + FormatFixed(t, 2) + " s, when " +
                         work_[*a].name + " reaches waypoint " +
                         std::to_string(after.after.waypoint));
    *changed = true;
    return Status::Ok();
  }

  // The latest arrival sets the time; each earlier one is asked to arrive then (slower within
  // its range, or waiting at the point before). An arrival the scene itself asks is not moved.
  Status ApplyArriveTogether(const ArriveTogether& together, const std::string& where,
                             bool* changed) {
    std::vector<std::pair<int, int>> refs;
    double latest = -INFINITY;
    for (const WaypointRef& ref : together.waypoints) {
      auto c = Find(ref.character, where);
      if (!c.ok()) return c.status();
      MOTIONKB_RETURN_IF_ERROR(CheckWaypoint(*c, ref.waypoint, where));
      refs.emplace_back(*c, ref.waypoint);
      latest = std::max(latest, schedules_[*c].stretches[ref.waypoint].arrive);
    }
    for (const auto& [c, w] : refs) {
      const double t = schedules_[c].stretches[w].arrive;
      if (t >= latest - 1e-9) continue;
      const SceneStretch& asked = scene_.characters[c].path[w];
      if (asked.arrive_at) {
        return Status::InvalidArgument(
            where + ": " + work_[c].name + "'s waypoint " + std::to_string(w) + " is asked at " +
            FormatFixed(*asked.arrive_at, 2) + " s but the others arrive at " +
            FormatFixed(latest, 2) + " s at the earliest");
      }
      work_[c].path[w].arrive_at = latest;
      if (w > 0) may_wait_[c][w - 1] = true;
      MOTIONKB_RETURN_IF_ERROR(Reschedule(c, where));
      notes_[c].push_back("arrive_together: reaches waypoint " + std::to_string(w) + " at " +
                          FormatFixed(latest, 2) + " s (was " + FormatFixed(t, 2) + " s)");
      *changed = true;
    }
    return Status::Ok();
  }

  bool MeetPair(int a, int b) const {
    for (const auto& [x, y] : meet_pairs_) {
      if ((x == a && y == b) || (x == b && y == a)) return true;
    }
    return false;
  }
  // A meeting pair may come close on their last stretches.
  bool Exempt(int a, int b, double t) const {
    if (!MeetPair(a, b)) return false;
    return t >=
           std::min(schedules_[a].stretches.back().depart, schedules_[b].stretches.back().depart);
  }

  double EndTime(const CharacterSchedule& s) const { return s.stretches.back().leave; }

  // Positions of character c at every frame from 0 to a second after its end (it stands at its
  // last point from then on: At() holds the last sample).
  void Sample(int c, std::vector<glm::dvec2>& out) const {
    const int frames = static_cast<int>(std::ceil((EndTime(schedules_[c]) + 1.0) * scene_.fps)) + 1;
    out.resize(std::max(frames, 1));
    for (int f = 0; f < frames; ++f) out[f] = ScheduledPosition(schedules_[c], f / scene_.fps);
  }
  static glm::dvec2 At(const std::vector<glm::dvec2>& p, int f) {
    return p[std::min<size_t>(f, p.size() - 1)];
  }

  struct Conflict {
    int a = -1, b = -1, frame = -1;
    double distance = 0.0;
  };
  // The first conflict in time; ties in scene order of the pair.
  // Per frame a sweep along x (only pairs less than kClearance apart in x are measured), so a
  // round costs n log n per frame rather than n^2.
  Conflict FirstConflict() const {
    const int n = static_cast<int>(positions_.size());
    size_t frames = 0;
    for (const auto& p : positions_) frames = std::max(frames, p.size());
    std::vector<std::pair<double, int>> order(n);
    for (int f = 0; f < static_cast<int>(frames); ++f) {
      for (int c = 0; c < n; ++c) order[c] = {At(positions_[c], f).x, c};
      std::sort(order.begin(), order.end());
      Conflict first;
      for (int i = 0; i < n; ++i) {
        for (int k = i + 1; k < n && order[k].first - order[i].first < kClearance; ++k) {
          const int a = std::min(order[i].second, order[k].second);
          const int b = std::max(order[i].second, order[k].second);
          const double d = glm::length(At(positions_[a], f) - At(positions_[b], f));
          if (d >= kClearance || Exempt(a, b, f / scene_.fps)) continue;
          if (first.a < 0 || a < first.a || (a == first.a && b < first.b)) first = {a, b, f, d};
        }
      }
      if (first.a >= 0) return first;  // of this frame's conflicts, the first pair in scene order
    }
    return {};
  }
  // The reserved tracks (docs/scene.md, "How conflicts are solved"): a grid of kClearance cells
  // per frame, so that a character is checked against the characters near it, not all of them.
  // A track's last sample holds from its frame on (the character stands at its end).
  static int Cell(double v) { return static_cast<int>(std::floor(v / kClearance)); }
  static uint64_t Key(int frame, int cx, int cy) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(frame)) << 42) ^
           (static_cast<uint64_t>(static_cast<uint32_t>(cx) & 0x1FFFFFu) << 21) ^
           (static_cast<uint64_t>(static_cast<uint32_t>(cy) & 0x1FFFFFu));
  }
  void Reserve(int c) {
    const std::vector<glm::dvec2>& p = positions_[c];
    for (size_t f = 0; f + 1 < p.size(); ++f) {
      cells_[Key(static_cast<int>(f), Cell(p[f].x), Cell(p[f].y))].push_back(c);
    }
    rest_[Key(0, Cell(p.back().x), Cell(p.back().y))].push_back(c);
    reserved_[c] = true;
  }
  void Unreserve(int c) {
    const std::vector<glm::dvec2>& p = positions_[c];
    const auto drop = [c](std::vector<int>& v) {
      v.erase(std::remove(v.begin(), v.end(), c), v.end());
    };
    for (size_t f = 0; f + 1 < p.size(); ++f) {
      drop(cells_[Key(static_cast<int>(f), Cell(p[f].x), Cell(p[f].y))]);
    }
    drop(rest_[Key(0, Cell(p.back().x), Cell(p.back().y))]);
    reserved_[c] = false;
  }
  // Replaces character c's samples, keeping its reservation (if any) in step.
  void SetPositions(int c, std::vector<glm::dvec2> p) {
    const bool was = reserved_[c];
    if (was) Unreserve(c);
    positions_[c] = std::move(p);
    if (was) Reserve(c);
  }
  // The first frame before `until` where `trial` (character c's samples) comes closer than
  // kClearance to a reserved track other than c's; of one frame's, the first in scene order.
  Conflict FirstReservedConflict(int c, const std::vector<glm::dvec2>& trial, int until) const {
    size_t horizon = trial.size();
    for (size_t r = 0; r < positions_.size(); ++r) {
      if (reserved_[r]) horizon = std::max(horizon, positions_[r].size());
    }
    const int frames = std::min(until, static_cast<int>(horizon));
    for (int f = 0; f < frames; ++f) {
      const glm::dvec2 p = At(trial, f);
      const int cx = Cell(p.x), cy = Cell(p.y);
      Conflict first;
      const auto check = [&](int r) {
        if (r == c || (first.b >= 0 && r >= first.b)) return;
        const double d = glm::length(At(positions_[r], f) - p);
        if (d < kClearance && !Exempt(c, r, f / scene_.fps)) first = {c, r, f, d};
      };
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          if (auto it = cells_.find(Key(f, cx + dx, cy + dy)); it != cells_.end()) {
            for (const int r : it->second) check(r);
          }
          if (auto it = rest_.find(Key(0, cx + dx, cy + dy)); it != rest_.end()) {
            for (const int r : it->second) {
              if (f + 1 >= static_cast<int>(positions_[r].size())) check(r);
            }
          }
        }
      }
      if (first.b >= 0) return first;
    }
    return {};
  }
  // No conflict of a and b before frame `until`.
  bool PairClear(int a, int b, const std::vector<glm::dvec2>& pa, int until) const {
    const std::vector<glm::dvec2>& pb = positions_[b];
    const int frames = std::min(until, static_cast<int>(std::max(pa.size(), pb.size())));
    for (int f = 0; f < frames; ++f) {
      if (glm::length(At(pa, f) - At(pb, f)) < kClearance && !Exempt(a, b, f / scene_.fps)) {
        return false;
      }
    }
    return true;
  }
  // Whether `trial` (the mover's new samples, yielding to `other`) is clear: of every reserved
  // track before frame `until` (the conflicts are solved in time order, so a later one is the
  // next round's). A reserved mover (the higher stepping aside) must stay clear of the other
  // reserved tracks to their ends, and of `other` until `until`.
  bool Clear(int mover, int other, const std::vector<glm::dvec2>& trial, int until) const {
    if (!reserved_[mover]) return FirstReservedConflict(mover, trial, until).b < 0;
    return PairClear(mover, other, trial, until) &&
           FirstReservedConflict(mover, trial, kNoLimit).b < 0;
  }

  // The stretch character c walks at time t, or -1 when it stands (before its start, waiting,
  // after its end).
  int MovingStretch(int c, double t) const {
    const auto& st = schedules_[c].stretches;
    for (size_t s = 0; s < st.size(); ++s) {
      if (t >= st[s].depart && t < st[s].arrive) return static_cast<int>(s);
    }
    return -1;
  }

  // Priority-ordered reservation (docs/scene.md, "How conflicts are solved"): the characters in
  // priority order (ties: scene order), each one's track fixed against the reserved tracks of
  // all before it, its conflicts solved in time order, then reserved. A start_after that follows
  // a delayed character may move a track reserved before it, so the whole scene is checked
  // after each pass and a pass repeated (the settled characters cost one check each).
  Status SolveConflicts() {
    const int n = static_cast<int>(schedules_.size());
    positions_.resize(n);
    delayed_.assign(n, 0.0);
    for (int c = 0; c < n; ++c) Sample(c, positions_[c]);
    std::vector<int> order(n);
    for (int c = 0; c < n; ++c) order[c] = c;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return scene_.characters[a].priority > scene_.characters[b].priority;
    });
    for (int pass = 0; pass < kMaxReservePasses; ++pass) {
      cells_.clear();
      rest_.clear();
      reserved_.assign(n, false);
      for (const int c : order) {
        MOTIONKB_RETURN_IF_ERROR(FitAgainstReserved(c));
        Reserve(c);
      }
      if (FirstConflict().a < 0) return Status::Ok();
    }
    const Conflict left = FirstConflict();
    return Status::InvalidArgument("sync: the conflicts do not settle; " + work_[left.a].name +
                                   " and " + work_[left.b].name + " are " +
                                   FormatFixed(left.distance, 2) + " m apart at " +
                                   FormatFixed(left.frame / scene_.fps, 2) + " s");
  }

  // Solves character c's conflicts with the reserved tracks, first in time first: it yields
  // (slower, waiting, stepping aside, or a delay with a step aside); when it cannot, the
  // reserved one steps aside, keeping its timing and its clearance of the other reserved.
  Status FitAgainstReserved(int low) {
    for (int round = 0; round < kMaxRoundsPerCharacter; ++round) {
      const Conflict conflict = FirstReservedConflict(low, positions_[low], kNoLimit);
      if (conflict.b < 0) return Status::Ok();
      const int high = conflict.b;
      const int first = std::min(high, low), second = std::max(high, low);
      const double t = conflict.frame / scene_.fps;
      // The end of this conflict (the pair apart again), and a margin: what a solution clears.
      int end = conflict.frame;
      while (end < static_cast<int>(std::max(positions_[high].size(), positions_[low].size())) &&
             glm::length(At(positions_[high], end) - At(positions_[low], end)) < kClearance) {
        ++end;
      }
      until_ = end + static_cast<int>(std::lround(kConflictMargin * scene_.fps));
      if (t <= std::min(schedules_[high].start_moving, schedules_[low].start_moving) + 1e-9) {
        return Status::InvalidArgument("sync: " + work_[first].name + " and " + work_[second].name +
                                       " start " + FormatFixed(conflict.distance, 2) +
                                       " m apart (at least " + FormatFixed(kClearance, 1) + " m)");
      }
      // Last, the higher steps aside itself: its times stay, so it keeps its timing.
      if (Delay(high, low, t, false) || Aside(high, low, t) || Delay(high, low, t, true) ||
          Aside(low, high, t)) {
        continue;
      }
      std::string standing;
      for (const int c : {high, low}) {
        if (MovingStretch(c, t) >= 0) continue;
        const glm::dvec2 where = ScheduledPosition(schedules_[c], t);
        standing += "; " + work_[c].name + " stands at (" + FormatFixed(where.x, 2) + ", " +
                    FormatFixed(where.y, 2) + ")";
      }
      return Status::InvalidArgument(
          "sync: " + work_[low].name + " cannot yield to " + work_[high].name + ": " +
          FormatFixed(conflict.distance, 2) + " m apart at " + FormatFixed(t, 2) + " s" + standing +
          " (no delay up to " + FormatFixed(kMaxDelay, 0) + " s or step aside up to " +
          FormatFixed(kMaxAside, 1) + " m keeps them " + FormatFixed(kClearance, 1) + " m apart)");
    }
    const Conflict left = FirstReservedConflict(low, positions_[low], kNoLimit);
    return Status::InvalidArgument("sync: the conflicts do not settle; " + work_[low].name +
                                   " and " + work_[left.b].name + " are " +
                                   FormatFixed(left.distance, 2) + " m apart at " +
                                   FormatFixed(left.frame / scene_.fps, 2) + " s");
  }

  // Delays `low` on the stretch it walks at t: it arrives at that stretch's end later (slower
  // within its range over the span, then waiting at the point before); the shortest delay
  // that keeps it clear of `high` (and every reserved track) wins. In a crowd the point before
  // may be crowded while it waits there, so the two stretches before are tried next (waiting
  // earlier). With `aside`, each delay (in coarser steps) may be combined with a step aside.
  bool Delay(int high, int low, double t, bool aside) {
    const int walking = MovingStretch(low, t);
    for (int s = walking; s >= 0 && s >= walking - 2; --s) {
      if (DelayStretch(high, low, t, aside, s)) return true;
    }
    return false;
  }
  bool DelayStretch(int high, int low, double t, bool aside, int s) {
    const SceneCharacter saved = work_[low];
    const std::vector<bool> saved_wait = may_wait_[low];
    const CharacterSchedule saved_schedule = schedules_[low];
    const std::vector<std::string> saved_notes = notes_[low];
    const double arrive = schedules_[low].stretches[s].arrive;
    const double step = aside ? 5 * kDelayStep : kDelayStep;
    std::vector<glm::dvec2> trial;
    // The delays of one character add up to at most kMaxDelay: a crowd that keeps pushing one
    // character later is refused rather than stretched without end.
    for (int k = 1; delayed_[low] + k * step <= kMaxDelay + 1e-9; ++k) {
      const double delay = k * step;
      work_[low].path[s].arrive_at = arrive + delay;
      if (s > 0) may_wait_[low][s - 1] = true;
      if (!Reschedule(low, "").ok()) break;  // later times cannot take it: longer cannot either
      notes_[low] = saved_notes;
      notes_[low].push_back("yields to " + work_[high].name + " at " + FormatFixed(t, 2) +
                            " s: reaches waypoint " + std::to_string(s) + " " +
                            FormatFixed(delay, 1) + " s later");
      Sample(low, trial);
      if (Clear(low, high, trial, until_ + static_cast<int>(std::lround(delay * scene_.fps)))) {
        delayed_[low] += delay;
        SetPositions(low, std::move(trial));
        PropagateStartAfter(low);
        return true;
      }
      if (aside && Aside(high, low, t)) {
        delayed_[low] += delay;
        PropagateStartAfter(low);
        return true;
      }
    }
    work_[low] = saved;
    may_wait_[low] = saved_wait;
    schedules_[low] = saved_schedule;
    notes_[low] = saved_notes;
    return false;
  }

  // Characters that start after `c` reaches a waypoint follow its new times.
  void PropagateStartAfter(int c) {
    bool changed = false;
    for (size_t k = 0; k < scene_.sync.size(); ++k) {
      const auto* after = std::get_if<StartAfter>(&scene_.sync[k]);
      if (after == nullptr || after->after.character != work_[c].name) continue;
      auto b = Find(after->character, "");
      if (b.ok() &&
          ApplyStartAfter(*after, "sync[" + std::to_string(k) + "].start_after", &changed).ok()) {
        std::vector<glm::dvec2> moved;
        Sample(*b, moved);
        SetPositions(*b, std::move(moved));
      }
    }
  }

  // Steps `low` aside (away from `high`) around where it is at t, by the smallest of a few
  // offsets up to 0.5 m that keeps the two clear; its times stay. (Called the other way round
  // when the lower cannot yield: the higher steps aside, keeping its timing.)
  bool Aside(int high, int low, double t) {
    CharacterSchedule& s = schedules_[low];
    const double along = ScheduledDistance(s, t);
    const glm::dvec2 here = RoutePoint(s, along);
    glm::dvec2 dir = RoutePoint(s, along + 0.05) - RoutePoint(s, along - 0.05);
    const int frame = static_cast<int>(std::lround(t * scene_.fps));
    const glm::dvec2 other = At(positions_[high], frame);
    if (glm::length(dir) < 1e-9) dir = other - here;  // standing: step across the other's way
    if (glm::length(dir) < 1e-9) dir = {0.0, 1.0};
    dir = glm::normalize(dir);
    const glm::dvec2 left(dir.y, -dir.x);  // heading atan2(x, z): facing +z, the left is +x
    const double away = glm::dot(left, other - here) > 1e-6 ? -1.0 : 1.0;
    // Steps aside already taken near here count: the route moves at most kMaxAside in all.
    glm::dvec2 taken(0.0);
    for (const StepAside& a : asides_[low])
      taken += Weight(a, std::abs(along - a.along)) * a.offset;
    // Sideways: short holds for crossings, long ones for walking alongside (overtaking,
    // head-on on one line); the side away from the other first. Standing (at its end, or
    // waiting), also forward and back.
    std::vector<std::tuple<glm::dvec2, double, std::string>> tries;
    for (const auto& [side, amount, hold] :
         {std::tuple{away, 0.25, 0.75}, std::tuple{away, 0.375, 0.75},
          std::tuple{away, kMaxAside, 0.75}, std::tuple{-away, kMaxAside, 0.75},
          std::tuple{away, kMaxAside, 2.0}, std::tuple{-away, kMaxAside, 2.0},
          std::tuple{away, kMaxAside, 4.0}, std::tuple{-away, kMaxAside, 4.0}}) {
      tries.emplace_back(side * amount * left, hold,
                         FormatFixed(amount, 2) + " m to the " + (side > 0 ? "left" : "right"));
    }
    if (MovingStretch(low, t) < 0) {
      for (const double sign : {1.0, -1.0}) {
        tries.emplace_back(sign * kMaxAside * dir, 0.75,
                           FormatFixed(kMaxAside, 2) + (sign > 0 ? " m forward" : " m back"));
      }
      // In a crowd the ways above may be taken by other reserved tracks (or by its own steps
      // aside): where it stands may be anywhere within kMaxAside of its drawn place, so the
      // places on two circles round it (16 ways) are tried too.
      for (const double radius : {0.5 * kMaxAside, kMaxAside}) {
        for (int k = 0; k < 16; ++k) {
          const double angle = k * kPi / 8.0;
          const glm::dvec2 place = radius * (std::cos(angle) * dir + std::sin(angle) * left);
          tries.emplace_back(place - taken, 0.75,
                             "to " + FormatFixed(radius, 2) + " m from its place, at " +
                                 FormatFixed(angle / kDeg, 0) + " deg from its heading");
        }
      }
    }
    const CharacterSchedule saved = s;
    std::vector<glm::dvec2> trial;
    for (const auto& [offset, hold, what] : tries) {
      if (glm::length(taken + offset) > kMaxAside + 1e-9) continue;
      const StepAside aside{along, offset, hold};
      Displace(s, aside);
      Sample(low, trial);
      if (Clear(low, high, trial, until_)) {
        asides_[low].push_back(aside);
        SetPositions(low, std::move(trial));
        notes_[low].push_back("yields to " + work_[high].name + " at " + FormatFixed(t, 2) +
                              " s: steps " + what);
        return true;
      }
      s = saved;
    }
    return false;
  }

  // How much of a step aside's offset applies `off` metres along the route from its middle.
  static double Weight(const StepAside& aside, double off) {
    if (off <= aside.hold) return 1.0;
    if (off >= aside.hold + kAsideRamp) return 0.0;
    const double x = 1.0 - (off - aside.hold) / kAsideRamp;
    return x * x * (3.0 - 2.0 * x);
  }

  // Moves the route by aside.offset around `aside.along`: fully within aside.hold, easing in and
  // out over kAsideRamp (smoothstep); the route is resampled every 0.1 m there. The stretches keep
  // their times; their lengths (and so speeds) follow the longer path.
  static void Displace(CharacterSchedule& s, const StepAside& aside) {
    std::vector<double> ends;  // old distances of the stretch ends
    double sum = 0.0;
    for (const StretchSchedule& st : s.stretches) ends.push_back(sum += st.length);
    const double reach = aside.hold + kAsideRamp;
    std::vector<double> along;  // old distances of the new samples
    for (size_t i = 0; i < s.route.size(); ++i) {
      along.push_back(s.route_distance[i]);
      if (i + 1 < s.route.size()) {
        const double lo = std::max(s.route_distance[i], aside.along - reach);
        const double hi = std::min(s.route_distance[i + 1], aside.along + reach);
        for (int64_t k = static_cast<int64_t>(std::ceil(lo / kAsideSample)); k * kAsideSample < hi;
             ++k) {
          const double a = k * kAsideSample;
          if (a > s.route_distance[i] + 1e-6 && a < s.route_distance[i + 1] - 1e-6) {
            along.push_back(a);
          }
        }
      }
    }
    for (double e : ends) along.push_back(e);
    std::sort(along.begin(), along.end());
    along.erase(std::unique(along.begin(), along.end(),
                            [](double x, double y) { return std::abs(x - y) < 1e-9; }),
                along.end());
    std::vector<glm::dvec2> route;
    for (double a : along) {
      const double off = std::abs(a - aside.along);
      route.push_back(RoutePoint(s, a) + Weight(aside, off) * aside.offset);
    }
    std::vector<double> distance(route.size(), 0.0);
    for (size_t i = 1; i < route.size(); ++i) {
      distance[i] = distance[i - 1] + glm::length(route[i] - route[i - 1]);
    }
    double begin = 0.0;
    for (size_t k = 0; k < s.stretches.size(); ++k) {
      const size_t i = std::lower_bound(along.begin(), along.end(), ends[k] - 1e-9) - along.begin();
      const double end = distance[std::min(i, distance.size() - 1)];
      StretchSchedule& st = s.stretches[k];
      st.length = end - begin;
      if (st.arrive > st.depart) st.speed = st.length / (st.arrive - st.depart);
      begin = end;
    }
    s.route = std::move(route);
    s.route_distance = std::move(distance);
  }

  const Scene& scene_;
  const std::vector<std::vector<MotionRange>>& ranges_;
  std::vector<CharacterSchedule>& schedules_;
  std::vector<SceneCharacter> work_;  // the scene with the sync's edits
  std::map<std::string, int> index_;
  std::vector<std::vector<bool>> may_wait_;
  std::vector<std::vector<StepAside>> asides_;
  std::vector<std::vector<std::string>> notes_;
  std::vector<std::pair<int, int>> meet_pairs_;
  std::vector<std::pair<std::string, ArriveTogether>> implied_;  // a meeting's arrivals
  std::vector<std::vector<glm::dvec2>> positions_;               // per character, per frame
  int until_ = 0;                // the frame up to which the conflict being solved must be clear
  std::vector<double> delayed_;  // s, per character: the delays the conflicts gave it
  // The reserved tracks: (frame, cell) -> the characters moving there; (cell) -> the characters
  // standing there at their end, from their last sample on.
  std::unordered_map<uint64_t, std::vector<int>> cells_;
  std::unordered_map<uint64_t, std::vector<int>> rest_;
  std::vector<bool> reserved_;
};

}  // namespace

Status SynchronizeSchedules(const Scene& scene, const std::vector<std::vector<MotionRange>>& ranges,
                            std::vector<CharacterSchedule>* schedules) {
  if (schedules == nullptr || schedules->size() != scene.characters.size() ||
      ranges.size() != scene.characters.size()) {
    return Status::InvalidArgument("sync: one schedule and one range list per character");
  }
  if (!(scene.fps > 0.0) || !std::isfinite(scene.fps)) {
    return Status::InvalidArgument("fps must be positive");
  }
  std::vector<CharacterSchedule> work = *schedules;
  Controller controller(scene, ranges, &work);
  MOTIONKB_RETURN_IF_ERROR(controller.Run());
  *schedules = std::move(work);
  return Status::Ok();
}

}  // namespace motionkb
