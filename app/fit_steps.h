#pragma once
// `motionkb fit-steps` and POST /v1/blend operation fit_steps: a stored clip's gait over a
// distance in whole steps (query/step_control.h), the step and cadence ranges from the
// library, the analysis of the result, and its JSON. Each shell parses its own syntax and
// spells the settings its own way in messages (app/setting_spelling.h).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/setting_spelling.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/search.h"
#include "query/start_stop.h"
#include "query/step_control.h"

namespace motionkb {

// Step control's settings as the flags and the fields give them.
struct FitStepsSettings {
  double distance = 0.0;  // m, > 0
  int steps = 0;          // 0: chosen
  int cycle = -1;         // the clip's gait cycle; -1: the middle one
  // m; both 0: the range of the library's strides for the cycle's gait in the clip's group
  // (else, as one 0 alone, step control's default of the cycle's step +-20%)
  double min_step = 0.0, max_step = 0.0;
  double time = 0.0;  // s, >= 0: arrival this long after the start; 0: the cycle's pace
  // steps/min, with `time`; both 0: the range of the library's cadences for the cycle's gait
  // in the clip's group (else, as one 0 alone, the cycle's cadence +-20%)
  double min_cadence = 0.0, max_cadence = 0.0;
  double hold_seconds = 0.25;  // s, >= 0
  // Start at rest / stop to rest (query/start_stop.h): the walk accelerates over its first step
  // from 0.5 s standing, slows over its last, and stands hold_seconds at the end.
  bool from_standing = false, to_standing = false;

  // kInvalidArgument naming the first setting out of range as `spell` does; `bad` (optional)
  // gets its name: distance, steps, cycle, min_step, max_step, time, min_cadence, max_cadence
  // or hold_seconds. (Whether `cycle` is one of the clip's is FitStepsOfClip's to say.)
  Status Validate(const SettingSpelling& spell, std::string* bad = nullptr) const;
};

// What FitStepsOfClip made.
struct FitStepsOutcome {
  ClipInfo info;      // the source clip
  Skeleton skeleton;  // its skeleton (the result's)
  int cycle = 0;      // the gait cycle used
  StepRequest request;
  double min_step = 0.0, max_step = 0.0;        // the step range in effect
  double min_cadence = 0.0, max_cadence = 0.0;  // the cadence range in effect
  std::string range_source;                     // where the step range came from, for people
  std::string cadence_range_source;             // where the cadence range came from
  StepResult result;                            // result.clip is named "<clip>-steps"
  // With from_standing or to_standing: the eased motion; result is then its fit with the clip,
  // time (arrival: the final rest's first frame), travelled, end_error and lateral of it.
  std::optional<StartStopResult> start_stop;
  // The analysis of the result (its frames): steps it counts, and its stride (m), cadence
  // (steps/min) and turn rate (rad/s; NaN when not measured).
  int steps_counted = 0;
  double measured_stride = 0.0, measured_cadence = 0.0, measured_turn_rate = 0.0;
};

// The stored clip `info` fit to a distance in whole steps (query/step_control.h), the step
// range from `index` as FitStepsSettings says. kFailedPrecondition when the clip has no gait
// cycle; kInvalidArgument naming the setting (as FitStepsSettings::Validate does) when one is
// out of range or `cycle` is not one of the clip's, or naming the ranges when the distance (and
// time) does not fit them in whole steps (`bad`: steps when they were given, else time when
// given, else distance).
Result<FitStepsOutcome> FitStepsOfClip(Library& library, const ClipIndex& index,
                                       const ClipInfo& info, const FitStepsSettings& settings,
                                       const SettingSpelling& spell, std::string* bad = nullptr);

// What fit_steps takes instead of a clip (POST /v1/blend's "search"): the stored walk or run
// cycle nearest a speed among those of the types, tags and gait named.
struct CycleSearch {
  std::vector<std::string> types;  // group paths as given (normalised here); none: every group
  std::vector<TagFilter> tags;     // the cycle's clip carries these
  std::string gait;                // walk or run; "": either
  double speed = 0.0;              // m/s, > 0
};

// The cycle found: its clip and its number within the clip (FitStepsSettings::cycle).
struct FoundCycle {
  int64_t clip_id = 0;
  int cycle = 0;
};

// The nearest cycle by speed in `index`. kInvalidArgument naming the setting as `spell` does,
// `bad` (optional) getting its name: types[i] (not a group path), gait (not walk or run) or
// speed; ValidateQuery's errors (query/search.h); kNotFound when no stored walk or run cycle
// matches.
Result<FoundCycle> FindGaitCycle(const ClipIndex& index, const CycleSearch& search,
                                 const SettingSpelling& spell, std::string* bad = nullptr);

// source {clip, clip_id, cycle} (the clip and gait cycle fit), distance, time (asked; null
// when not), steps, steps_counted, step_length, step, stride, cadence (the result's),
// cycle_step, cycle_cadence, step_range, step_range_source, cadence_range,
// cadence_range_source, travel_scale, time_scale, removed_turn_rate_deg_per_s, arrival_time,
// travelled, end_error (m), end_error_cm, lateral_m, measured {stride, cadence,
// turn_rate_deg_per_s} (the analysis of the frames), frames. The service's spelling (its
// "clip" is the result): `fit-steps --json` answers the same.
nlohmann::json FitStepsFactsJson(const FitStepsOutcome& outcome);

}  // namespace motionkb
