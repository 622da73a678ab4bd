#pragma once
// `motionkb synth` and POST /v1/blend operation synth: locomotion at a speed and turn rate
// from the library's gait cycles (query/synthesis.h), and its JSON (SynthesisJson,
// app/json_views.h, the one view both shells answer with).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/setting_spelling.h"
#include "base/work_limits.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/synthesis.h"

namespace motionkb {

// What a caller asks, in the flags' and the fields' words and units.
struct LocomotionRequest {
  std::vector<std::string> types;  // motion types: group paths as given (Validate normalises)
  std::vector<TagFilter> tags;     // every source carries these
  std::string gait;                // walk, run, ...; "": the nearest cycle's
  double speed = 0.0;              // m/s, > 0
  double turn_rate_deg = 0.0;      // deg/s, positive = left
  double duration = 0.0;           // s, >= 0; 0: one cycle
  int max_sources = 3;             // 1..3
  bool correct = true;             // measure and correct (else the raw blend)
  WorkLimits limits;               // the output's frames
  std::string name = "synth";      // the made clip's name

  // The query layer's request, its types normalised (motion/group_path.h, as every group path
  // is stored: "walk/" and "walk" are one type), or kInvalidArgument naming the setting as
  // `spell` does: types[i] (not a group path), gait (not a gait class), speed, turn_rate_deg,
  // duration or max_sources. `bad` (optional) gets the setting's own name ("types[1]").
  Result<SynthesisRequest> Validate(const SettingSpelling& spell, std::string* bad = nullptr) const;
};

// What SynthesizeLocomotion made: the request as the query layer took it and its result,
// whose clip is named as asked, tagged synthesized=speed and described ("synthesized: walk
// with style=normal at 1.300000 m/s").
struct LocomotionOutcome {
  SynthesisRequest request;
  SynthesisResult result;
};

// The request validated (Validate, with `spell` and `bad`) and synthesized from `library` as
// `index` finds its cycles. Errors as Synthesize's: kNotFound or kFailedPrecondition when no
// stored cycle covers the request.
Result<LocomotionOutcome> SynthesizeLocomotion(Library& library, const ClipIndex& index,
                                               const LocomotionRequest& request,
                                               const SettingSpelling& spell,
                                               std::string* bad = nullptr);

// SynthesisJson(outcome.request, outcome.result).
nlohmann::json LocomotionJson(const LocomotionOutcome& outcome);

}  // namespace motionkb
