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

}  // namespace motionkb
