#pragma once
// Gait phase: a number per frame from a clip's foot-contact timeline, and the time warp that
// maps one clip's phase onto another's. docs/locomotion.md specifies the rules.
//
// Phase is unwrapped: a left step's contact onset is a whole number (0, 1, 2, ...), a right
// step's onset a whole number plus one half, and the phase runs linearly in frames between
// successive onsets. One gait cycle of motion/clip_analysis.h (reference foot onset to its next
// onset) spans exactly one unit of phase. Only step contacts (FootContact::step) that begin
// after frame 0 are onsets; a weight shift or the stance a clip starts in is not.

#include <span>
#include <vector>

#include "base/status.h"
#include "motion/clip_analysis.h"

namespace motionkb {

// An onset: at `frame`, the phase is `phase`.
struct PhaseEvent {
  double frame = 0.0;
  double phase = 0.0;
};

// The phase of every frame of one clip, piecewise linear between onsets. Immutable; many
// threads may read one.
class PhaseTimeline {
 public:
  // From contacts ordered by first frame (ClipAnalysis::contacts). Successive onsets of the
  // same foot (a missed step of the other) advance the phase by one whole unit, so the phase
  // always increases. kInvalidArgument when fewer than two onsets are found (no phase rate).
  static Result<PhaseTimeline> FromContacts(std::span<const FootContact> contacts);

  // The phase at a (fractional) frame; before the first and after the last onset the rate of
  // the nearest interval is extrapolated.
  double PhaseAt(double frame) const;
  // The inverse of PhaseAt: the (fractional) frame where the phase is `phase`.
  double FrameAt(double phase) const;
  std::span<const PhaseEvent> events() const { return events_; }

 private:
  std::vector<PhaseEvent> events_;  // increasing in both frame and phase
};

// The phase window of a gait cycle on `timeline`: the phase at cycle.first (a whole number
// for a left reference foot, a half for a right one); the cycle ends one unit later.
// kInvalidArgument when the cycle's onsets are not onsets of the timeline.
Result<double> CyclePhaseStart(const PhaseTimeline& timeline, const GaitCycle& cycle);

// The time warp of a cycle: the source frame shown at cycle phase u in [0, 1), where u = 0 is
// a left onset and u = 0.5 a right onset, for a cycle starting at phase `start`. A cycle with a
// right reference foot (start = k + 1/2) is read from its middle: u in [0, 1/2) comes from its
// second half. Also returns through *s the position within the cycle, 0..1 from cycle.first.
double CycleFrameAt(const PhaseTimeline& timeline, double start, double u, double* s = nullptr);

}  // namespace motionkb
