#include "api/cli/cli_locomotion.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "api/cli/cli_support.h"
#include "app/clip_output.h"
#include "app/fit_steps.h"
#include "app/setting_spelling.h"
#include "app/synthesize_locomotion.h"
#include "base/angles.h"
#include "db/clip_index.h"
#include "db/library.h"

namespace motionkb {

struct LocomotionCommands {
  // synth
  std::vector<std::string> types;
  std::vector<std::string> tags;
  std::string gait;
  double speed = 0.0;
  double turn_rate_deg = 0.0;
  double duration = 0.0;
  int sources = 3;
  bool raw = false;
  ClipOutput synth_output;
  // fit-steps
  std::string clip;
  double distance = 0.0;
  int steps = 0;
  int cycle = -1;
  double min_step = 0.0, max_step = 0.0, hold = 0.25;
  double time = 0.0, min_cadence = 0.0, max_cadence = 0.0;
  bool from_standing = false, to_standing = false;
  ClipOutput steps_output;
};

namespace {

using nlohmann::json;

Result<TagFilter> ParseTag(const std::string& text) {
  const size_t eq = text.find('=');
  TagFilter tag;
  tag.key = text.substr(0, eq);
  if (eq != std::string::npos) tag.value = text.substr(eq + 1);
  if (tag.key.empty()) return Status::InvalidArgument("--tag '" + text + "' has no key");
  return tag;
}

// A made clip's --json answer: the use case's view plus output (the file written, "" for none)
// and, when saved, clip_id (as the service answers a save).
void PrintMadeJson(json out, const ClipOutput& output, int64_t saved) {
  out["output"] = output.path;
  if (saved != 0) out["clip_id"] = saved;
  PrintJson(out);
}

// The lines a made clip's text answer ends with: where it was written and saved.
void PrintWritten(const ClipOutput& output, int64_t saved) {
  if (!output.path.empty()) std::printf("wrote %s\n", output.path.c_str());
  if (saved != 0) std::printf("saved as clip #%lld\n", static_cast<long long>(saved));
}

// The flags into the use case's request; kInvalidArgument for a --tag without a key.
Result<LocomotionRequest> SynthRequestOf(const LocomotionCommands& a) {
  LocomotionRequest request;
  request.types = a.types;
  for (const std::string& text : a.tags) {
    auto tag = ParseTag(text);
    if (!tag.ok()) return tag.status();
    request.tags.push_back(std::move(tag).value());
  }
  request.gait = a.gait;
  request.speed = a.speed;
  request.turn_rate_deg = a.turn_rate_deg;
  request.duration = a.duration;
  request.max_sources = a.sources;
  request.correct = !a.raw;
  if (!a.synth_output.save_as.empty()) request.name = a.synth_output.save_as;
  return request;
}

void PrintSynthesis(const LocomotionOutcome& o, const LocomotionCommands& a) {
  const SynthesisRequest& request = o.request;
  const SynthesisResult& r = o.result;
  const double speed_error = (r.measured_speed - request.speed) / request.speed;
  const double turn_error = Degrees(r.measured_turn_rate - request.turn_rate);
  std::printf("%s at %.3f m/s, %.1f deg/s from %zu cycle%s:\n",
              DescribeRequest(request, r.sources.front().gait).c_str(), request.speed,
              a.turn_rate_deg, r.sources.size(), r.sources.size() == 1 ? "" : "s");
  for (const WeightedSegment& s : r.sources) {
    std::printf("  %-36s cycle %d (frames %d-%d)  %.2f m/s %6.1f deg/s  weight %.3f\n",
                s.clip_name.c_str(), s.segment, s.first_frame, s.last_frame, s.speed,
                Degrees(s.turn_rate), s.weight);
  }
  std::printf("measured %.3f m/s (%+.1f%%), %.2f deg/s (%+.2f); cycle %.3f s, stride %.2f m\n",
              r.measured_speed, 100.0 * speed_error, Degrees(r.measured_turn_rate), turn_error,
              r.info.cycle_duration, r.info.stride);
  std::printf("correction: %d round(s), time x%.3f, travel x%.3f, turn %+.2f deg/cycle\n",
              r.corrections, r.time_scale, r.travel_scale, Degrees(r.extra_turn));
  std::printf("foot skate %.2f cm per contact (max %.2f; worst source %.2f); %d frames at %g fps\n",
              r.skate.mean_cm, r.skate.max_cm, r.worst_source_skate_cm, r.clip.frame_count(),
              r.clip.fps);
  const AgainstSources& v = r.viewer;
  std::printf(
      "facing vs travel %.1f deg median (sources %.1f), p95 %.1f (sources' largest %.1f); "
      "largest facing step %.1f deg/frame (sources %.1f)\n",
      Degrees(v.result.facing.median_rad), Degrees(v.sources_facing_median_rad),
      Degrees(v.result.facing.p95_rad), Degrees(v.sources_facing_max_rad),
      Degrees(v.result.facing.max_facing_step_rad), Degrees(v.sources_facing_step_rad));
  if (v.worst_joint >= 0 && v.worst_joint < r.skeleton.joint_count()) {
    std::printf("largest joint step against the sources: %s %.1f deg/frame (sources %.1f)\n",
                r.skeleton.joints[v.worst_joint].name.c_str(),
                Degrees(v.result.joint_steps[v.worst_joint]),
                Degrees(v.sources_joint_steps[v.worst_joint]));
  }
  for (const std::string& warning : v.warnings) std::printf("warning: %s\n", warning.c_str());
}

int CmdSynth(const std::string& library_path, bool as_json, const LocomotionCommands& a) {
  Status valid = ValidateClipOutput(a.synth_output);
  if (!valid.ok()) return Fail(valid);
  auto request = SynthRequestOf(a);
  if (!request.ok()) return Fail(request.status());
  if (auto checked = request->Validate(FlagSpelling); !checked.ok()) return Fail(checked.status());
  auto library = OpenExisting(library_path, a.synth_output.save_as.empty());
  if (!library.ok()) return Fail(library.status());
  auto index = ClipIndex::Load(**library);
  if (!index.ok()) return Fail(index.status());
  auto made = SynthesizeLocomotion(**library, *index, *request, FlagSpelling);
  if (!made.ok()) return Fail(made.status());
  const LocomotionOutcome& o = *made;
  auto saved = WriteClipOutput(**library, o.result.skeleton, o.result.clip, a.synth_output);
  if (!saved.ok()) return Fail(saved.status());
  if (as_json) {
    PrintMadeJson(LocomotionJson(o), a.synth_output, *saved);
    return 0;
  }
  PrintSynthesis(o, a);
  PrintWritten(a.synth_output, *saved);
  return 0;
}

// What the result really does (its blended cycle, then the analysis of its frames), so that
// no stretching goes unreported.
void PrintFitSteps(const FitStepsOutcome& o, const LocomotionCommands& a) {
  const StepResult& r = o.result;
  std::printf(
      "%d steps of %.3f m over %.3f m in a straight line: stride %.3f m (x%.3f the cycle's "
      "%.3f m), %.1f steps/min (the cycle's %.1f), arriving at %.3f s\n",
      r.steps, r.step, a.distance, r.stride, r.travel_scale, 2.0 * r.cycle_step, r.cadence,
      r.cycle_cadence, r.time);
  std::printf("step range %.3f..%.3f m from %s", o.min_step, o.max_step, o.range_source.c_str());
  if (a.time > 0.0) {
    std::printf("; cadence range %.1f..%.1f steps/min from %s", o.min_cadence, o.max_cadence,
                o.cadence_range_source.c_str());
  }
  std::printf("; retimed x%.4f\n", r.time_scale);
  std::printf(
      "straight: the cycle's own turn of %.2f deg/s removed; the pelvis keeps within %.3f m of "
      "the line (%.2f%% of the distance)\n",
      Degrees(r.removed_turn), r.lateral, 100.0 * r.lateral / a.distance);
  std::printf(
      "end position error %.2f cm (travelled %.4f m); the analysis of the result: %d steps, "
      "stride %.3f m, %.1f steps/min, turn %.2f deg/s; %d frames\n",
      100.0 * r.end_error, r.travelled, o.steps_counted, o.measured_stride, o.measured_cadence,
      Degrees(o.measured_turn_rate), r.clip.frame_count());
  if (o.start_stop) {
    const StartStopResult& e = *o.start_stop;
    std::printf(
        "from standing: %s, to standing: %s; starting over %.2f s, stopping over %.2f s, walking "
        "x%.3f between; pelvis %.3f m/s over the first 0.5 s, %.3f over the last, peak %.2f\n",
        e.start_seconds > 0.0 ? "yes" : "no", e.stop_seconds > 0.0 ? "yes" : "no", e.start_seconds,
        e.stop_seconds, e.cruise_rate, e.start_speed, e.end_speed, e.peak_speed);
  }
}

int CmdFitSteps(const std::string& library_path, bool as_json, const LocomotionCommands& a) {
  Status valid = ValidateClipOutput(a.steps_output);
  if (!valid.ok()) return Fail(valid);
  auto library = OpenExisting(library_path, a.steps_output.save_as.empty());
  if (!library.ok()) return Fail(library.status());
  auto info = (*library)->FindClip(a.clip);
  if (!info.ok()) return Fail(info.status());
  auto index = ClipIndex::Load(**library);
  if (!index.ok()) return Fail(index.status());
  FitStepsSettings settings;
  settings.distance = a.distance;
  settings.steps = a.steps;
  settings.cycle = a.cycle;
  settings.min_step = a.min_step;
  settings.max_step = a.max_step;
  settings.time = a.time;
  settings.min_cadence = a.min_cadence;
  settings.max_cadence = a.max_cadence;
  settings.hold_seconds = a.hold;
  settings.from_standing = a.from_standing;
  settings.to_standing = a.to_standing;
  auto outcome = FitStepsOfClip(**library, *index, *info, settings, FlagSpelling);
  if (!outcome.ok()) return Fail(outcome.status());
  const FitStepsOutcome& o = *outcome;
  Clip out = o.result.clip;
  if (!a.steps_output.save_as.empty()) out.name = a.steps_output.save_as;
  auto saved = WriteClipOutput(**library, o.skeleton, std::move(out), a.steps_output);
  if (!saved.ok()) return Fail(saved.status());
  if (as_json) {
    PrintMadeJson(FitStepsFactsJson(o), a.steps_output, *saved);
    return 0;
  }
  PrintFitSteps(o, a);
  PrintWritten(a.steps_output, *saved);
  return 0;
}

}  // namespace

std::shared_ptr<LocomotionCommands> AddLocomotionCommands(CLI::App& app, const std::string& library,
                                                          bool& json, std::function<int()>& run) {
  auto args = std::make_shared<LocomotionCommands>();
  LocomotionCommands& a = *args;

  auto* synth = app.add_subcommand(
      "synth",
      "synthesize locomotion at a speed and turn rate from the library's gait cycles "
      "(docs/locomotion.md)");
  synth->add_option("--type", a.types, "motion type: a group path, e.g. walk; repeatable")
      ->required();
  synth->add_option("--tag", a.tags, "sources carry this tag: key=value or key; repeatable");
  synth->add_option("--gait", a.gait, "walk or run (default: the nearest cycle's)");
  synth->add_option("--speed", a.speed, "m/s")->required()->check(CLI::PositiveNumber);
  synth->add_option("--turn-rate-deg", a.turn_rate_deg, "deg/s, positive = left (default 0)");
  synth->add_option("--duration", a.duration, "seconds (default: one cycle)")
      ->check(CLI::NonNegativeNumber);
  synth->add_option("--sources", a.sources, "at most this many cycles blended (1..3, default 3)")
      ->check(CLI::Range(1, 3));
  synth->add_flag("--raw", a.raw, "skip the measure-and-correct step");
  AddClipOutputOptions(*synth, a.synth_output);
  AddJsonFlag(*synth, json);
  synth->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdSynth(library, json, a); }; });

  auto* fit = app.add_subcommand("fit-steps",
                                 "make a clip's gait cover a distance in a whole number of steps "
                                 "(docs/locomotion.md)");
  fit->add_option("clip", a.clip, "clip name or #id (a walk or a run)")->required();
  fit->add_option("--distance", a.distance, "metres from start to end")
      ->required()
      ->check(CLI::PositiveNumber);
  fit->add_option("--steps", a.steps, "number of steps (default: chosen)")
      ->check(CLI::PositiveNumber);
  fit->add_option("--cycle", a.cycle, "the clip's gait cycle to use (default: the middle one)")
      ->check(CLI::NonNegativeNumber);
  fit->add_option("--min-step", a.min_step, "m (default: the library's range for the gait)")
      ->check(CLI::PositiveNumber);
  fit->add_option("--max-step", a.max_step, "m (default: the library's range for the gait)")
      ->check(CLI::PositiveNumber);
  fit->add_option("--time", a.time,
                  "seconds from the start to arrival (the last step), stride and cadence chosen "
                  "together (default: the cycle's pace)")
      ->check(CLI::PositiveNumber);
  fit->add_option("--min-cadence", a.min_cadence,
                  "steps/min, with --time (default: the library's range for the gait)")
      ->check(CLI::PositiveNumber);
  fit->add_option("--max-cadence", a.max_cadence,
                  "steps/min, with --time (default: the library's range for the gait)")
      ->check(CLI::PositiveNumber);
  fit->add_option("--hold", a.hold, "seconds the final pose is held (default 0.25)")
      ->check(CLI::NonNegativeNumber);
  fit->add_flag("--from-standing", a.from_standing,
                "start at rest (0.5 s standing), accelerating over the first step");
  fit->add_flag("--to-standing", a.to_standing,
                "stop to rest, slowing over the last step, both feet down");
  AddClipOutputOptions(*fit, a.steps_output);
  AddJsonFlag(*fit, json);
  fit->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdFitSteps(library, json, a); }; });

  return args;
}

}  // namespace motionkb
