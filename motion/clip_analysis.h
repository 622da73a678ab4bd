#pragma once
// Gait and orientation analysis of one clip: foot contacts, steps, gait cycles, gait class and
// the root trajectory's facts (speed, headings, turn rate), per clip and per gait cycle.
// docs/analysis.md specifies every rule and threshold.
//
// The analysis is a stateless job over world positions of the joints it follows
// (AnalyzeTracks); AnalyzeClip extracts those positions from a clip with forward kinematics
// and runs it. Conventions: metres, seconds, radians; Y up; heading = atan2(v.x, v.z);
// angles relative to the facing are positive to the character's left; turn rate positive =
// turning left. Facts that cannot be measured are NaN.

#include <cstdint>
#include <glm/vec3.hpp>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/feet.h"
#include "motion/skeleton.h"

namespace motionkb {

// The version of the rules below; stored with each analysis so stale ones can be found.
inline constexpr int kAnalysisVersion = 1;

inline constexpr float kNoFact = std::numeric_limits<float>::quiet_NaN();

enum class GaitClass : uint8_t { kUnknown, kStationary, kWalk, kRun, kJump };
inline constexpr int kGaitClassCount = 5;
const char* GaitClassName(GaitClass gait);  // "unknown", "stationary", "walk", "run", "jump"
// kInvalidArgument naming the text when it is not one of the names above.
Result<GaitClass> ParseGaitClass(std::string_view text);

// Thresholds. Lengths and speeds are multiples of the leg length L (hip to ankle, measured on
// the clip), so they scale with the skeleton; times are seconds.
struct AnalysisOptions {
  float contact_height_on = 0.025f;        // x L: a foot point lower than this above its planted
                                           // height may start a contact ...
  float contact_speed_on = 0.6f;           // x L/s: ... when it is also slower than this
  float contact_height_off = 0.05f;        // x L: a contact lasts while some point stays this low
  float contact_speed_off = 1.0f;          // x L/s: ... and this slow
  float min_contact_seconds = 0.05f;       // shorter contacts are dropped
  float min_step_length = 0.1f;            // x L: a contact is a step when the foot lands this far
                                           // from where it last stood
  float min_flight_seconds = 0.05f;        // no foot down this long between two steps: a flight
  float min_jump_seconds = 0.25f;          // a flight this long ...
  float min_jump_rise = 0.1f;              // x L: ... with the pelvis this far above its standing
                                           // height is a jump, unless it goes from one foot to
                                           // the other as running does:
  float jump_pair_seconds = 0.1f;          // feet leaving or landing this close together move as
                                           // a pair (a two-footed jump)
  float trajectory_window_seconds = 0.5f;  // box filter over the pelvis's floor-plane path
  float min_travel_speed = 0.15f;          // x L/s: slower clips have no travel heading/direction
};

// World positions of the followed joints, [frame], metres. Each non-empty span holds
// frame_count entries; toes may be empty.
struct GaitTracks {
  double fps = 30.0;
  int frame_count = 0;
  std::span<const glm::vec3> pelvis;
  std::span<const glm::vec3> left_hip, right_hip;
  std::span<const glm::vec3> left_foot, right_foot;
  std::span<const glm::vec3> left_toe, right_toe;
  float leg_length = 0.0f;  // metres, > 0: hip to ankle along the leg
};

// A foot's contact with the ground: frames first..last inclusive.
struct FootContact {
  Side foot = Side::kLeft;
  int first = 0;
  int last = 0;
  bool step = false;  // it lands away from where the foot last stood (or is its first landing)
  float x = 0.0f;     // mean floor-plane position of the ankle during the contact, metres
  float z = 0.0f;
};

// Facts shared by a clip and each of its gait cycles.
struct MotionFacts {
  float speed = kNoFact;             // m/s along the floor-plane path
  float stride = kNoFact;            // m between successive contacts of the same foot
  float cadence = kNoFact;           // steps per minute
  float turn_rate = kNoFact;         // rad/s, positive = turning left
  float travel_heading = kNoFact;    // rad, world: atan2(v.x, v.z) of the path's direction
  float travel_direction = kNoFact;  // rad, relative to the facing: 0 forward, +pi/2 left
  float vertical_range = kNoFact;    // m, pelvis height max - min
};

// One gait cycle: from a contact onset of `foot` to its next onset (frames first..last).
struct GaitCycle {
  Side foot = Side::kLeft;
  int first = 0;
  int last = 0;
  GaitClass gait = GaitClass::kUnknown;  // walk or run, from its own contact pattern
  MotionFacts facts;                     // its duration is (last - first) / fps
};

struct ClipAnalysis {
  int version = kAnalysisVersion;
  int frame_count = 0;
  double fps = 30.0;
  FeetSource feet = FeetSource::kNone;
  std::string note;  // why gait facts are missing ("" when they are present)
  GaitClass gait = GaitClass::kUnknown;
  float leg_length = kNoFact;                          // m
  float ground_height = kNoFact;                       // m: planted height of the lowest foot point
  MotionFacts facts;                                   // over the whole clip
  float speed_min = kNoFact, speed_max = kNoFact;      // over the cycles (the clip's when none)
  float facing_start = kNoFact, facing_end = kNoFact;  // rad: facing heading near the ends
  float turn_angle = kNoFact;       // rad: facing change between the first and the last window
  float max_flight_seconds = 0.0f;  // longest span with no foot down between contacts
  int step_count = 0;
  std::vector<FootContact> contacts;  // ordered by first frame, then left before right
  std::vector<GaitCycle> cycles;      // ordered by first frame

