#include "bench/bench_plan.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/json_text.h"
#include "base/statistics.h"
#include "query/scene_timing.h"

namespace motionkb {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

// One crowd: `count` walkers on random paths of about `seconds` at the typical walking speed
// in a `side` m square.
struct CrowdSpec {
  const char* name;
  int count;
  double seconds;
  double side;
  uint64_t seed;
};

// A walk as the sample library's walks reach it (docs/scene.md's figures): 0.8..1.6 m/s.
MotionRange Walk() {
  MotionRange r;
  r.motion = "walk";
  r.cycles = 3;
  r.min_speed = 0.8;
  r.typical_speed = 1.2;
  r.max_speed = 1.6;
  r.max_turn_rate = 0.5;
  return r;
}

// Starts at least 1 m apart (closer ones are refused); waypoints drawn until the path is
// `seconds` long at the typical speed; priorities 0..2. A 64-bit LCG, not <random>'s
// distributions, so that every standard library draws the same scene.
Scene RandomCrowd(const CrowdSpec& spec) {
  uint64_t state = spec.seed;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / static_cast<double>(1ull << 53);
  };
  Scene scene;
  std::vector<glm::dvec2> starts;
  while (static_cast<int>(starts.size()) < spec.count) {
    const glm::dvec2 p(next() * spec.side, next() * spec.side);
    bool apart = true;
    for (const glm::dvec2& q : starts) apart = apart && glm::length(p - q) >= 1.0;
    if (apart) starts.push_back(p);
  }
  const double length = Walk().typical_speed * spec.seconds;
  for (int c = 0; c < spec.count; ++c) {
    SceneCharacter ch;
    ch.name = "C" + std::to_string(c);
    ch.start_position = starts[c];
    ch.priority = static_cast<int>(next() * 3.0);
    glm::dvec2 at = starts[c];
    double walked = 0.0;
    while (walked < length) {
      SceneStretch s;
      s.to = {next() * spec.side, next() * spec.side};
      s.motion = "walk";
      walked += glm::length(s.to - at);
      at = s.to;
      ch.path.push_back(s);
    }
    scene.characters.push_back(std::move(ch));
  }
  return scene;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

json MeasureCrowd(const CrowdSpec& spec, int repeat) {
  const Scene scene = RandomCrowd(spec);
  std::vector<std::vector<MotionRange>> ranges;
  size_t points = 0;
  for (const SceneCharacter& c : scene.characters) {
    ranges.emplace_back(c.path.size(), Walk());
    points += c.path.size();
  }
  std::vector<double> schedule_ms, sync_ms, sample_ms;
  Status status;
  std::vector<CharacterSchedule> result;
  for (int run = 0; run < repeat; ++run) {
    const auto t0 = Clock::now();
    auto schedules = ScheduleScene(scene, ranges);
    const auto t1 = Clock::now();
    if (!schedules.ok()) {
      status = schedules.status();
      break;
    }
    std::vector<CharacterSchedule> before = *schedules;
    status = SynchronizeSchedules(scene, ranges, &*schedules);
    const auto t2 = Clock::now();
    // Baseline: every (synchronized) schedule sampled once at the fps.
    double keep = 0.0;
    for (const CharacterSchedule& s : *schedules) {
      const int frames = static_cast<int>((s.stretches.back().leave + 1.0) * scene.fps) + 1;
      for (int f = 0; f < frames; ++f) keep += ScheduledPosition(s, f / scene.fps).x;
    }
    const auto t3 = Clock::now();
    asm volatile("" : : "r"(&keep) : "memory");
    schedule_ms.push_back(Ms(t1 - t0));
    sync_ms.push_back(Ms(t2 - t1));
    sample_ms.push_back(Ms(t3 - t2));
    result = std::move(*schedules);
  }
  json out;
  out["input"] = {{"characters", spec.count},
                  {"path_seconds_at_typical_speed", spec.seconds},
                  {"square_m", spec.side},
                  {"waypoints", points},
                  {"seed", spec.seed},
                  {"fps", scene.fps},
                  {"speeds_m_s", "0.8..1.6, typical 1.2"}};
  out["solved"] = status.ok();
  if (!status.ok()) out["refused"] = status.ToString();
  if (schedule_ms.empty()) return out;
  double character_seconds = 0.0, closest = 1e30;
  size_t yielded = 0, adjustments = 0;
  for (const CharacterSchedule& s : result) {
    character_seconds += s.stretches.back().leave;
    yielded += s.adjustments.empty() ? 0 : 1;
    adjustments += s.adjustments.size();
  }
  if (status.ok()) {
    // The check the tests make: the closest any pair comes, sampled at the fps.
    double end = 0.0;
    for (const CharacterSchedule& s : result) end = std::max(end, s.stretches.back().leave + 1.0);
    for (int f = 0; f <= end * scene.fps; ++f) {
      std::vector<glm::dvec2> at;
      at.reserve(result.size());
      for (const CharacterSchedule& s : result) at.push_back(ScheduledPosition(s, f / scene.fps));
      for (size_t a = 0; a < at.size(); ++a) {
        for (size_t b = a + 1; b < at.size(); ++b)
          closest = std::min(closest, glm::length(at[a] - at[b]));
      }
    }
    out["closest_pair_m"] = closest;
  }
  const double schedule = Median(schedule_ms), sync = Median(sync_ms), sample = Median(sample_ms);
  out["runs"] = schedule_ms.size();
  out["character_seconds"] = character_seconds;
  out["characters_that_yielded"] = yielded;
  out["adjustments"] = adjustments;
  out["schedule_ms"] = schedule;
  out["sync_ms"] = sync;
  out["schedule_plus_sync_ms"] = schedule + sync;
  out["schedule_plus_sync_us_per_character_second"] = 1e3 * (schedule + sync) / character_seconds;
  out["baseline_sample_all_ms"] = sample;
  out["baseline_sample_all_us_per_character_second"] = 1e3 * sample / character_seconds;
  return out;
}

}  // namespace

int RunPlanBenchmark(const BenchPlanArgs& args) {
  // The two sizes, and between them a crowd as dense as the sync's crowd test; the targets
  // (2 x 30 s <= 20 ms, 100 x 60 s <= 2 s) are for the whole plan, of which this is the timing
  // half.
  const CrowdSpec crowds[] = {
      {"2x30s", 2, 30.0, 20.0, 1}, {"20x30s", 20, 30.0, 30.0, 1}, {"100x60s", 100, 60.0, 60.0, 1}};
  json out;
  out["benchmark"] = "plan";
  out["measures"] = "ScheduleScene + SynchronizeSchedules (not the baking: PlanJob)";
  for (const CrowdSpec& spec : crowds) out[spec.name] = MeasureCrowd(spec, args.repeat);
  std::cout << JsonText(out, 2) << '\n';
  return 0;
}

}  // namespace motionkb
