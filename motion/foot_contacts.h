#pragma once
// The contact pattern of a clip, the first steps of the gait analysis (motion/clip_analysis.h's
// AnalyzeTracksJob runs them in this order; docs/analysis.md specifies every rule): where the
// feet rest, each foot's ground contacts by a hysteresis on height and speed, which contacts
// are steps, the flights between them and the gait class the pattern shows. Stateless
// functions over GaitTracks that a caller has validated (AnalyzeTracksJob::Validate).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "motion/clip_analysis.h"

namespace motionkb {

// Frames a duration covers at fps, at least 1.
int FramesFor(double seconds, double fps);
// The value at fraction p of the sorted values (nearest rank below); `values` is scratch and
// is reordered. kNoFact for none.
float Percentile(std::vector<float>& values, double p);
inline float FloorDistance(float ax, float az, float bx, float bz) {
  return std::hypot(ax - bx, az - bz);
}

// Where the feet rest: the low (5%) percentile of each point's height, the ankles' over both
// feet and the toes' over both feet. Toes are followed only when both feet have them.
struct PlantedHeights {
  float ankle = 0.0f;
  float toe = 0.0f;  // the ankle's when toes are not followed
  bool toes = false;
  float ground() const { return std::min(ankle, toe); }
};
PlantedHeights FindPlantedHeights(const GaitTracks& tracks);

// Which frames have feet on the ground, over the contacts kept (dropped short ones do not count).
struct FootSupport {
  std::vector<uint8_t> down;       // [frame]: 1 when any foot is down
  std::vector<uint8_t> feet_down;  // [frame]: how many feet are down
};

// Both feet's contacts lasting at least min_contact_seconds, into `contacts` (cleared first,
// its capacity reused), ordered by first frame, left before right on ties; and the support
// they give.
void FindFootContacts(const GaitTracks& tracks, const AnalysisOptions& options,
                      const PlantedHeights& planted, std::vector<FootContact>& contacts,
                      FootSupport& support);

// Sets `step` on each contact that lands at least min_step_length x L from where that foot
// last stood (frame 0's ankle at first); a contact at frame 0 is the stance the clip starts
// in, never a step. Returns the steps' indices into `contacts`, in order.
std::vector<int> MarkSteps(const GaitTracks& tracks, const AnalysisOptions& options,
                           std::vector<FootContact>& contacts);

// The spans with no foot down between the first and the last contact.
struct Flights {
  int longest_frames = 0;
  // One lasted min_jump_seconds with the pelvis min_jump_rise x L above its standing height
  // (its median height while a foot is down) and was not a running stride's alternation.
  bool jumped = false;
};
Flights FindFlights(const GaitTracks& tracks, const AnalysisOptions& options,
                    const std::vector<FootContact>& contacts, const std::vector<uint8_t>& down);

// Run when the passages between consecutive onsets (frames, ascending) go through a flight of
// at least min_flight frames more often than through double support, walk when the reverse,
// `tie` otherwise (a passage with a one-frame gap and no overlap is neither).
GaitClass GaitOfPassages(const std::vector<uint8_t>& feet_down, std::span<const int> onsets,
                         int min_flight, GaitClass tie);

// The clip's gait class from its contact pattern: jump when a flight was a jump, stationary
// without steps, one step a run when a flight of min_flight frames comes just before it,
// otherwise GaitOfPassages over the steps' onsets (walk on a tie).
GaitClass ClassifyGait(const std::vector<FootContact>& contacts, const std::vector<int>& steps,
                       const FootSupport& support, bool jumped, int min_flight);

}  // namespace motionkb
