#include "api/service/resource_views.h"

#include <string>
#include <utility>

#include "api/service/server_internal.h"
#include "app/clip_views.h"

namespace motionkb {

using nlohmann::json;

void AddClipResourceFields(const ClipInfo& info, int64_t revision, json& view) {
  const std::string base = "/v1/clips/" + std::to_string(info.id);
  view["etag"] = ClipETag(info.id, revision);
  view["links"] = {{"self", base},
                   {"frames", base + "/frames"},
                   {"revisions", base + "/revisions"},
                   {"export", base + "/export"},
                   {"skeleton", "/v1/skeletons/" + std::to_string(info.skeleton_id)}};
}

json ClipResourceJson(const ClipInfo& info, int64_t revision) {
  json out = ClipJson(info, revision);
  AddClipResourceFields(info, revision, out);
  return out;
}

// A pose as JSON: root_position, rotations [J][4] ([x, y, z, w]) and, with `world`, each
// joint's world position [J][3] (translations[0] must hold the root position).
json PoseJson(const Skeleton& skeleton, PoseBuffers& pose, bool world) {
  json rotations = json::array();
  for (const glm::quat& q : pose.rotations) rotations.push_back({q.x, q.y, q.z, q.w});
  json out = {{"root_position", {pose.root.x, pose.root.y, pose.root.z}},
              {"rotations", std::move(rotations)}};
  if (world) {
    std::vector<int> parents;
    parents.reserve(skeleton.joints.size());
    for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
    LocalToWorld(parents, pose.rotations, pose.translations, pose.world);
    json positions = json::array();
    for (const JointTransform& t : pose.world) {
      positions.push_back({t.position.x, t.position.y, t.position.z});
    }
    out["world_positions"] = std::move(positions);
  }
  return out;
}

}  // namespace motionkb
