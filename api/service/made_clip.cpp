#include "api/service/made_clip.h"

#include <cstdio>
#include <mutex>
#include <utility>

#include "api/service/resource_views.h"
#include "api/service/responses.h"
#include "app/clip_output.h"

namespace motionkb {

using nlohmann::json;

Problem SaveProblem(const Status& status) {
  Problem p = FromStatus(status);
  const std::string& message = status.message();
  if (status.code() == StatusCode::kInvalidArgument && message.rfind("tag", 0) == 0) {
    return BadRequest("field 'save_as.tags': " + message, "save_as.tags");
  }
  if (status.code() == StatusCode::kInvalidArgument ||
      status.code() == StatusCode::kAlreadyExists) {
    p.detail = "field 'save_as.name': " + message;
    p.extra["field"] = "save_as.name";
  }
  return p;
}

Problem RequireAuthorForSave(const Service::Impl::Call& call) {
  if (call.who.role >= Role::kAuthor) return {};
  if (call.who.role == Role::kNone) {
    Problem p = MakeProblem(401,
                            "field 'save_as' stores a clip: it needs a bearer token with "
                            "role author or higher");
    p.extra["field"] = "save_as";
    return p;
  }
  Problem p =
      MakeProblem(403, "field 'save_as' stores a clip: token '" + call.who.name + "' has role " +
                           std::string(RoleName(call.who.role)) + "; storing needs author");
  p.extra["field"] = "save_as";
  p.extra["role"] = std::string(RoleName(call.who.role));
  p.extra["required_role"] = "author";
  return p;
}

Problem AnswerMadeClip(Service::Impl& impl, Service::Impl::Call& call,
                       const std::optional<SaveAs>& save, ExportFormat format, MadeClip made) {
  json& facts = made.facts;
  facts["operation"] = made.operation;
  facts["frames"] = made.clip.frame_count();
  facts["fps"] = made.clip.fps;
  if (save) {
    for (const auto& [key, value] : save->tags) made.clip.tags[key] = value;
    std::unique_lock<std::timed_mutex> lock;
    if (Problem p = impl.LockWriter(lock, call.res)) return p;
    const ClipOutput output{.save_as = save->name, .group = save->group};
    auto id = WriteClipOutput(*impl.writer_, *made.skeleton, std::move(made.clip), output);
    if (!id.ok()) return SaveProblem(id.status());
    // The clip is committed from here on: the answer is a 201 whatever follows, so that a
    // client does not retry into a 409 for a save that happened.
    const Status reloaded = impl.ReloadIndex();
    auto info = impl.writer_->GetClipInfo(*id);
    lock.unlock();
    facts["clip_id"] = *id;
    if (info.ok()) facts["saved"] = ClipResourceJson(*info, 1);
    if (!reloaded.ok()) {
      std::fprintf(stderr, "motionkb: clip #%lld saved, but the search index did not reload: %s\n",
                   static_cast<long long>(*id), reloaded.message().c_str());
    }
    call.res.set_header("Location", "/v1/clips/" + std::to_string(*id));
    call.res.set_header("ETag", ClipETag(*id, 1));
    SendJson(call.res, facts, 201);
    return {};
  }
  if (format == ExportFormat::kJson &&
      made.clip.frame_count() > impl.options_.limits.max_json_frames) {
    return BadRequest(
        "field '" + std::string(made.long_field) + "': the result has " +
            std::to_string(made.clip.frame_count()) + " frames; format json returns at most " +
            std::to_string(impl.options_.limits.max_json_frames) + " (ask for bvh or glb)",
        made.long_field);
  }
  ExportOptions export_options;
  export_options.format = format;
  std::string bytes;
  if (Status s = EncodeClips({{.skeleton = made.skeleton, .clips = {&made.clip}, .analyses = {}}},
                             export_options, bytes);
      !s.ok()) {
    return FromStatus(s);
  }
  if (format != ExportFormat::kJson) {
    call.res.set_header(
        "Content-Disposition",
        "attachment; filename=\"" + std::string(made.operation) + ExportExtension(format) + "\"");
    call.res.set_header("Motionkb-Frame-Count", std::to_string(made.clip.frame_count()));
    for (const auto& [name, value] : made.file_headers) call.res.set_header(name, value);
    SetBody(call.res, std::move(bytes),
            format == ExportFormat::kBvh ? "application/x-bvh" : "model/gltf-binary");
    return {};
  }
  json clip = json::parse(bytes, nullptr, false);
  if (clip.is_discarded()) return MakeProblem(500, "the computed clip did not encode as JSON");
  facts["clip"] = std::move(clip);
  SendJson(call.res, facts);
  return {};
}

}  // namespace motionkb
