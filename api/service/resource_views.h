#pragma once
// What only the service writes on top of app/'s views (app/clip_views.h): a clip's ETag and
// links.

#include <cstdint>
#include <nlohmann/json.hpp>

#include "db/library.h"

namespace motionkb {

// Adds `etag` and `links` (self, frames, revisions, export, skeleton) to a view of the clip
// `info` at `revision` (app/clip_views.h ClipJson or ClipDetailJson).
void AddClipResourceFields(const ClipInfo& info, int64_t revision, nlohmann::json& view);

// app/clip_views.h ClipJson with the service's etag and links.
nlohmann::json ClipResourceJson(const ClipInfo& info, int64_t revision);

}  // namespace motionkb
