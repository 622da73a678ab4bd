#pragma once
// Phase-aligned blending of gait cycles (docs/locomotion.md): each source cycle is time-warped
// so that its foot-contact onsets fall at the same phase, its pose is taken relative to its
// character frame (a constant-curvature path through the pelvis at the cycle's two onsets,
// facing as the hips face there), poses are blended with query/pose.h, the character frames'
// velocities (forward, sideways, turn; per cycle, in the frame's own coordinates) are blended
// and integrated, and finally the feet are planted during the blended contacts
// (query/foot_planting.h: ankle, then toe once the heel lifts, by two-bone IK).
//
// PrepareCycle does the per-source work once; BlendCycles is then cheap (no library access,
// a few small allocations per call) and may run on many threads over shared PreparedCycles.

#include <glm/vec3.hpp>
#include <memory>
#include <span>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/skeleton.h"
#include "query/phase.h"

namespace motionkb {

// One source: a gait cycle of an analysed clip. The pointers must outlive the PreparedCycle.
struct CycleSource {
  const Clip* clip = nullptr;
  const Skeleton* skeleton = nullptr;
  const ClipAnalysis* analysis = nullptr;  // of this clip (contacts and cycles)
  int cycle = 0;                           // index into analysis->cycles
  SkeletonFeet feet;                       // found (motion/feet.h)
};

// A source cycle ready to blend.
struct PreparedCycle {
  // The clip blended: the source's, or when the source's motion is carried by a joint below a
  // static joint 0 (motion/motion_carrier.h), that clip lifted onto joint 0 (held by `lifted`).
  const Clip* clip = nullptr;
  const Clip* source_clip = nullptr;  // the source's clip as given
  int carrier = 0;                    // the source's motion carrier
  std::shared_ptr<const Clip> lifted;
  const Skeleton* skeleton = nullptr;
  SkeletonFeet feet;
  GaitCycle cycle;
  PhaseTimeline timeline;
  double phase_start = 0.0;  // phase at cycle.first (k or k + 1/2)
  double duration = 0.0;     // s, (last - first) / fps
  // The character frame at cycle.first: pelvis floor position and facing heading (rad).
  glm::dvec3 frame_position{0.0};
  double frame_heading = 0.0;
  // Per cycle, in the character frame's own coordinates: the twist (x left, z forward, metres
  // per cycle; turn rad per cycle) whose integral takes the frame at cycle.first to the frame
  // at cycle.last.
  double twist_x = 0.0, twist_z = 0.0, twist_turn = 0.0;
  double stride = 0.0;  // m per cycle: the chord between the two frames
  // Fractions of the cycle each foot stays down after its onset (left at u = 0, right at 1/2).
  double duty_left = 0.6, duty_right = 0.6;
  // Loop closure, applied as s (0..1 within the cycle) grows: relative pose at cycle.first
  // minus (or times the inverse of) the relative pose at cycle.last.
  std::vector<glm::quat> loop_rotations;     // [joint]
  std::vector<glm::vec3> loop_translations;  // [joint]; entry 0 the root position
};

// kInvalidArgument naming the clip when the cycle index is out of range, the clip has no
// phase (fewer than two step onsets), its feet are not found, or the cycle does not span one
// phase unit.
Result<PreparedCycle> PrepareCycle(const CycleSource& source);

struct BlendOptions {
  double duration = 0.0;      // s of output; 0: exactly one cycle (onset to onset, snapped to
                              // whole frames)
  double fps = 0.0;           // output frame rate; 0: the heaviest source's
  double time_scale = 1.0;    // multiplies the blended cycle duration (retiming), > 0
  double travel_scale = 1.0;  // multiplies the blended forward/sideways travel (stride), > 0
  double extra_turn = 0.0;    // rad per cycle added to the blended turn
  double start_phase = 0.0;   // cycle phase of frame 0 (0: a left onset)
  bool plant_feet = true;     // keep each foot still during its contacts (foot_planting.h)
  double hold_seconds = 0.0;  // after the motion, hold the last pose this long (a stop)
};

// What BlendCycles produced, for reports.
struct BlendInfo {
  double cycle_duration = 0.0;  // s, after time_scale (and snapping in one-cycle mode)
  double stride = 0.0;          // m per cycle after travel_scale (chord of the twist)
  double turn = 0.0;            // rad per cycle
  double speed = 0.0;           // stride / cycle_duration
  double end_phase = 0.0;       // phase at the last moving frame
  int moving_frames = 0;        // frames before the hold
};

// Blends prepared cycles with `weights` (>= 0, positive sum; normalised) into a clip of the
// heaviest source's skeleton, starting at the world origin facing +Z (the motion carrier's
// floor position and facing; joints above the carrier keep the heaviest source's static values,
// joint 0 without its turn about the vertical and its floor position: at the origin too).
// All sources must share that skeleton's joint structure (names and parents) and one gait class.
// kInvalidArgument naming the source or option otherwise. The clip's name is empty, its skeleton_id
// the heaviest source's.
//
// As a job (the shape of query/pose.h's jobs, after ozz-animation): the caller's sources,
// weights and options in, Run() writes *output (and *info when set; neither on an error). Its
// steps: the cycle facts mixed by weight, the moving frames sampled phase-aligned and blended
// on the mixed character path, the hold, the feet planted, a static root placed at the
// origin, sign flips removed.
struct BlendCyclesJob {
  std::span<const PreparedCycle> sources;
  std::span<const float> weights;  // [source]
  BlendOptions options;
  Clip* output = nullptr;
  BlendInfo* info = nullptr;  // optional

  // The errors above (and kInvalidArgument for a null output); nothing is written.
  Status Validate() const;
  Status Run() const;
};

// Runs a BlendCyclesJob and returns its output.
Result<Clip> BlendCycles(std::span<const PreparedCycle> sources, std::span<const float> weights,
                         const BlendOptions& options, BlendInfo* info = nullptr);

// The largest sign flip between consecutive frames: min over joints and frames of
// dot(q[f], q[f + 1]); negative means a flip (BlendCycles never leaves one).
float MinConsecutiveDot(const Clip& clip);

}  // namespace motionkb
