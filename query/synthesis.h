#pragma once
// Speed-parametric locomotion synthesis (docs/locomotion.md): "a walk with tags S at speed v
// and turn rate w" picks neighbouring gait cycles from the index, weights them so that their
// (speed, turn rate) mix hits the target, blends them phase-aligned (query/locomotion_blend.h)
// and then measures the result with the clip analysis and corrects it, within bounds, by
// retiming (or, for a single cycle, stride scaling) and a small extra turn.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/work_limits.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/locomotion_blend.h"
#include "query/motion_quality.h"
#include "query/search.h"

namespace motionkb {

struct SynthesisRequest {
  std::vector<std::string> types;  // motion types (group paths), as search takes them
  std::vector<TagFilter> tags;     // every source carries these
  std::optional<GaitClass> gait;   // default: the gait of the cycle nearest the target
  double speed = 0.0;              // m/s, > 0
  double turn_rate = 0.0;          // rad/s, positive = left
  double duration = 0.0;           // s of output; 0: one cycle
  int max_sources = 3;             // 1..3 cycles are blended
  bool correct = true;             // measure and correct (otherwise the raw blend)
  WorkLimits limits;               // the output's frames (duration x the sources' fps)
};

// Bounds of the correction step: the blended cycle's duration (or its stride, for a single
// cycle) changes by at most this factor either way, and the extra turn by at most this rate.
inline constexpr double kMaxCorrectionScale = 1.15;
inline constexpr double kMaxExtraTurnRate = 0.1745;  // rad/s (10 deg/s)

// One chosen gait cycle with its blend weight.
struct WeightedSegment {
  int64_t clip_id = 0;
  std::string clip_name;
  int segment = -1;  // the cycle's number within its clip
  int first_frame = 0, last_frame = 0;
  GaitClass gait = GaitClass::kUnknown;
  float speed = 0.0f, turn_rate = 0.0f;  // the index's facts
  double weight = 0.0;                   // sums to 1 over the chosen
};

// The covered range of a request's candidates, for messages and reports.
struct Coverage {
  size_t cycles = 0;
  double speed_min = 0.0, speed_max = 0.0;
  double turn_min = 0.0, turn_max = 0.0;  // rad/s
};

// Chooses and weights up to max_sources cycles from the index: the target's barycentric
// weights in the best (cheapest: sum of weight x squared normalised distance) triangle of
// 8 neighbours (the two nearest in each quadrant around the target, then the nearest) in
// (speed / 0.1 m/s, turn rate / 0.1 rad/s) that contains it, else the
// nearest point of a segment between two of them, else the nearest cycle. kInvalidArgument
// when the request is malformed; kNotFound when no cycle matches; kFailedPrecondition, naming
// the covered range ("walk with style=normal covers 1.22..1.31 m/s; 2.40 m/s asked"), when
// the target is outside it.
Result<std::vector<WeightedSegment>> ChooseSources(const ClipIndex& index,
                                                   const SynthesisRequest& request,
                                                   Coverage* coverage = nullptr);

struct SynthesisResult {
  Clip clip;          // the motion (name empty), of `skeleton`
  Skeleton skeleton;  // the heaviest source's
  std::vector<WeightedSegment> sources;
  Coverage coverage;
  BlendInfo info;
  double measured_speed = 0.0;                                    // m/s, AnalyzeClip on the result
  double measured_turn_rate = 0.0;                                // rad/s
  double time_scale = 1.0, travel_scale = 1.0, extra_turn = 0.0;  // the correction applied
  int corrections = 0;                                            // measure-and-correct rounds run
  SkateReport skate;                   // of the result (query/motion_quality.h)
  double worst_source_skate_cm = 0.0;  // mean per contact, the worst source
  // What a viewer sees, against the source cycles (query/motion_quality.h CompareToSources):
  // the body's facing against its travel, the largest per-frame step of every joint, and
  // warnings when the result is worse than its sources. A result is returned either way.
  AgainstSources viewer;
};

// Blends prepared cycles with weights and corrects toward (speed, turn_rate) as above, and
// measures the result against the cycles (skate, viewer).
Result<SynthesisResult> SynthesizeFromCycles(std::span<const PreparedCycle> cycles,
                                             std::span<const float> weights, double speed,
                                             double turn_rate, double duration, bool correct);

// Source clips loaded from a library and prepared for blending.
struct LoadedCycles {
  struct Source {
    Clip clip;
    Skeleton skeleton;
    ClipAnalysis analysis;
  };
  std::vector<std::unique_ptr<Source>> sources;  // stable addresses: cycles point into them
  std::vector<PreparedCycle> cycles;
  std::vector<float> weights;
  double worst_source_skate_cm = 0.0;  // mean per contact over each source clip, the worst
  int carried = 0;  // sources carried onto the heaviest source's skeleton (below)
};
// Reads each segment's clip, skeleton and analysis and prepares its cycle. A source of another
// skeleton record with the same joints as the heaviest source's (Skeleton::SameJoints: another
// performer of the rig) is carried onto that skeleton first (CarryClipOnto, motion/retarget.h),
// so that every prepared cycle plays on the skeleton the result is made on; its skate is
// measured as recorded. Sources of other joints are left as they are (BlendCycles refuses
// them). kCorruption when a segment's cycle is not in its clip's stored analysis.
Result<LoadedCycles> LoadCycles(Library& library, const std::vector<WeightedSegment>& segments);

// The whole request: choose, load the clips and their analyses from the library, blend,
// correct.
Result<SynthesisResult> Synthesize(Library& library, const ClipIndex& index,
                                   const SynthesisRequest& request);

// Describes a request for messages: "walk with style=normal".
std::string DescribeRequest(const SynthesisRequest& request, GaitClass gait);

}  // namespace motionkb
