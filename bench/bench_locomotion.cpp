#include "bench/bench_locomotion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "base/angles.h"
#include "base/json_text.h"
#include "base/statistics.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/motion_quality.h"
#include "query/pose.h"
#include "query/synthesis.h"

namespace motionkb {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

int Fail(const std::string& message) {
  std::fprintf(stderr, "motionkb: %s\n", message.c_str());
  return 1;
}

// The sweep's medians: NaN (null in the JSON) when no target gave a sample, where base's Median
// says 0, which would read as a perfect result.
double MedianOrNan(const std::vector<double>& v) { return v.empty() ? NAN : Median(v); }

double Max(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  return m;
}

template <class F>
double MedianMicros(int repeat, F&& f) {
  std::vector<double> times;
  times.reserve(repeat);
  for (int r = 0; r < repeat; ++r) {
    const auto start = Clock::now();
    f();
    times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  return Median(times);
}

// The "timing" section: the one-second phase-aligned blend of the sources chosen for `request`
// (with and without foot planting, with measure-and-correct), each the median of `repeat`
// runs, beside the same-run baseline of sampling and blending those sources at clip time;
// null when no sources are chosen for it, an error when their cycles cannot be read.
Result<json> TimeCycleBlend(Library& library, const ClipIndex& index,
                            const SynthesisRequest& request, int repeat) {
  auto chosen = ChooseSources(index, request);
  if (!chosen.ok()) return json(nullptr);
  auto loaded = LoadCycles(library, *chosen);
  if (!loaded.ok()) return loaded.status();
  BlendOptions one_second;
  one_second.duration = 1.0;
  BlendOptions no_ik = one_second;
  no_ik.plant_feet = false;
  const auto& cycles = loaded->cycles;
  const auto& weights = loaded->weights;
  const double blend = MedianMicros(repeat, [&] {
    auto clip = BlendCycles(cycles, weights, one_second);
    if (!clip.ok()) std::abort();
  });
  const double blend_no_ik = MedianMicros(repeat, [&] {
    auto clip = BlendCycles(cycles, weights, no_ik);
    if (!clip.ok()) std::abort();
  });
  auto skate_of = [&](const BlendOptions& o) -> double {
    auto clip = BlendCycles(cycles, weights, o);
    ClipAnalysis a;
    const Skeleton& skeleton = *cycles.front().skeleton;
    if (!clip.ok() || !AnalyzeClip(skeleton, *clip, cycles.front().feet, {}, &a).ok()) {
      return NAN;
    }
    auto skate = MeasureFootSkate(skeleton, *clip, cycles.front().feet, a);
    return skate.ok() ? skate->mean_cm : NAN;
  };
  BlendOptions four_seconds = one_second, four_no_ik = no_ik;
  four_seconds.duration = four_no_ik.duration = 4.0;
  const double skate_planted = skate_of(four_seconds), skate_free = skate_of(four_no_ik);
  const double corrected = MedianMicros(std::max(1, repeat / 4), [&] {
    auto r = SynthesizeFromCycles(cycles, weights, request.speed, request.turn_rate, 1.0, true);
    if (!r.ok()) std::abort();
  });
  // Baseline: the same frames sampled and blended at plain clip time, nothing else.
  const Clip& first = *cycles.front().clip;
  const int joints = first.joint_count;
  const int frames = static_cast<int>(std::lround(first.fps)) + 1;
  std::vector<std::vector<glm::quat>> rot(cycles.size(), std::vector<glm::quat>(joints));
  std::vector<std::vector<glm::vec3>> tr(cycles.size(), std::vector<glm::vec3>(joints));
  std::vector<glm::vec3> roots(cycles.size());
  std::vector<PoseView> views(cycles.size());
  std::vector<glm::quat> out_rot(joints);
  std::vector<glm::vec3> out_tr(joints);
  glm::vec3 out_root;
  std::vector<glm::quat> sink(static_cast<size_t>(frames) * joints);
  const double baseline = MedianMicros(repeat, [&] {
    for (int f = 0; f < frames; ++f) {
      for (size_t i = 0; i < cycles.size(); ++i) {
        const PreparedCycle& c = cycles[i];
        const double t = c.cycle.first / c.clip->fps + f / first.fps;
        if (!SamplePose(*c.clip, *c.skeleton, t, TimeWrap::kClamp,
                        PoseSpan{&roots[i], rot[i], tr[i]})
                 .ok()) {
          std::abort();
        }
        views[i] = PoseView{roots[i], rot[i], tr[i]};
      }
      if (!BlendPoses(views, weights, {}, PoseSpan{&out_root, out_rot, out_tr}).ok()) {
        std::abort();
      }
      std::copy(out_rot.begin(), out_rot.end(), sink.begin() + static_cast<ptrdiff_t>(f) * joints);
    }
  });
  json names = json::array();
  for (size_t i = 0; i < chosen->size(); ++i) {
    names.push_back({{"clip", (*chosen)[i].clip_name},
                     {"segment", (*chosen)[i].segment},
                     {"weight", (*chosen)[i].weight}});
  }
  json timing = {{"what", "one-second phase-aligned cycle (" + std::to_string(frames) +
                              " frames) from the sources below, one core, median of runs"},
                 {"sources", names},
                 {"joints", joints},
                 {"repeat", repeat},
                 {"blend_us", blend},
                 {"blend_without_foot_planting_us", blend_no_ik},
                 {"blend_measure_correct_us", corrected},
                 {"baseline_sample_and_blend_us", baseline},
                 {"foot_skate_cm_4s",
                  {{"planted", skate_planted},
                   {"without_planting", skate_free},
                   {"worst_source", loaded->worst_source_skate_cm}}}};
  return timing;
}

}  // namespace

int RunSynthBenchmark(const BenchSynthArgs& args) {
  OpenOptions open;
  open.create_if_missing = false;
  open.read_only = true;
  auto library = Library::Open(args.library, open);
  if (!library.ok()) return Fail(library.status().message());
  auto index = ClipIndex::Load(**library);
  if (!index.ok()) return Fail(index.status().message());
  SynthesisRequest base;
  base.types = args.types;
  for (const std::string& text : args.tags) {
    const size_t eq = text.find('=');
    TagFilter tag{text.substr(0, eq), std::nullopt};
    if (eq != std::string::npos) tag.value = text.substr(eq + 1);
    base.tags.push_back(tag);
  }
  base.duration = args.duration;
  base.speed = 1.0;
  Coverage cover;
  auto probe = ChooseSources(*index, base, &cover);
  if (!probe.ok() && cover.cycles == 0) return Fail(probe.status().message());
  const double turn0 = std::clamp(0.0, cover.turn_min, cover.turn_max);
  const double mid_speed = 0.5 * (cover.speed_min + cover.speed_max);

  json sweeps = json::object();
  std::optional<SynthesisRequest> timing_request;
  std::vector<double> synth_micros;
  for (const char* sweep : {"speed", "turn_rate"}) {
    const bool speed_sweep = std::string(sweep) == "speed";
    std::vector<double> speed_errors, turn_errors, cycle_errors;
    json rows = json::array();
    for (int k = 0; k < args.targets; ++k) {
      const double f = (k + 0.5) / args.targets;
      SynthesisRequest request = base;
      request.speed =
          speed_sweep ? cover.speed_min + f * (cover.speed_max - cover.speed_min) : mid_speed;
      request.turn_rate =
          speed_sweep ? turn0 : cover.turn_min + f * (cover.turn_max - cover.turn_min);
      const auto start = Clock::now();
      auto result = Synthesize(**library, *index, request);
      synth_micros.push_back(
          std::chrono::duration<double, std::micro>(Clock::now() - start).count());
      if (!result.ok()) {
        rows.push_back({{"speed", request.speed},
                        {"turn_rate_deg_per_s", request.turn_rate / kDeg},
                        {"error", result.status().message()}});
        speed_errors.push_back(INFINITY);
        continue;
      }
      const double speed_error =
          100.0 * std::abs(result->measured_speed - request.speed) / request.speed;
      const double turn_error = std::abs(result->measured_turn_rate - request.turn_rate) / kDeg;
      speed_errors.push_back(speed_error);
      turn_errors.push_back(turn_error);
      // The cycles' chord speed (net travel, no sway), a second measure of the same result.
      ClipAnalysis measured;
      double cycle_speed = NAN;
      if (AnalyzeClip(result->skeleton, result->clip, DetectFeet(result->skeleton), {}, &measured)
              .ok()) {
        std::vector<double> speeds;
        for (const GaitCycle& c : measured.cycles) speeds.push_back(c.facts.speed);
        cycle_speed = MedianOrNan(speeds);
      }
      cycle_errors.push_back(100.0 * std::abs(cycle_speed - request.speed) / request.speed);
      // Time the three-source blend nearest the middle of the range.
      if (speed_sweep && result->sources.size() == 3 &&
          (!timing_request ||
           std::abs(request.speed - mid_speed) < std::abs(timing_request->speed - mid_speed))) {
        timing_request = request;
      }
      rows.push_back({{"speed", request.speed},
                      {"turn_rate_deg_per_s", request.turn_rate / kDeg},
                      {"measured_speed", result->measured_speed},
                      {"measured_turn_rate_deg_per_s", result->measured_turn_rate / kDeg},
                      {"speed_error_pct", speed_error},
                      {"cycle_speed", cycle_speed},
                      {"turn_rate_error_deg_per_s", turn_error},
                      {"sources", result->sources.size()},
                      {"correction_rounds", result->corrections},
                      {"time_scale", result->time_scale},
                      {"travel_scale", result->travel_scale},
                      {"foot_skate_cm", result->skate.mean_cm},
                      {"worst_source_skate_cm", result->worst_source_skate_cm}});
    }
    sweeps[sweep] = {
        {"targets", rows},
        {"speed_error_pct", {{"max", Max(speed_errors)}, {"median", MedianOrNan(speed_errors)}}},
        {"cycle_speed_error_pct",
         {{"max", Max(cycle_errors)}, {"median", MedianOrNan(cycle_errors)}}},
        {"turn_rate_error_deg_per_s",
         {{"max", Max(turn_errors)}, {"median", MedianOrNan(turn_errors)}}}};
  }

  if (!timing_request) {
    timing_request = base;
    timing_request->speed = mid_speed;
    timing_request->turn_rate = turn0;
  }
  auto timing = TimeCycleBlend(**library, *index, *timing_request, args.repeat);
  if (!timing.ok()) return Fail(timing.status().message());
  json out = {{"library", args.library},
              {"types", args.types},
              {"tags", args.tags},
              {"coverage",
               {{"cycles", cover.cycles},
                {"speed_min", cover.speed_min},
                {"speed_max", cover.speed_max},
                {"turn_rate_min_deg_per_s", cover.turn_min / kDeg},
                {"turn_rate_max_deg_per_s", cover.turn_max / kDeg}}},
              {"duration", args.duration},
              {"sweeps", sweeps},
              {"synthesize_with_library_reads_us", {{"median", MedianOrNan(synth_micros)}}},
              {"timing", *timing}};
  std::cout << JsonText(out, 2) << '\n';
  return 0;
}

}  // namespace motionkb
