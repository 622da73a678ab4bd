#include "app/fit_steps.h"

#include <algorithm>
#include <cmath>

#include "base/angles.h"
#include "motion/clip_analysis.h"
#include "motion/group_path.h"
#include "query/search.h"

namespace motionkb {
namespace {

using nlohmann::json;

json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// kInvalidArgument "<spelled setting> <message>", naming it in `bad`.
Status Bad(const SettingSpelling& spell, const char* setting, const std::string& message,
           std::string* bad) {
  if (bad != nullptr) *bad = setting;
  return Status::InvalidArgument(spell(setting) + " " + message);
}

// The step and cadence ranges the request leaves open (both 0): the library's strides and
// cadences for `gait` in the clip's group, when it has at least two cycles that differ; else
// step control's defaults. Sets out.request's ranges and out's range sources.
Status ChooseRanges(const ClipIndex& index, const ClipInfo& info, GaitClass gait,
                    FitStepsOutcome& out) {
  StepRequest& request = out.request;
  out.range_source = "the cycle's step +-20%";
  out.cadence_range_source = "the cycle's cadence +-20%";
  const bool library_steps = request.min_step == 0.0 && request.max_step == 0.0;
  const bool library_cadences = request.min_cadence == 0.0 && request.max_cadence == 0.0;
  if (library_steps || library_cadences) {
    // The ranges: the library's strides and cadences for this gait in the clip's group.
    SearchQuery query;
    if (!info.group.empty()) query.types = {info.group};
    query.gaits = {gait};
    query.level = SearchLevel::kSegments;
    query.limit = 100000;
    auto found = Search(index, query);
    if (!found.ok()) return found.status();
    double lo = INFINITY, hi = -INFINITY, clo = INFINITY, chi = -INFINITY;
    for (const SearchHit& h : found->hits) {
      const double stride = h.facts[static_cast<int>(Fact::kStride)];
      const double cadence = h.facts[static_cast<int>(Fact::kCadence)];
      if (std::isfinite(stride)) {
        lo = std::min(lo, stride / 2.0);
        hi = std::max(hi, stride / 2.0);
      }
      if (std::isfinite(cadence)) {
        clo = std::min(clo, cadence);
        chi = std::max(chi, cadence);
      }
    }
    const std::string source = "the " + std::string(GaitClassName(gait)) + " cycles of " +
                               (info.group.empty() ? std::string("the library") : info.group);
    if (library_steps && found->hits.size() >= 2 && lo < hi) {
      request.min_step = lo;
      request.max_step = hi;
      out.range_source = source;
    }
    if (library_cadences && found->hits.size() >= 2 && clo < chi) {
      request.min_cadence = clo;
      request.max_cadence = chi;
      out.cadence_range_source = source;
    }
  }
  return Status::Ok();
}

}  // namespace

Status FitStepsSettings::Validate(const SettingSpelling& spell, std::string* bad) const {
  if (!(distance > 0.0) || !std::isfinite(distance)) {
    return Bad(spell, "distance", "must be a positive number of metres", bad);
  }
  if (steps < 0) return Bad(spell, "steps", "must be >= 0 (0: chosen)", bad);
  if (cycle < -1) return Bad(spell, "cycle", "must be a gait cycle's number >= 0", bad);
  for (const auto& [name, value] :
       {std::pair{"min_step", min_step}, std::pair{"max_step", max_step}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Bad(spell, name, "must be a positive number of metres", bad);
    }
  }
  if (min_step > 0.0 && max_step > 0.0 && min_step > max_step) {
    return Bad(spell, "max_step", "is less than " + spell("min_step"), bad);
  }
  if (!(time >= 0.0) || !std::isfinite(time)) {
    return Bad(spell, "time", "must be a number of seconds >= 0 (0: the cycle's pace)", bad);
  }
  for (const auto& [name, value] :
       {std::pair{"min_cadence", min_cadence}, std::pair{"max_cadence", max_cadence}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Bad(spell, name, "must be a positive number of steps per minute", bad);
    }
    if (value > 0.0 && time == 0.0) {
      return Bad(spell, name, "applies with " + spell("time"), bad);
    }
  }
  if (min_cadence > 0.0 && max_cadence > 0.0 && min_cadence > max_cadence) {
    return Bad(spell, "max_cadence", "is less than " + spell("min_cadence"), bad);
  }
  if (!(hold_seconds >= 0.0) || !std::isfinite(hold_seconds)) {
    return Bad(spell, "hold_seconds", "must be a number of seconds >= 0", bad);
  }
  return Status::Ok();
}

Result<FitStepsOutcome> FitStepsOfClip(Library& library, const ClipIndex& index,
                                       const ClipInfo& info, const FitStepsSettings& settings,
                                       const SettingSpelling& spell, std::string* bad) {
  MOTIONKB_RETURN_IF_ERROR(settings.Validate(spell, bad));
  FitStepsOutcome out;
  out.info = info;
  auto clip = library.ReadClip(info.id);
  if (!clip.ok()) return clip.status();
  auto skeleton = library.GetSkeleton(clip->skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  out.skeleton = std::move(skeleton).value();
  auto analysis = library.GetClipAnalysis(info.id);
  if (!analysis.ok()) return analysis.status();
  auto feet = library.FeetOf(out.skeleton);
  if (!feet.ok()) return feet.status();
  const int cycles = static_cast<int>(analysis->cycles.size());
  if (cycles == 0) {
    return Status::FailedPrecondition("clip '" + info.name + "' has no gait cycle (" +
                                      GaitClassName(analysis->gait) +
                                      "); step control needs a walk or a run");
  }
  if (settings.cycle >= cycles) {
    return Bad(spell, "cycle",
               std::to_string(settings.cycle) + " is not one of clip '" + info.name + "'s " +
                   std::to_string(cycles) + " gait cycles (0.." + std::to_string(cycles - 1) + ")",
               bad);
  }
  out.cycle = settings.cycle >= 0 ? settings.cycle : cycles / 2;
  auto prepared = PrepareCycle(CycleSource{&*clip, &out.skeleton, &*analysis, out.cycle, *feet});
  if (!prepared.ok()) return prepared.status();

  StepRequest& request = out.request;
  request.distance = settings.distance;
  request.steps = settings.steps;
  request.min_step = settings.min_step;
  request.max_step = settings.max_step;
  request.time = settings.time;
  request.min_cadence = settings.min_cadence;
  request.max_cadence = settings.max_cadence;
  request.hold_seconds = settings.hold_seconds;
  MOTIONKB_RETURN_IF_ERROR(ChooseRanges(index, info, prepared->cycle.gait, out));
  // From and to standing: the same fit, eased from and to rest (query/start_stop.h).
  std::optional<StartStopResult> eased;
  if (settings.from_standing || settings.to_standing) {
    StartStopJob job;
    job.cycle = &*prepared;
    job.steps = request;
    job.from_standing = settings.from_standing;
    job.to_standing = settings.to_standing;
    job.rest_after = settings.hold_seconds;
    auto ran = job.Run();
    if (!ran.ok()) {
      if (bad != nullptr && ran.status().code() == StatusCode::kInvalidArgument) {
        *bad = settings.steps > 0 ? "steps" : settings.time > 0.0 ? "time" : "distance";
      }
      return ran.status();
    }
    eased = std::move(ran).value();
  }
  auto result = eased ? Result<StepResult>(eased->walk) : FitSteps(*prepared, request);
  if (!result.ok()) {
    if (bad != nullptr) {
      *bad = settings.steps > 0 ? "steps" : settings.time > 0.0 ? "time" : "distance";
    }
    return result.status();
  }
  out.result = std::move(result).value();
  if (eased) {
    out.result.clip = eased->clip;
    out.result.time = eased->arrival_time;
    out.result.travelled = eased->travelled;
    out.result.end_error = eased->end_error;
    out.result.lateral = eased->lateral;
    out.start_stop = std::move(eased);
  }
  out.min_step = out.result.min_step;
  out.max_step = out.result.max_step;
  out.min_cadence = out.result.min_cadence;
  out.max_cadence = out.result.max_cadence;
  ClipAnalysis measured;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(out.skeleton, out.result.clip, *feet, {}, &measured));
  out.steps_counted = measured.step_count;
  out.measured_stride = measured.facts.stride;
  out.measured_cadence = measured.facts.cadence;
  out.measured_turn_rate = measured.facts.turn_rate;
  out.result.clip.name = info.name + "-steps";
  out.result.clip.description =
      "fit-steps: " + info.name + " over " + std::to_string(settings.distance) + " m";
  return out;
}

Result<FoundCycle> FindGaitCycle(const ClipIndex& index, const CycleSearch& search,
                                 const SettingSpelling& spell, std::string* bad) {
  SearchQuery query;
  query.level = SearchLevel::kSegments;
  query.limit = 1;
  for (size_t i = 0; i < search.types.size(); ++i) {
    auto normalized = NormalizeGroupPath(search.types[i]);
    if (!normalized.ok()) {
      const std::string setting = "types[" + std::to_string(i) + "]";
      if (bad != nullptr) *bad = setting;
      return Status::InvalidArgument(spell(setting) + ": " + normalized.status().message());
    }
    query.types.push_back(std::move(normalized).value());
  }
  query.with_tags = search.tags;
  query.gaits = {GaitClass::kWalk, GaitClass::kRun};
  if (!search.gait.empty()) {
    auto gait = ParseGaitClass(search.gait);
    if (!gait.ok() || (*gait != GaitClass::kWalk && *gait != GaitClass::kRun)) {
      if (bad != nullptr) *bad = "gait";
      return Status::InvalidArgument(spell("gait") + ": expected walk or run, found '" +
                                     search.gait + "'");
    }
    query.gaits = {*gait};
  }
  if (!(search.speed > 0.0) || !std::isfinite(search.speed)) {
    return Bad(spell, "speed", "must be a positive number of m/s", bad);
  }
  FactTarget target;
  target.fact = Fact::kSpeed;
  target.value = search.speed;
  query.targets.push_back(target);
  MOTIONKB_RETURN_IF_ERROR(ValidateQuery(query));
  auto found = Search(index, query);
  if (!found.ok()) return found.status();
  if (found->hits.empty()) return Status::NotFound("no stored walk or run cycle matches");
  return FoundCycle{found->hits.front().clip_id, found->hits.front().segment};
}

json FitStepsFactsJson(const FitStepsOutcome& o) {
  const StepResult& r = o.result;
  return {{"source", {{"clip", o.info.name}, {"clip_id", o.info.id}, {"cycle", o.cycle}}},
          {"distance", o.request.distance},
          {"time", o.request.time > 0.0 ? json(o.request.time) : json(nullptr)},
          {"steps", r.steps},
          {"steps_counted", o.steps_counted},
          {"step_length", r.step_length},
          {"step", r.step},
          {"stride", r.stride},
          {"cadence", r.cadence},
          {"cycle_step", r.cycle_step},
          {"cycle_cadence", r.cycle_cadence},
          {"step_range", {o.min_step, o.max_step}},
          {"step_range_source", o.range_source},
          {"cadence_range", {o.min_cadence, o.max_cadence}},
          {"cadence_range_source", o.cadence_range_source},
          {"travel_scale", r.travel_scale},
          {"time_scale", r.time_scale},
          {"removed_turn_rate_deg_per_s", Degrees(r.removed_turn)},
          {"arrival_time", r.time},
          {"travelled", Number(r.travelled)},
          {"end_error", Number(r.end_error)},
          {"end_error_cm", Number(100.0 * r.end_error)},
          {"lateral_m", Number(r.lateral)},
          {"measured",
           {{"stride", Number(o.measured_stride)},
            {"cadence", Number(o.measured_cadence)},
            {"turn_rate_deg_per_s", Number(Degrees(o.measured_turn_rate))}}},
          {"frames", r.clip.frame_count()},
          {"from_standing", o.start_stop && o.start_stop->start_seconds > 0.0},
          {"to_standing", o.start_stop && o.start_stop->stop_seconds > 0.0},
          {"start_stop", o.start_stop ? json{{"start_s", o.start_stop->start_seconds},
                                             {"stop_s", o.start_stop->stop_seconds},
                                             {"cruise_rate", o.start_stop->cruise_rate},
                                             {"peak_speed", o.start_stop->peak_speed},
                                             {"start_speed", o.start_stop->start_speed},
                                             {"end_speed", o.start_stop->end_speed}}
                                      : json(nullptr)}};
}

}  // namespace motionkb
