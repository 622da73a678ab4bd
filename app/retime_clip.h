#pragma once
// `motionkb retime`: a stored clip played slower or faster along the same path
// (query/retime.h), with its quality before and after, and its JSON.

#include <nlohmann/json.hpp>
#include <string>

#include "app/setting_spelling.h"
#include "app/stored_clip.h"
#include "db/library.h"
#include "query/motion_quality.h"

namespace motionkb {

struct RetimeRequest {
  std::string clip;       // a name or "#id"
  double duration = 0.0;  // s the result lasts, > 0

  // kInvalidArgument naming `duration` as `spell` does when it is not a positive number.
  Status Validate(const SettingSpelling& spell) const;
};

// What RetimeStoredClip made: the source, the retimed clip (on the source's skeleton, named
// as the source) and the quality of both.
struct RetimeOutcome {
  StoredClip source;
  double duration = 0.0;  // s, as asked (the frames hold it to within a frame)
  Clip clip;
  MotionQuality source_quality;
  MotionQuality quality;
};

// The request validated (Validate), the clip loaded (kNotFound) and retimed; RetimeClip's
// errors are prefixed with the clip as the request names it ("walk: ...").
Result<RetimeOutcome> RetimeStoredClip(Library& library, const RetimeRequest& request,
                                       const SettingSpelling& spell);

// clip (its name), source_duration, duration (as asked), frames, source_quality and quality
// (MotionQualityJson, app/measure_quality.h).
nlohmann::json RetimeJson(const RetimeOutcome& outcome);

}  // namespace motionkb
