// POST /v1/plan (docs/api.md, docs/scene.md): a scene planned over the library, answered as
// the report with every character's frames (format json) or as one GLB with every character;
// with save_as (author) each character's result is stored as a clip in a group, all or none.

#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "api/service/made_clip.h"
#include "api/service/problem.h"
#include "api/service/request_bodies.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/plan_output.h"
#include "app/plan_views.h"
#include "app/scene_document.h"
#include "base/json_text.h"
#include "motion/group_path.h"
#include "query/plan.h"

namespace motionkb {
namespace {

using nlohmann::json;

// A planning error about the scene, as a 400 naming its field ("scene.characters[0].path[1]
// .motion") when the message starts with one; the planner names fields as the document does.
Problem SceneProblem(const Status& status) {
  const std::string& message = status.message();
  std::string field = "scene";
  const size_t colon = message.find(": ");
  if ((message.rfind("characters", 0) == 0 || message.rfind("sync", 0) == 0) &&
      colon != std::string::npos && message.find(' ') > colon) {
    field += "." + message.substr(0, colon);
  }
  return BadRequest("field '" + field + "': " + message, field);
}

// body.save_as {"group", "prefix", "replace"} into `out` (unset when absent).
Problem ReadPlanSave(const json& body, std::optional<PlanSave>& out) {
  const auto it = body.find("save_as");
  if (it == body.end()) return {};
  if (Problem p = CheckObject(*it, "save_as", {"group", "prefix", "replace"})) return p;
  PlanSave save;
  if (!it->contains("group")) {
    return BadRequest("field 'save_as.group': missing (it is required)", "save_as.group");
  }
  std::string text;
  if (Problem p = ReadString((*it)["group"], "save_as.group", 1024, text)) return p;
  auto group = NormalizeGroupPath(text);
  if (!group.ok()) {
    return BadRequest("field 'save_as.group': " + group.status().message(), "save_as.group");
  }
  save.group = std::move(group).value();
  if (it->contains("prefix")) {
    if (Problem p = ReadString((*it)["prefix"], "save_as.prefix", 200, save.prefix)) return p;
  }
  if (Problem p = ReadBoolField(*it, "replace", save.replace)) return p;
  out = std::move(save);
  return {};
}

}  // namespace

Problem Service::Impl::Plan(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "", {"scene", "format", "save_as"})) return p;
  if (!body->contains("scene"))
    return BadRequest("field 'scene': missing (it is required)", "scene");
  std::optional<PlanSave> save;
  if (Problem p = ReadPlanSave(*body, save)) return p;
  if (save) {
    if (Problem p = RequireAuthorForSave(call)) return p;
  }
  PlanFormat format = PlanFormat::kJson;
  if (body->contains("format")) {
    std::string text;
    if (Problem p = ReadString((*body)["format"], "format", 16, text)) return p;
    if (text != "json" && text != "glb") {
      return BadRequest("field 'format': expected json or glb, found '" + text + "'", "format");
    }
    format = *ParsePlanFormat(text);
  }
  std::string field;
  auto scene = SceneFromJson((*body)["scene"], "scene", {}, &field);
  if (!scene.ok()) {
    const std::string where = field.empty() ? "scene" : "scene." + field;
    return BadRequest("field '" + where + "': " + scene.status().message(), where);
  }

  PlanResult result;
  {
    // A reader connection; the planner reads the clips it blends.
    auto lease = readers_.Acquire();
    if (!lease.ok()) return FromStatus(lease.status());
    const std::shared_ptr<const ClipIndex> index = Index();
    const PlanJob job{.scene = &*scene,
                      .library = &**lease,
                      .index = index.get(),
                      .limits = options_.limits.work,
                      .output = &result};
    const Status planned = job.Run();
    if (!planned.ok()) {
      // What the scene asks that the library cannot do (an unknown motion type, an
      // unreachable timing) is the scene's fault.
      if (planned.code() == StatusCode::kInvalidArgument ||
          planned.code() == StatusCode::kNotFound) {
        return SceneProblem(planned);
      }
      return FromStatus(planned);
    }
  }
  for (const CharacterPlan& plan : result.characters) {
    if (format == PlanFormat::kJson && !save &&
        plan.clip.frame_count() > options_.limits.max_json_frames) {
      return BadRequest("field 'format': " + plan.name + "'s result has " +
                            std::to_string(plan.clip.frame_count()) +
                            " frames; format json returns at most " +
                            std::to_string(options_.limits.max_json_frames) + " (ask for glb)",
                        "format");
    }
  }

  if (save) {
    std::unique_lock<std::timed_mutex> lock;
    if (Problem p = LockWriter(lock, call.res)) return p;
    auto ids = SavePlanClips(*writer_, result, *save);
    if (!ids.ok()) {
      Problem p = FromStatus(ids.status());
      if (ids.status().code() == StatusCode::kInvalidArgument ||
          ids.status().code() == StatusCode::kAlreadyExists) {
        p.detail = "field 'save_as': " + ids.status().message();
        p.extra["field"] = "save_as";
      }
      return p;
    }
    // Committed: the answer is a 201 whatever follows.
    const Status reloaded = ReloadIndex();
    lock.unlock();
    if (!reloaded.ok()) {
      std::fprintf(stderr, "motionkb: plan saved, but the search index did not reload: %s\n",
                   reloaded.message().c_str());
    }
    json answer = {{"report", PlanReportJson(result)}};
    json saved = json::array();
    for (size_t c = 0; c < ids->size(); ++c) {
      saved.push_back({{"character", result.characters[c].name},
                       {"clip", save->prefix + result.characters[c].name},
                       {"clip_id", (*ids)[c]},
                       {"group", save->group}});
    }
    answer["saved"] = std::move(saved);
    call.res.set_header("Location", "/v1/groups/" + save->group);
    SendJson(call.res, answer, 201);
    return {};
  }
  if (format == PlanFormat::kGlb) {
    std::string bytes;
    if (Status s = EncodePlanGltf(result, PlanFormat::kGlb, "mannequin", bytes); !s.ok()) {
      return FromStatus(s);
    }
    call.res.set_header("Content-Disposition", "attachment; filename=\"plan.glb\"");
    call.res.set_header("Motionkb-Characters", std::to_string(result.characters.size()));
    SetBody(call.res, std::move(bytes), "model/gltf-binary");
    return {};
  }
  auto text = PlanJsonText(result);
  if (!text.ok()) return FromStatus(text.status());
  SetBody(call.res, std::move(text).value(), "application/json");
  return {};
}

}  // namespace motionkb
