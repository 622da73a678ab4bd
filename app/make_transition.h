#pragma once
// `motionkb transition` and POST /v1/blend operation transition: clip A up to a frame, then B
// from a frame (query/transition.h), with the result's quality, and its JSON. Each shell
// parses its own syntax (CLIP@FRAME arguments, {"clip", "frame"} fields) and spells the
// settings its own way in messages (app/setting_spelling.h).

#include <nlohmann/json.hpp>
#include <string>

#include "app/setting_spelling.h"
#include "app/stored_clip.h"
#include "db/library.h"
#include "query/motion_quality.h"
#include "query/transition.h"

namespace motionkb {

// A transition's settings as the flags and the fields give them.
struct TransitionSettings {
  std::string method = "crossfade";  // crossfade or inertialize
  double duration = 0.4;             // s, > 0
  double half_life = 0.0;            // s, >= 0, inertialize only (0: duration / 4)
  bool phase_align = true;
  int head_frames = -1;  // -1: all of A up to its frame
  int tail_frames = -1;  // -1: all B has left

  // The options, or kInvalidArgument naming the setting as `spell` does; `bad` (optional)
  // gets the setting's own name: method, duration, half_life, head_frames or tail_frames.
  Result<TransitionOptions> Validate(const SettingSpelling& spell,
                                     std::string* bad = nullptr) const;
};

// What a caller asks: stored clip `from_clip` (a name or "#id") left at `from_frame`, clip
// `to_clip` joined at `to_frame`.
struct TransitionRequest {
  std::string from_clip;
  int from_frame = 0;
  std::string to_clip;
  int to_frame = 0;
  TransitionSettings settings;
};

// What MakeTransition made: its inputs, the facts, the clip (on A's skeleton, described as
// "transition: A@i -> B@j by METHOD") and the clip's quality.
struct TransitionOutcome {
  StoredClip from, to;
  int from_frame = 0, to_frame = 0;
  TransitionOptions options;
  TransitionInfo info;
  Clip clip;
  MotionQuality quality;
};

// The transition of two clips the caller has loaded (the service, which names its own fields
// when a clip or a frame is wrong). The errors of TransitionAcross: kInvalidArgument when the
// skeletons' joints differ or a frame is outside its clip.
Result<TransitionOutcome> MakeTransition(StoredClip from, int from_frame, StoredClip to,
                                         int to_frame, const TransitionOptions& options);

// The whole request over `library`: the settings validated (as TransitionSettings::Validate
// says, with `spell` and `bad`), the clips loaded (kNotFound), then the transition.
Result<TransitionOutcome> MakeTransition(Library& library, const TransitionRequest& request,
                                         const SettingSpelling& spell, std::string* bad = nullptr);

// A transition's facts: method, duration, half_life (the one used; null for a crossfade),
// phase_aligned, frames, switch_frame, transition_frames, heading_change_deg, offset_m,
// drift_m.
nlohmann::json TransitionFactsJson(const TransitionOptions& options, const TransitionInfo& info,
                                   int frames);

// The whole answer: from and to ({clip, clip_id, frame}), TransitionFactsJson's facts and
// quality (MotionQualityJson, app/measure_quality.h).
nlohmann::json TransitionJson(const TransitionOutcome& outcome);

}  // namespace motionkb
