// Groups and skeletons: GET, PUT and DELETE /v1/groups/{path}; GET and PATCH
// /v1/skeletons/{id} and PUT /v1/skeletons/{id}/limits.

#include <cstring>
#include <map>
#include <mutex>
#include <optional>

#include "api/service/request_params.h"
#include "api/service/resource_views.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/clip_views.h"
#include "app/json_views.h"
#include "app/manage_groups.h"
#include "app/manage_skeletons.h"
#include "base/angles.h"
#include "motion/euler.h"
#include "motion/group_path.h"
#include "motion/joint_limits.h"
#include "motion/names.h"

namespace motionkb {

using nlohmann::json;

Problem Service::Impl::ListGroups(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto tree = snapshot->GroupTree("");
  if (!tree.ok()) return FromStatus(tree.status());
  SendJson(call.res, GroupJson(*tree));
  return {};
}

Problem Service::Impl::GetGroup(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto tree = snapshot->GroupTree(call.params[0]);
  if (!tree.ok()) return FromStatus(tree.status());
  SendJson(call.res, GroupJson(*tree));
  return {};
}

Problem Service::Impl::PutGroup(Call& call) {
  auto path = NormalizeGroupPath(call.params[0]);
  if (!path.ok()) return FromStatus(path.status());
  if (path->empty()) return BadRequest("the top-level group always exists", "path");
  std::optional<std::string> description;
  if (!call.body.empty()) {
    Problem problem;
    auto body = ParseJsonBody(call.body, problem);
    if (!body) return problem;
    if (Problem p = CheckObject(*body, "", {"description"})) return p;
    if (body->contains("description")) {
      std::string text;
      if (Problem p = ReadString((*body)["description"], "description", 10000, text)) return p;
      description = std::move(text);
    }
  }
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto put = motionkb::PutGroup(*writer_, *path, description);  // (this member's namesake)
  if (!put.ok()) return FromStatus(put.status());
  if (Status s = ReloadIndex(); !s.ok()) return FromStatus(s);
  if (put->created) call.res.set_header("Location", "/v1/groups/" + *path);
  SendJson(call.res, GroupJson(put->tree), put->created ? 201 : 200);
  return {};
}

Problem Service::Impl::DeleteGroup(Call& call) {
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  if (Status s = RemoveGroup(*writer_, call.params[0]); !s.ok()) return FromStatus(s);
  if (Status s = ReloadIndex(); !s.ok()) return FromStatus(s);
  call.res.status = 204;
  return {};
}

// ------------------------------------------------------------------ skeletons

Problem Service::Impl::ListSkeletons(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto list = snapshot->ListSkeletons();
  if (!list.ok()) return FromStatus(list.status());
  json out = SkeletonListJson(*list);  // as `skeleton ls --json` prints it, with links
  for (json& entry : out) {
    entry["links"] = {{"self", "/v1/skeletons/" + std::to_string(entry["id"].get<int64_t>())}};
  }
  SendJson(call.res, {{"skeletons", std::move(out)}});
  return {};
}

Problem Service::Impl::GetSkeleton(Call& call) {
  auto id = ParseId(call.params[0]);
  if (!id) return MakeProblem(404, "skeleton '" + call.params[0] + "' does not exist");
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto record = GetSkeletonRecord(*snapshot, *id);
  if (!record.ok()) return FromStatus(record.status());
  SendJson(call.res, SkeletonJson(record->skeleton, record->clip_count));
  return {};
}

// {"name": "..."}: renames the skeleton (Library::RenameSkeleton: the name rule, and no other
// skeleton of that name, else 409).
Problem Service::Impl::PatchSkeleton(Call& call) {
  auto id = ParseId(call.params[0]);
  if (!id) return MakeProblem(404, "skeleton '" + call.params[0] + "' does not exist");
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "", {"name"})) return p;
  if (!body->contains("name")) return BadRequest("field 'name' is required", "name");
  std::string name;
  if (Problem p = ReadString((*body)["name"], "name", kMaxNameBytes * 4, name)) return p;
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto renamed = RenameSkeleton(*writer_, *id, name);
  if (!renamed.ok()) {
    Problem p = FromStatus(renamed.status());
    if (renamed.status().code() == StatusCode::kInvalidArgument) p.extra["field"] = "name";
    return p;
  }
  // A PATCH answers with the resource it changed (the CLI prints what the rename did).
  SendJson(call.res, SkeletonJson(renamed->after.skeleton, renamed->after.clip_count));
  return {};
}

Problem Service::Impl::PutLimits(Call& call) {
  auto id = ParseId(call.params[0]);
  if (!id) return MakeProblem(404, "skeleton '" + call.params[0] + "' does not exist");
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "", {"joints"})) return p;
  if (!body->contains("joints")) return BadRequest("field 'joints' is required", "joints");
  const json& joints = (*body)["joints"];
  if (Problem p = CheckObject(joints, "joints", {})) {
    if (!joints.is_object()) return p;  // unknown names are checked against the skeleton below
  }
  std::map<std::string, std::optional<JointLimits>> limits;
  for (const auto& [name, value] : joints.items()) {
    const std::string where = FieldPath("joints", name);
    if (value.is_null()) {
      limits[name] = std::nullopt;
      continue;
    }
    if (Problem p = CheckObject(value, where, {"order", "min_deg", "max_deg"})) return p;
    JointLimits limit;
    std::string order = "ZXY";
    if (value.contains("order")) {
      if (Problem p = ReadString(value["order"], FieldPath(where, "order"), 3, order)) return p;
    }
    auto parsed = ParseEulerOrder(order);
    if (!parsed) {
      return BadRequest("field '" + FieldPath(where, "order") + "': '" + order +
                            "' is not an Euler order (XYZ, XZY, YXZ, YZX, ZXY, ZYX)",
                        FieldPath(where, "order"));
    }
    limit.order = *parsed;
    for (const char* key : {"min_deg", "max_deg"}) {
      const std::string field = FieldPath(where, key);
      if (!value.contains(key)) return BadRequest("field '" + field + "' is required", field);
      const json& angles = value[key];
      if (!angles.is_array() || angles.size() != 3) {
        return BadRequest("field '" + field + "': expected an array of 3 angles in degrees", field);
      }
      for (int a = 0; a < 3; ++a) {
        double deg = 0.0;
        const std::string item = field + "[" + std::to_string(a) + "]";
        if (Problem p = ReadNumber(angles[a], item, -360.0, 360.0, deg)) return p;
        (std::strcmp(key, "min_deg") == 0 ? limit.min : limit.max)[a] =
            static_cast<float>(Radians(deg));
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (limit.min[a] > limit.max[a]) {
        Problem p = BadRequest("joint '" + name + "': min_deg[" + std::to_string(a) +
                                   "] is greater than max_deg[" + std::to_string(a) + "]",
                               where);
        p.extra["joint"] = name;
        return p;
      }
    }
    limits[name] = limit;
  }
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  std::string unknown;
  auto after = SetJointLimits(*writer_, *id, limits, &unknown);
  if (!after.ok()) {
    if (unknown.empty()) return FromStatus(after.status());
    Problem p = BadRequest(after.status().message(), FieldPath("joints", unknown));
    p.extra["joint"] = unknown;
    return p;
  }
  SendJson(call.res, SkeletonJson(after->skeleton, after->clip_count));
  return {};
}

}  // namespace motionkb
