// Clips: GET /v1/clips (paged), POST /v1/clips, GET, PUT (If-Match) and DELETE
// /v1/clips/{id}, and GET /v1/clips/{id}/revisions.

#include <mutex>
#include <optional>

#include "api/service/clip_limits.h"
#include "api/service/request_bodies.h"
#include "api/service/request_params.h"
#include "api/service/resource_views.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/clip_show.h"
#include "app/clip_views.h"
#include "app/json_views.h"

namespace motionkb {

using nlohmann::json;

Problem Service::Impl::ListClips(Call& call) {
  ClipQuery query;
  if (Problem p = GroupParam(call.query, query.group)) return p;
  if (Problem p = TagParams(call.query, query.tags)) return p;
  if (auto q = Param(call.query, "q")) query.text = *q;
  int64_t limit = options_.limits.default_page_size;
  if (Problem p = IntParam(call.query, "limit", 1, options_.limits.max_page_size, limit)) return p;
  if (auto cursor = Param(call.query, "cursor")) {
    auto after = DecodeCursor(*cursor);
    if (!after)
      return BadRequest("query parameter 'cursor' is not a cursor this service gave", "cursor");
    query.after_id = *after;
  }
  query.limit = static_cast<int>(limit) + 1;  // one more tells whether another page follows
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto clips = snapshot->QueryClips(query);
  if (!clips.ok()) return FromStatus(clips.status());
  const bool more = static_cast<int64_t>(clips->size()) > limit;
  if (more) clips->pop_back();
  json list = json::array();
  for (const ClipInfo& info : *clips) {
    json entry = ClipSummaryJson(info);
    entry["links"] = {{"self", "/v1/clips/" + std::to_string(info.id)}};
    list.push_back(std::move(entry));
  }
  json out = {{"clips", std::move(list)}, {"next_cursor", nullptr}};
  if (more) out["next_cursor"] = EncodeCursor(clips->back().id);
  SendJson(call.res, out);
  return {};
}

Problem Service::Impl::GetClip(Call& call) {
  Snapshot snapshot;
  std::optional<ClipInfo> info;
  if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
  auto revision = snapshot->CurrentRevision(info->id);
  if (!revision.ok()) return FromStatus(revision.status());
  if (NotModified(call, ClipETag(info->id, *revision))) return {};
  // One view of a clip for both shells (app/clip_show.h): `show --json` answers the same.
  auto detail = ShowClip(*snapshot, {.clip = "#" + std::to_string(info->id)});
  if (!detail.ok()) return FromStatus(detail.status());
  json out = ClipDetailJson(*detail);
  AddClipResourceFields(detail->info, detail->revision, out);
  SendJson(call.res, out);
  return {};
}

Problem Service::Impl::PostClip(Call& call) {
  auto name = Param(call.query, "name");
  LimitPolicy policy = LimitPolicy::kReport;
  if (Problem p = LimitsParam(call.query, policy)) return p;
  ParsedMotion motion;
  {
    Snapshot snapshot;  // resolves a JSON clip's skeleton reference
    if (Problem p = ReadSnapshot(snapshot)) return p;
    if (Problem p = ParseMotionBody(call, name.value_or("upload"), options_.limits.work, *snapshot,
                                    motion)) {
      return p;
    }
  }
  Clip& clip = motion.clip;
  if (motion.keys) {  // the query's metadata goes to the keys, which the library stores
    KeyframeClip& keys = *motion.keys;
    if (name) keys.name = *name;
    if (Problem p = GroupParam(call.query, keys.group)) return p;
    if (Problem p = TagMapParams(call.query, keys.tags)) return p;
    if (auto description = Param(call.query, "description")) keys.description = *description;
  } else {
    if (name) clip.name = *name;
    if (Problem p = GroupParam(call.query, clip.group)) return p;
    if (Problem p = TagMapParams(call.query, clip.tags)) return p;
    if (auto description = Param(call.query, "description")) clip.description = *description;
  }

  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto skeleton_id = writer_->PutSkeleton(motion.skeleton);
  if (!skeleton_id.ok()) return FromStatus(skeleton_id.status());
  json limits;
  {
    auto stored = writer_->GetSkeleton(*skeleton_id);  // its limits rule (set before, maybe)
    if (!stored.ok()) return FromStatus(stored.status());
    if (Problem p = ApplyClipLimits(policy, *stored, motion, limits)) return p;
  }
  clip.skeleton_id = *skeleton_id;
  Result<int64_t> id = 0;
  if (motion.keys) {
    motion.keys->skeleton_id = *skeleton_id;
    id = writer_->PutKeyframeClip(*motion.keys);
  } else {
    id = writer_->PutClip(clip);
  }
  if (!id.ok()) return FromStatus(id.status());
  auto info = writer_->GetClipInfo(*id);
  if (!info.ok()) return FromStatus(info.status());
  if (Problem p = CommitAndReload(*transaction)) return p;
  call.res.set_header("Location", "/v1/clips/" + std::to_string(*id));
  call.res.set_header("ETag", ClipETag(*id, 1));
  json answer = ClipResourceJson(*info, 1);
  answer["limits"] = std::move(limits);
  SendJson(call.res, answer, 201);
  return {};
}

Problem Service::Impl::PutClip(Call& call) {
  const std::string if_match = call.req.get_header_value("If-Match");
  if (if_match.empty()) {
    return MakeProblem(428,
                       "PUT /v1/clips/{id} needs an If-Match header with the clip's current "
                       "ETag (from GET /v1/clips/{id})");
  }
  LimitPolicy policy = LimitPolicy::kReport;
  if (Problem p = LimitsParam(call.query, policy)) return p;
  // The clip and its ETag as a reader sees them, then the body parsed, all before taking the
  // writer: a large body holds up no other write while it is parsed.
  ParsedMotion motion;
  {
    Snapshot snapshot;
    std::optional<ClipInfo> info;
    if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
    int64_t revision = 0;
    if (Problem p = CheckIfMatch(*snapshot, *info, if_match, call.res, revision)) return p;
    if (Problem p = ParseMotionBody(call, info->name, options_.limits.work, *snapshot, motion)) {
      return p;
    }
  }
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto info = writer_->FindClip(call.params[0]);  // again: another write may have come first
  if (!info.ok()) return FromStatus(info.status());
  int64_t revision = 0;
  if (Problem p = CheckIfMatch(*writer_, *info, if_match, call.res, revision)) return p;
  auto skeleton_id = writer_->PutSkeleton(motion.skeleton);
  if (!skeleton_id.ok()) return FromStatus(skeleton_id.status());
  json limits;
  {
    auto stored = writer_->GetSkeleton(*skeleton_id);  // its limits rule (set before, maybe)
    if (!stored.ok()) return FromStatus(stored.status());
    if (Problem p = ApplyClipLimits(policy, *stored, motion, limits)) return p;
  }
  motion.clip.skeleton_id = *skeleton_id;
  Result<int64_t> next = 0;
  if (motion.keys) {
    motion.keys->skeleton_id = *skeleton_id;
    next = writer_->ReviseKeyframeClip(info->id, revision, *motion.keys, call.who.name);
  } else {
    next = writer_->ReviseClip(info->id, revision, motion.clip, call.who.name);
  }
  if (!next.ok()) return FromStatus(next.status());
  auto after = writer_->GetClipInfo(info->id);
  if (!after.ok()) return FromStatus(after.status());
  if (Problem p = CommitAndReload(*transaction)) return p;
  call.res.set_header("ETag", ClipETag(info->id, *next));
  json answer = ClipResourceJson(*after, *next);
  answer["limits"] = std::move(limits);
  SendJson(call.res, answer);
  return {};
}

Problem Service::Impl::DeleteClip(Call& call) {
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto info = writer_->FindClip(call.params[0]);
  if (!info.ok()) return FromStatus(info.status());
  const std::string if_match = call.req.get_header_value("If-Match");
  if (!if_match.empty()) {
    int64_t revision = 0;
    if (Problem p = CheckIfMatch(*writer_, *info, if_match, call.res, revision)) return p;
  }
  if (Status s = writer_->RemoveClip(info->id); !s.ok()) return FromStatus(s);
  if (Problem p = CommitAndReload(*transaction)) return p;
  call.res.status = 204;
  return {};
}

Problem Service::Impl::ListRevisions(Call& call) {
  Snapshot snapshot;
  std::optional<ClipInfo> info;
  if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
  auto revisions = snapshot->ListRevisions(info->id);
  if (!revisions.ok()) return FromStatus(revisions.status());
  json list = json::array();
  for (const ClipRevision& r : *revisions) {
    list.push_back({{"revision", r.revision},
                    {"etag", ClipETag(info->id, r.revision)},
                    {"current", r.current},
                    {"created_at", r.created_at},
                    {"author", r.author},
                    {"skeleton_id", r.skeleton_id},
                    {"fps", r.fps},
                    {"frame_count", r.frame_count},
                    {"joint_count", r.joint_count},
                    {"has_translations", r.has_translations},
                    {"source_file", r.source_file},
                    {"content_hash", r.content_hash},
                    {"frames_kept", r.frames_kept}});
  }
  SendJson(call.res, {{"clip_id", info->id}, {"revisions", std::move(list)}});
  return {};
}

}  // namespace motionkb
