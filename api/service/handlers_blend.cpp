// POST /v1/blend: blended poses, and the clips it computes: synth, transition and fit_steps.
// Each operation reads its fields into its use case's request (app/blend_poses.h,
// app/synthesize_locomotion.h, app/make_transition.h, app/fit_steps.h), calls it and answers
// its view; what stays here is the service's own: problems naming the fields, its work limits,
// the author role and save_as (api/service/made_clip.h), the file headers.

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "api/service/made_clip.h"
#include "api/service/request_bodies.h"
#include "api/service/request_params.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/blend_poses.h"
#include "app/fit_steps.h"
#include "app/make_transition.h"
#include "app/setting_spelling.h"
#include "app/synthesize_locomotion.h"
#include "base/angles.h"
#include "base/json_text.h"

namespace motionkb {

using nlohmann::json;

namespace {

// body[key] {"clip", "frame"}: the clip loaded from `library` and the frame checked against it.
Problem ReadClipAtFrame(Library& library, const json& body, const char* key, StoredClip& clip,
                        int& frame) {
  if (!body.contains(key)) {
    return BadRequest("field '" + std::string(key) + "': missing (it is required)", key);
  }
  const json& v = body[key];
  if (Problem p = CheckObject(v, key, {"clip", "frame"})) return p;
  for (const char* required : {"clip", "frame"}) {
    if (!v.contains(required)) {
      return BadRequest("field '" + FieldPath(key, required) + "': missing (it is required)",
                        FieldPath(key, required));
    }
  }
  const std::string frame_field = FieldPath(key, "frame");
  int64_t value = 0;
  if (Problem p = ReadInteger(v["frame"], frame_field, std::numeric_limits<int32_t>::min(),
                              std::numeric_limits<int32_t>::max(), value)) {
    return p;
  }
  if (Problem p = LoadClip(library, v["clip"], FieldPath(key, "clip"), clip)) return p;
  const int frames = clip.clip.frame_count();
  if (value < 0 || value >= frames) {
    Problem p =
        BadRequest("field '" + frame_field + "': frame " + std::to_string(value) +
                       " is outside clip '" + clip.info.name + "' (" + std::to_string(frames) +
                       " frames: 0.." + std::to_string(frames - 1) + ")",
                   frame_field);
    p.extra["frame"] = value;
    p.extra["frame_count"] = frames;
    return p;
  }
  frame = static_cast<int>(value);
  return {};
}

// POST /v1/blend operation transition: clip A up to a frame, then B from a frame
// (query/transition.h), as `motionkb transition` makes it.
Problem BlendTransition(Service::Impl& impl, Service::Impl::Call& call, const json& body) {
  if (Problem p = CheckObject(body, "",
                              {"operation", "from", "to", "method", "duration", "half_life",
                               "phase_align", "head_frames", "tail_frames", "format", "save_as"})) {
    return p;
  }
  std::optional<SaveAs> save;
  if (Problem p = ReadSaveAs(body, save)) return p;
  ExportFormat format = ExportFormat::kJson;
  if (Problem p = ReadClipFormat(body, format)) return p;
  TransitionSettings settings;
  if (body.contains("method")) {
    if (Problem p = ReadString(body["method"], "method", 32, settings.method)) return p;
  }
  for (const auto& [key, out] :
       {std::pair{"duration", &settings.duration}, std::pair{"half_life", &settings.half_life}}) {
    if (!body.contains(key)) continue;
    if (Problem p = ReadNumber(body[key], key, -60.0, 60.0, *out)) return p;
  }
  if (Problem p = ReadBoolField(body, "phase_align", settings.phase_align)) return p;
  const int64_t max_frames = impl.options_.limits.work.max_frames;
  for (const auto& [key, out] : {std::pair{"head_frames", &settings.head_frames},
                                 std::pair{"tail_frames", &settings.tail_frames}}) {
    if (!body.contains(key)) continue;
    int64_t value = 0;
    if (Problem p = ReadInteger(body[key], key, -1, max_frames, value)) return p;
    *out = static_cast<int>(value);
  }
  std::string bad;
  auto options = settings.Validate(FieldSpelling, &bad);
  if (!options.ok()) return BadRequest(options.status().message(), bad);

  // The shell reads the clips itself (not MakeTransition's request form), so that a missing
  // clip or a frame outside one is a 400 or 404 naming its field.
  StoredClip a, b;
  int frame_a = 0, frame_b = 0;
  {
    Service::Impl::Snapshot snapshot;
    if (Problem p = impl.ReadSnapshot(snapshot)) return p;
    if (Problem p = ReadClipAtFrame(*snapshot, body, "from", a, frame_a)) return p;
    if (Problem p = ReadClipAtFrame(*snapshot, body, "to", b, frame_b)) return p;
  }
  if (!a.skeleton.SameJoints(b.skeleton)) {
    return BadRequest("field 'to.clip': clips '" + a.info.name + "' and '" + b.info.name +
                          "' animate different skeletons (#" + std::to_string(a.info.skeleton_id) +
                          " and #" + std::to_string(b.info.skeleton_id) +
                          ") whose joint names or parents differ; a transition needs the same "
                          "joints",
                      "to.clip");
  }
  auto outcome = MakeTransition(std::move(a), frame_a, std::move(b), frame_b, *options);
  if (!outcome.ok()) return FromStatus(outcome.status());
  TransitionOutcome& o = *outcome;
  json facts = TransitionJson(o);  // before the clip moves: it counts its frames
  MadeClip made{
      .operation = "transition",
      .skeleton = &o.from.skeleton,
      .clip = std::move(o.clip),
      .facts = std::move(facts),
      .file_headers = {{"Motionkb-Switch-Frame", std::to_string(o.info.switch_frame)},
                       {"Motionkb-Transition-Frames", std::to_string(o.info.transition_frames)}},
      .long_field = "tail_frames"};
  return AnswerMadeClip(impl, call, save, format, std::move(made));
}

// body.search for fit_steps: the gait cycle nearest a speed among those of the types, tags and
// gait named (app/fit_steps.h FindGaitCycle); its clip and cycle number into `clip_id` and
// `cycle`. Problems name the fields under "search.".
Problem FindCycle(const ClipIndex& index, const json& body, int64_t& clip_id, int& cycle) {
  const json& v = body["search"];
  if (Problem p = CheckObject(v, "search", {"types", "tags", "gait", "speed"})) return p;
  CycleSearch search;
  if (Problem p = ReadStrings(v, "types", 1024, "an array of group paths",
                              [&](const std::string& text, const std::string&) -> Problem {
                                search.types.push_back(text);
                                return {};
                              })) {
    return p;
  }
  if (Problem p = ReadTags(v, "tags", search.tags)) {
    p.detail = "field 'search." + p.detail.substr(std::strlen("field '"));
    p.extra["field"] = "search." + p.extra.value("field", std::string("tags"));
    return p;
  }
  if (v.contains("gait")) {
    if (Problem p = ReadString(v["gait"], "search.gait", 64, search.gait)) return p;
  }
  if (!v.contains("speed")) {
    return BadRequest("field 'search.speed': missing (it is required)", "search.speed");
  }
  if (Problem p = ReadNumber(v["speed"], "search.speed", 1e-3, 100.0, search.speed)) return p;
  std::string bad;
  const auto spell = [](std::string_view setting) {
    return "field 'search." + std::string(setting) + "'";
  };
  auto found = FindGaitCycle(index, search, spell, &bad);
  if (!found.ok()) {
    const Status& s = found.status();
    if (s.code() == StatusCode::kInvalidArgument && !bad.empty()) {
      return BadRequest(s.message(), "search." + bad);
    }
    if (s.code() == StatusCode::kNotFound) {  // the request is well formed; nothing matches
      Problem p = MakeProblem(422, "field 'search': " + s.message());
      p.extra["field"] = "search";
      return p;
    }
    return FromStatus(s);
  }
  clip_id = found->clip_id;
  cycle = found->cycle;
  return {};
}

// POST /v1/blend operation fit_steps: a clip's gait over a distance in whole steps
// (query/step_control.h), as `motionkb fit-steps` makes it.
Problem BlendFitSteps(Service::Impl& impl, Service::Impl::Call& call, const json& body) {
  if (Problem p =
          CheckObject(body, "",
                      {"operation", "clip", "search", "cycle", "distance", "steps", "min_step",
                       "max_step", "time", "min_cadence", "max_cadence", "hold_seconds", "format",
                       "save_as", "from_standing", "to_standing"})) {
    return p;
  }
  std::optional<SaveAs> save;
  if (Problem p = ReadSaveAs(body, save)) return p;
  ExportFormat format = ExportFormat::kJson;
  if (Problem p = ReadClipFormat(body, format)) return p;
  const bool by_clip = body.contains("clip"), by_search = body.contains("search");
  if (by_clip == by_search) {
    return BadRequest(by_clip ? "fields 'clip' and 'search': give one of them, not both"
                              : "field 'clip': missing (give a clip, or a search for a cycle)",
                      by_clip ? "search" : "clip");
  }
  if (by_search && body.contains("cycle")) {
    return BadRequest("field 'cycle': applies to a clip; a search picks the cycle", "cycle");
  }
  FitStepsSettings settings;
  if (!body.contains("distance")) {
    return BadRequest("field 'distance': missing (it is required)", "distance");
  }
  if (Problem p = ReadNumber(body["distance"], "distance", -1e3, 1e3, settings.distance)) return p;
  for (const auto& [key, out] :
       {std::pair{"steps", &settings.steps}, std::pair{"cycle", &settings.cycle}}) {
    if (!body.contains(key)) continue;
    int64_t value = 0;
    if (Problem p = ReadInteger(body[key], key, -1, 100000, value)) return p;
    *out = static_cast<int>(value);
  }
  for (const auto& [key, out] :
       {std::pair{"min_step", &settings.min_step}, std::pair{"max_step", &settings.max_step},
        std::pair{"hold_seconds", &settings.hold_seconds}}) {
    if (!body.contains(key)) continue;
    if (Problem p = ReadNumber(body[key], key, -100.0, 100.0, *out)) return p;
  }
  // Times and cadences: an hour, and steps per minute up to a sprint's several times.
  for (const auto& [key, out, most] : {std::tuple{"time", &settings.time, 3600.0},
                                       std::tuple{"min_cadence", &settings.min_cadence, 1000.0},
                                       std::tuple{"max_cadence", &settings.max_cadence, 1000.0}}) {
    if (!body.contains(key)) continue;
    if (Problem p = ReadNumber(body[key], key, -most, most, *out)) return p;
  }
  if (body.contains("cycle") && settings.cycle < 0) {
    return BadRequest("field 'cycle': must be a gait cycle's number >= 0", "cycle");
  }
  if (Problem p = ReadBoolField(body, "from_standing", settings.from_standing)) return p;
  if (Problem p = ReadBoolField(body, "to_standing", settings.to_standing)) return p;
  const std::shared_ptr<const ClipIndex> index = impl.Index();
  std::optional<FitStepsOutcome> outcome;
  {
    Service::Impl::Snapshot snapshot;
    if (Problem p = impl.ReadSnapshot(snapshot)) return p;
    json clip_field = by_clip ? body["clip"] : json();
    if (by_search) {
      int64_t clip_id = 0;
      if (Problem p = FindCycle(*index, body, clip_id, settings.cycle)) return p;
      clip_field = "#" + std::to_string(clip_id);
    }
    std::string id;
    if (Problem p = ReadString(clip_field, "clip", 1024, id)) return p;
    auto info = snapshot->FindClip(id);
    if (!info.ok()) {
      if (info.status().code() == StatusCode::kNotFound) {
        Problem p = MakeProblem(404, "field 'clip': " + info.status().message());
        p.extra["field"] = "clip";
        return p;
      }
      return FromStatus(info.status());
    }
    std::string bad;
    auto fitted = FitStepsOfClip(*snapshot, *index, *info, settings, FieldSpelling, &bad);
    if (!fitted.ok()) {
      const Status& s = fitted.status();
      if (s.code() == StatusCode::kFailedPrecondition) {
        return BadRequest("field 'clip': " + s.message(), "clip");
      }
      if (s.code() == StatusCode::kInvalidArgument && !bad.empty()) {
        return BadRequest(s.message().rfind("field '", 0) == 0
                              ? s.message()
                              : "field '" + bad + "': " + s.message(),
                          bad);
      }
      return FromStatus(s);
    }
    outcome = std::move(fitted).value();
  }
  FitStepsOutcome& o = *outcome;
  json facts = FitStepsFactsJson(o);  // before the clip moves: it counts its frames
  MadeClip made{
      .operation = "fit_steps",
      .skeleton = &o.skeleton,
      .clip = std::move(o.result.clip),
      .facts = std::move(facts),
      .file_headers = {{"Motionkb-Steps", std::to_string(o.result.steps)},
                       {"Motionkb-End-Error-Cm", JsonText(json(100.0 * o.result.end_error))}},
      .long_field = "distance"};
  return AnswerMadeClip(impl, call, save, format, std::move(made));
}

// POST /v1/blend operation poses: the sources sampled at their times and blended by weight
// (app/blend_poses.h).
Problem BlendPoseSources(Service::Impl& impl, Service::Impl::Call& call, const json& body) {
  if (Problem p = CheckObject(body, "", {"operation", "sources", "wrap", "world"})) return p;
  PoseBlendRequest request;
  if (Problem p = ReadWrap(body, request.wrap)) return p;
  if (Problem p = ReadBoolField(body, "world", request.world)) return p;
  const auto sources_it = body.find("sources");
  if (sources_it == body.end() || !sources_it->is_array() || sources_it->empty()) {
    return BadRequest(
        "field 'sources': expected a non-empty array of {\"clip\", \"time\", \"weight\"}",
        "sources");
  }
  if (sources_it->size() > kMaxBlendSources) {
    return BadRequest("field 'sources': " + std::to_string(sources_it->size()) +
                          " sources; at most " + std::to_string(kMaxBlendSources),
                      "sources");
  }
  for (size_t i = 0; i < sources_it->size(); ++i) {
    const json& source = (*sources_it)[i];
    const std::string at = "sources[" + std::to_string(i) + "]";
    if (Problem p = CheckObject(source, at, {"clip", "time", "weight"})) return p;
    for (const char* required : {"clip", "time"}) {
      if (!source.contains(required)) {
        return BadRequest("field '" + FieldPath(at, required) + "': missing (it is required)",
                          FieldPath(at, required));
      }
    }
    PoseSource& read = request.sources.emplace_back();
    if (Problem p = ReadString(source["clip"], FieldPath(at, "clip"), 1024, read.clip)) return p;
    if (Problem p = ReadNumber(source["time"], FieldPath(at, "time"), -kMaxSampleTime,
                               kMaxSampleTime, read.time)) {
      return p;
    }
    if (source.contains("weight")) {
      if (Problem p =
              ReadNumber(source["weight"], FieldPath(at, "weight"), 0.0, 1e6, read.weight)) {
        return p;
      }
    }
  }
  std::optional<PoseBlendOutcome> outcome;
  {
    Service::Impl::Snapshot snapshot;
    if (Problem p = impl.ReadSnapshot(snapshot)) return p;
    std::string bad;
    auto blended = BlendStoredPoses(*snapshot, request, FieldSpelling, &bad);
    if (!blended.ok()) {
      const Status& s = blended.status();
      if (bad.empty()) return FromStatus(s);
      Problem p = s.code() == StatusCode::kNotFound ? MakeProblem(404, s.message())
                                                    : BadRequest(s.message(), bad);
      p.extra["field"] = bad;
      return p;
    }
    outcome = std::move(blended).value();
  }
  SendJson(call.res, PoseBlendJson(*outcome));
  return {};
}

}  // namespace

Problem Service::Impl::Blend(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  std::string operation;
  if (!body->contains("operation")) {
    return BadRequest("field 'operation': missing (it is required)", "operation");
  }
  if (Problem p = ReadString((*body)["operation"], "operation", 32, operation)) return p;
  if (operation != "poses" && operation != "synth" && operation != "transition" &&
      operation != "fit_steps") {
    return BadRequest("field 'operation': expected poses, synth, transition or fit_steps, found '" +
                          operation + "'",
                      "operation");
  }
  // Storing the result needs the author role; a blend alone is a read.
  if (operation != "poses" && body->contains("save_as")) {
    if (Problem p = RequireAuthorForSave(call)) return p;
  }
  if (operation == "synth") return Synth(call, *body);
  if (operation == "transition") return BlendTransition(*this, call, *body);
  if (operation == "fit_steps") return BlendFitSteps(*this, call, *body);
  return BlendPoseSources(*this, call, *body);
}

Problem Service::Impl::Synth(Call& call, const json& body) {
  if (Problem p = CheckObject(body, "",
                              {"operation", "types", "tags", "gait", "speed", "turn_rate_deg",
                               "duration", "max_sources", "correct", "format", "save_as"})) {
    return p;
  }
  std::optional<SaveAs> save;
  if (Problem p = ReadSaveAs(body, save)) return p;
  LocomotionRequest request;
  if (Problem p = ReadStrings(body, "types", 1024, "an array of group paths",
                              [&](const std::string& text, const std::string&) -> Problem {
                                request.types.push_back(text);
                                return {};
                              })) {
    return p;
  }
  if (Problem p = ReadTags(body, "tags", request.tags)) return p;
  if (body.contains("gait")) {
    if (Problem p = ReadString(body["gait"], "gait", 64, request.gait)) return p;
  }
  if (!body.contains("speed"))
    return BadRequest("field 'speed': missing (it is required)", "speed");
  if (Problem p = ReadNumber(body["speed"], "speed", 1e-3, 100.0, request.speed)) return p;
  if (body.contains("turn_rate_deg")) {
    if (Problem p = ReadNumber(body["turn_rate_deg"], "turn_rate_deg", -3600.0, 3600.0,
                               request.turn_rate_deg)) {
      return p;
    }
  }
  if (body.contains("duration")) {
    if (Problem p = ReadNumber(body["duration"], "duration", 0.0, 600.0, request.duration)) {
      return p;
    }
  }
  if (body.contains("max_sources")) {
    int64_t sources = 0;
    if (Problem p = ReadInteger(body["max_sources"], "max_sources", 1, 3, sources)) return p;
    request.max_sources = static_cast<int>(sources);
  }
  if (Problem p = ReadBoolField(body, "correct", request.correct)) return p;
  // The service bounds the output by its own work limits (serve's --max-frames ...).
  request.limits = options_.limits.work;
  ExportFormat format = ExportFormat::kJson;
  if (Problem p = ReadClipFormat(body, format)) return p;

  std::optional<LocomotionOutcome> outcome;
  {
    // A reader connection without a transaction of ours: Synthesize reads in its own.
    auto lease = readers_.Acquire();
    if (!lease.ok()) return FromStatus(lease.status());
    const std::shared_ptr<const ClipIndex> index = Index();
    std::string bad;
    auto made = SynthesizeLocomotion(**lease, *index, request, FieldSpelling, &bad);
    if (!made.ok()) {
      const Status& s = made.status();
      if (s.code() == StatusCode::kInvalidArgument && !bad.empty()) {
        return BadRequest(s.message(), bad);
      }
      // The request names what no stored cycle covers: a 422 rather than a server error.
      if (s.code() == StatusCode::kNotFound || s.code() == StatusCode::kFailedPrecondition) {
        return MakeProblem(422, s.message());
      }
      return FromStatus(s);
    }
    outcome = std::move(made).value();
  }
  json facts = LocomotionJson(*outcome);  // before the clip moves: it counts its frames
  SynthesisResult& r = outcome->result;
  const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  MadeClip made{.operation = "synth",
                .skeleton = &r.skeleton,
                .clip = std::move(r.clip),
                .facts = std::move(facts),
                .file_headers = {{"Motionkb-Measured-Speed", JsonText(finite(r.measured_speed))},
                                 {"Motionkb-Measured-Turn-Rate-Deg",
                                  JsonText(finite(Degrees(r.measured_turn_rate)))}},
                .long_field = "duration"};
  return AnswerMadeClip(*this, call, save, format, std::move(made));
}

}  // namespace motionkb
