#pragma once
// The use case behind `motionkb show CLIP` and `GET /v1/clips/{id}`: a clip with its skeleton,
// its feet and its analysis, read in one go. No printing; the shells render it (the JSON is
// app/clip_views.h ClipDetailJson).

#include <cstdint>
#include <optional>
#include <string>

#include "base/status.h"
#include "db/library.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/skeleton.h"

namespace motionkb {

struct ClipShowRequest {
  std::string clip;  // the clip's name or #id
};

struct ClipDetail {
  ClipInfo info;
  int64_t revision = 0;  // the clip's current revision (the service's ETag carries it)
  Skeleton skeleton;
  int64_t skeleton_clip_count = 0;  // clips that use the skeleton, this one included
  // The joints analysis follows; feet_error says why they are unknown when absent.
  std::optional<SkeletonFeet> feet;
  std::string feet_error;
  std::optional<ClipAnalysis> analysis;  // absent before the clip is analysed
};

// kNotFound naming the clip when no clip has that name or id; any other error of the library.
Result<ClipDetail> ShowClip(Library& library, const ClipShowRequest& request);

}  // namespace motionkb
