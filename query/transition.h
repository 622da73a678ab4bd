#pragma once
// Transitions between two clips of one skeleton: from clip A at frame i to clip B at frame j,
// by crossfade or by inertialization (decaying offsets), with B re-aligned to continue A's
// floor position and heading. docs/blending.md specifies the math.

#include <string_view>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

enum class TransitionMethod {
  kCrossfade,    // A keeps playing from i while B plays from j; B's weight rises 0 -> 1
  kInertialize,  // B plays from j at once; the offset from A (pose and velocity) decays to 0
};
const char* TransitionMethodName(TransitionMethod method);  // "crossfade", "inertialize"
// kInvalidArgument naming the text when it is neither name.
Result<TransitionMethod> ParseTransitionMethod(std::string_view text);

struct TransitionOptions {
  TransitionMethod method = TransitionMethod::kCrossfade;
  double duration = 0.4;   // s, > 0: the crossfade's length; inertialize's nominal length
  double half_life = 0.0;  // s, inertialize only: time for a still offset to halve; 0 means
                           // duration / 4 (what remains after the duration is < 1%)
  // Crossfade only: when both clips have foot-contact phases (query/phase.h), both play at a
  // common phase rate during the fade (A's at its start, B's at its end) so that their steps
  // stay in step. Without phases (or false) both play at their own rate.
  bool phase_align = true;
  // Plant the feet (query/foot_planting.h) during the result's contacts that overlap the
  // transition (from the frame after the switch to the end of its duration), each contact whole.
  bool plant_feet = true;
  int head_frames = -1;  // frames of A before frame i to keep (-1: all of A up to i)
  int tail_frames = -1;  // frames of B after the transition to keep (-1: all B has left)
};

// Facts about a transition, for reports and tests; frames are output frames.
struct TransitionInfo {
  int switch_frame = 0;         // output frame of A's frame i (the last frame that is A alone)
  int transition_frames = 0;    // frames after switch_frame that mix A and B (crossfade), or
                                // the nominal duration in frames (inertialize)
  double heading_change = 0.0;  // rad B was rotated about Y (A's heading - B's at j)
  double offset_x = 0.0, offset_z = 0.0;  // m B was moved in the floor plane at the switch
  // Crossfade only: m B's tail was moved further (the fade integrates blended displacements,
  // so it ends where A's and B's paces take it, not where B alone would be).
  double drift_x = 0.0, drift_z = 0.0;
  bool phase_aligned = false;  // the crossfade used both clips' phases
  int planted_contacts = 0;    // contacts whose feet were planted (plant_feet)
};

// A transition as a job (the shape of query/pose.h's jobs, after ozz-animation): the caller's
// clips and options in, Run() writes *output (and *info when set). The result is the clip
// A[.. i], the transition, then B from j on (re-aligned: rotated about the vertical
// through its motion root so that its facing at j is A's at i, moved so that the motion root's
// floor position at j is A's at i; heights are B's). The motion root is the feet's pelvis
// (motion/feet.h), else joint 0; facings are those of motion/clip_analysis.h (from the hips), else
// the motion root's +Z axis. B is resampled at A's frame rate. The feet are then planted during
// the transition (TransitionOptions::plant_feet). Where A or B run out of frames
// during the transition their last pose holds and the motion root keeps its last velocity.
// Root motion is moved on the joint that carries it (motion/motion_carrier.h): on a rig whose joint
// 0 stays still above the moving hips, joint 0 keeps A's static values throughout.
// kInvalidArgument when the clips' joint counts (or skeleton ids, when both are set) differ
// from each other or the skeleton (clips of two records: TransitionAcross), a frame is out of range
// (the message names the clip and its frame count), or an option is out of range (naming it). The
// result is named "A->B", its skeleton_id is A's.
//
// Its steps: lift the motion carrier onto joint 0 when a static root sits above it, re-align B,
// A's head, the crossfade (phase-aligned) or the inertialized switch with B's tail, the feet
// planted, the carrier lowered again.
struct TransitionJob {
  const Clip* a = nullptr;
  int frame_a = 0;  // i
  const Clip* b = nullptr;
  int frame_b = 0;  // j
  const Skeleton* skeleton = nullptr;
  TransitionOptions options;
  Clip* output = nullptr;
  TransitionInfo* info = nullptr;  // optional

  // The errors above (and kInvalidArgument when a pointer other than info is null); nothing
  // is written.
  Status Validate() const;
  // Validate(), then the transition into *output; on an error *output is untouched.
  Status Run() const;
};

// Runs a TransitionJob and returns its output.
Result<Clip> Transition(const Clip& a, int frame_a, const Clip& b, int frame_b,
                        const Skeleton& skeleton, const TransitionOptions& options,
                        TransitionInfo* info = nullptr);

// A transition between clips of two skeleton records of the same joints (Skeleton::SameJoints:
// two performers of one rig, or one record). The result is on `skeleton_a` (A's offsets win):
// B is carried onto it first (CarryClipOnto, motion/retarget.h: its root path scaled to A's leg
// length, its joint translations moved to A's rest offsets), then Transition. kInvalidArgument
// naming both clips and skeletons when the joints differ, or Transition's errors.
Result<Clip> TransitionAcross(const Clip& a, int frame_a, const Skeleton& skeleton_a, const Clip& b,
                              int frame_b, const Skeleton& skeleton_b,
                              const TransitionOptions& options, TransitionInfo* info = nullptr);

// The offset decay used by inertialization: the remaining fraction of an offset x0 with
// offset velocity v0 after t seconds, x(t) = exp(-y t) (x0 + (v0 + y x0) t), y = 1.678347 / h,
// so that a still offset (v0 = 0) halves after exactly h seconds. Returns x(t).
double DecayOffset(double x0, double v0, double half_life, double t);

}  // namespace motionkb