  double duration_seconds() const { return frame_count > 1 ? (frame_count - 1) / fps : 0.0; }
  bool has_gait() const { return feet != FeetSource::kNone; }
};

// The analysis over tracks as a job (the shape of query/pose.h's jobs, after ozz-animation):
// the caller's tracks and options in, Run() writes *output. Its steps, in order: the contact
// pattern of motion/foot_contacts.h (planted heights, contacts, steps, flights, gait class),
// then the gait cycles and the clip's trajectory facts.
struct AnalyzeTracksJob {
  GaitTracks tracks;
  AnalysisOptions options;
  ClipAnalysis* output = nullptr;

  // kInvalidArgument when spans and frame_count disagree, fps or leg_length is not positive,
  // or output is null.
  Status Validate() const;
  // Validate(), then the analysis: *output is overwritten (its vectors are reused);
  // output->feet is set to kNames (AnalyzeClip sets where the feet really came from).
  Status Run() const;
};

// Runs an AnalyzeTracksJob over tracks into *out (errors as its Validate).
Status AnalyzeTracks(const GaitTracks& tracks, const AnalysisOptions& options, ClipAnalysis* out);

// Positions of the followed joints, filled by ExtractTracks; keep one per thread to reuse
// its buffers.
struct TrackBuffers {
  std::vector<glm::vec3> pelvis, left_hip, right_hip, left_foot, right_foot, left_toe, right_toe;
  std::vector<float> leg;  // per-frame leg lengths (scratch)
  GaitTracks tracks;       // spans into the vectors above
};

// Forward kinematics of only the followed joints and their ancestors. feet.found() must hold.
Status ExtractTracks(const Skeleton& skeleton, const Clip& clip, const SkeletonFeet& feet,
                     TrackBuffers* buffers);

// The whole analysis of a clip. Without feet (!feet.found()) the result has no gait facts but
// still the speed, travel heading and vertical range of the pelvis guess (a joint named like
// hips or pelvis, else joint 0), and note = feet.note.
Status AnalyzeClip(const Skeleton& skeleton, const Clip& clip, const SkeletonFeet& feet,
                   const AnalysisOptions& options, ClipAnalysis* out,
                   TrackBuffers* buffers = nullptr);

// "L 10-27* 44-61* | R 0-14 27-44*": contacts as text, steps marked with '*' after the range.
std::string ContactsText(const ClipAnalysis& analysis);
// The contacts of ContactsText's text (positions are not kept: x and z are 0), ordered as in
// ClipAnalysis::contacts. kCorruption naming the text when it does not parse.
Result<std::vector<FootContact>> ParseContactsText(std::string_view text);

}  // namespace motionkb
