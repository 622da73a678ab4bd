#include "query/transition.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "base/angles.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/motion_carrier.h"
#include "motion/retarget.h"
#include "query/foot_planting.h"
#include "query/phase.h"
#include "query/pose.h"

namespace motionkb {
namespace {

// e^-u (1 + u) = 1/2 at u = kHalfLifeRate: a still offset halves after one half-life.
constexpr double kHalfLifeRate = 1.678346990016661;
// Times the planted transition's contacts are looked at again (see Transition).
constexpr int kReplantRounds = 2;

// One sampled pose plus the world transform of the motion root.
struct Frame {
  std::vector<glm::quat> rotations;     // [joint], local
  std::vector<glm::vec3> translations;  // [joint], local; [0] the root position
  JointTransform motion;                // world transform of the motion root
};

// Shortest-arc rotation vector (axis * angle) of a unit quaternion.
glm::vec3 Log(glm::quat q) {
  if (q.w < 0.0f) q = -q;
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = glm::length(v);
  if (s < 1e-9f) return 2.0f * v;
  return v * (2.0f * std::atan2(s, q.w) / s);
}

glm::quat Exp(const glm::vec3& r) {
  const float angle = glm::length(r);
  if (angle < 1e-9f) return glm::normalize(glm::quat(1.0f, 0.5f * r.x, 0.5f * r.y, 0.5f * r.z));
  const glm::vec3 axis = r / angle;
  return glm::angleAxis(angle, axis);
}

float Smoothstep(float x) { return x * x * (3.0f - 2.0f * x); }

// A clip seen through a rigid re-alignment of its root, sampled at fractional frames.
class Source {
 public:
  Source(const Clip& clip, const Skeleton& skeleton, int motion_root)
      : clip_(clip), skeleton_(skeleton) {
    for (int j = motion_root; j > 0; j = skeleton.joints[j].parent) chain_.push_back(j);
    std::reverse(chain_.begin(), chain_.end());
    for (const Joint& joint : skeleton.joints) parents_.push_back(joint.parent);
  }

  void SetAlignment(const JointTransform& align) { align_ = align; }
  int last_frame() const { return clip_.frame_count() - 1; }
  double fps() const { return clip_.fps; }
  std::span<const int> parents() const { return parents_; }

  // The pose at clip frame position f; beyond the last frame the last pose holds and the
  // motion root moves on with its last velocity (floor plane only).
  void Load(double f, Frame* out) const {
    const int joints = clip_.joint_count;
    out->rotations.resize(joints);
    out->translations.resize(joints);
    const double last = last_frame();
    const double clamped = std::clamp(f, 0.0, last);
    LoadClamped(clamped, out);
    if (f > last && last >= 1.0) {
      Frame before;
      LoadClamped(last - 1.0, &before);
      glm::vec3 velocity = out->motion.position - before.motion.position;
      velocity.y = 0.0f;
      out->motion.position += static_cast<float>(f - last) * velocity;
      SolveRoot(out);
    }
  }

  // Sets joint 0 so that the motion root's world transform is frame->motion, given the
  // chain's local values.
  void SolveRoot(Frame* frame) const {
    const JointTransform c = Chain(*frame);
    const glm::quat root = glm::normalize(frame->motion.rotation * glm::conjugate(c.rotation));
    frame->rotations[0] = root;
    frame->translations[0] = frame->motion.position - root * c.position;
  }

 private:
  void LoadClamped(double f, Frame* out) const {
    out->rotations.resize(clip_.joint_count);
    out->translations.resize(clip_.joint_count);
    glm::vec3 root(0.0f);
    // Spans are sized right and f is finite: SamplePose cannot fail here.
    (void)SamplePose(clip_, skeleton_, f / clip_.fps, TimeWrap::kClamp,
                     {&root, out->rotations, out->translations});
    out->rotations[0] = glm::normalize(align_.rotation * out->rotations[0]);
    out->translations[0] = align_.rotation * root + align_.position;
    const JointTransform c = Chain(*out);
    out->motion.rotation = out->rotations[0] * c.rotation;
    out->motion.position = out->translations[0] + out->rotations[0] * c.position;
  }

  // The chain's composite local transform from joint 0 to the motion root.
  JointTransform Chain(const Frame& frame) const {
    JointTransform c;
    for (int j : chain_) {
      c.position += c.rotation * frame.translations[j];
      c.rotation = c.rotation * frame.rotations[j];
    }
    return c;
  }

  const Clip& clip_;
  const Skeleton& skeleton_;
  std::vector<int> chain_;  // joints below 0 down to the motion root, top first
  std::vector<int> parents_;
  JointTransform align_;
};

// Facing heading of a frame: from the hips when the skeleton has them, else the motion root's
// +Z axis; radians, atan2(x, z).
double Heading(const Frame& frame, const SkeletonFeet& feet, std::span<const int> parents,
               std::vector<JointTransform>& world) {
  if (feet.found() && feet.left.hip >= 0 && feet.right.hip >= 0) {
    world.resize(frame.rotations.size());
    LocalToWorld(parents, frame.rotations, frame.translations, world);
    const glm::vec3 d = world[feet.left.hip].position - world[feet.right.hip].position;
    if (d.x * d.x + d.z * d.z > 1e-10f) return std::atan2(-d.z, d.x);
  }
  const glm::vec3 forward = frame.motion.rotation * glm::vec3(0.0f, 0.0f, 1.0f);
  return std::atan2(forward.x, forward.z);
}

void AppendFrame(const Frame& frame, bool with_translations, Clip* out) {
  out->root_positions.push_back(frame.translations[0]);
  out->rotations.insert(out->rotations.end(), frame.rotations.begin(), frame.rotations.end());
  if (with_translations) {
    out->translations.emplace_back(0.0f);
    out->translations.insert(out->translations.end(), frame.translations.begin() + 1,
                             frame.translations.end());
  }
}

std::string FrameRangeError(const char* which, const Clip& clip, int frame) {
  return std::string(which) + " frame " + std::to_string(frame) + " is outside clip '" + clip.name +
         "' (" + std::to_string(clip.frame_count()) + " frames: 0.." +
         std::to_string(clip.frame_count() - 1) + ")";
}

// The phase timeline of a clip, when its contacts give one.
std::optional<PhaseTimeline> TimelineOf(const Clip& clip, const Skeleton& skeleton,
                                        const SkeletonFeet& feet) {
  if (!feet.found()) return std::nullopt;
  ClipAnalysis analysis;
  if (!AnalyzeClip(skeleton, clip, feet, AnalysisOptions{}, &analysis).ok()) return std::nullopt;
  if (analysis.gait != GaitClass::kWalk && analysis.gait != GaitClass::kRun) return std::nullopt;
  auto timeline = PhaseTimeline::FromContacts(analysis.contacts);
  if (!timeline.ok()) return std::nullopt;
  return std::move(timeline).value();
}

// A contact is held where the clip has it outside frames first..last (weight 1; frames inside
// weigh 1e-3, so a contact inside is held at its plain mean).
void SetWindowWeights(int first, int last, PlantContact* contact) {
  contact->weights.clear();
  for (int f = contact->first; f <= contact->last; ++f) {
    contact->weights.push_back(f < first || f > last ? 1.0f : 1e-3f);
  }
}

// Merges `found` into `contacts`: a found contact that overlaps one of the same foot widens it,
// one that overlaps none is added. True when anything changed.
bool MergeContacts(const std::vector<PlantContact>& found, int first, int last,
                   std::vector<PlantContact>* contacts) {
  bool changed = false;
  for (const PlantContact& f : found) {
    PlantContact* same = nullptr;
    for (PlantContact& c : *contacts) {
      if (c.foot == f.foot && c.first <= f.last && f.first <= c.last) same = &c;
    }
    if (same == nullptr) {
      contacts->push_back(f);
      changed = true;
    } else if (f.first < same->first || f.last > same->last) {
      same->first = std::min(same->first, f.first);
      same->last = std::max(same->last, f.last);
      SetWindowWeights(first, last, same);
      changed = true;
    }
  }
  return changed;
}

// The contacts (AnalyzeClip, default options) of `clip` that overlap frames first..last, whole,
// with SetWindowWeights. Only frames around them are analysed: from a second before to a second
// after, widened (doubled) while a contact found touches an edge of the analysed range inside the
// clip.
Result<std::vector<PlantContact>> ContactsOverlapping(const Clip& clip, const Skeleton& skeleton,
                                                      const SkeletonFeet& feet, int first,
                                                      int last) {
  const int n = clip.frame_count(), joints = clip.joint_count;
  int margin = std::max(1, static_cast<int>(std::lround(clip.fps)));
  Clip part;
  part.fps = clip.fps;
  part.joint_count = joints;
  ClipAnalysis analysis;
  TrackBuffers buffers;
  for (;;) {
    const int lo = std::max(0, first - margin), hi = std::min(n - 1, last + margin);
    part.root_positions.assign(clip.root_positions.begin() + lo,
                               clip.root_positions.begin() + hi + 1);
    const auto cells = [&](int f) { return static_cast<std::ptrdiff_t>(f) * joints; };
    part.rotations.assign(clip.rotations.begin() + cells(lo),
                          clip.rotations.begin() + cells(hi + 1));
    if (clip.has_translations()) {
      part.translations.assign(clip.translations.begin() + cells(lo),
                               clip.translations.begin() + cells(hi + 1));
    }
    MOTIONKB_RETURN_IF_ERROR(
        AnalyzeClip(skeleton, part, feet, AnalysisOptions{}, &analysis, &buffers));
    std::vector<PlantContact> contacts;
    bool touches = false;
    for (const FootContact& c : analysis.contacts) {
      const int from = c.first + lo, to = c.last + lo;
      if (to < first || from > last) continue;
      touches = touches || (from == lo && lo > 0) || (to == hi && hi < n - 1);
      contacts.push_back({c.foot, from, to, -1, {}, {}});
      SetWindowWeights(first, last, &contacts.back());
    }
    if (!touches || (lo == 0 && hi == n - 1)) return contacts;
    margin *= 2;
  }
}

}  // namespace

const char* TransitionMethodName(TransitionMethod method) {
  return method == TransitionMethod::kCrossfade ? "crossfade" : "inertialize";
}

Result<TransitionMethod> ParseTransitionMethod(std::string_view text) {
  if (text == "crossfade") return TransitionMethod::kCrossfade;
  if (text == "inertialize") return TransitionMethod::kInertialize;
  return Status::InvalidArgument("method '" + std::string(text) +
                                 "' is not one of crossfade, inertialize");
}

double DecayOffset(double x0, double v0, double half_life, double t) {
  const double y = kHalfLifeRate / half_life;
  return std::exp(-y * t) * (x0 + (v0 + y * x0) * t);
}

namespace {

// A transition of clips whose root motion is on joint 0 (lifted: motion/motion_carrier.h), in
// progress: the inputs, validated (TransitionJob::Validate), and what the steps share.
struct LiftedTransition {
  LiftedTransition(const Clip& a_in, int frame_a_in, const Clip& b_in, int frame_b_in,
                   const Skeleton& skeleton_in, const SkeletonFeet& feet_in,
                   const TransitionOptions& options_in)
      : a(a_in),
        b(b_in),
        frame_a(frame_a_in),
        frame_b(frame_b_in),
        skeleton(skeleton_in),
        feet(feet_in),
        options(options_in),
        fps(a_in.fps),
        step_b(b_in.fps / a_in.fps),
        joints(skeleton_in.joint_count()),
        n(std::max(1, static_cast<int>(std::lround(options_in.duration * a_in.fps)))),
        with_translations(a_in.has_translations() || b_in.has_translations()),
        source_a(a_in, skeleton_in, feet_in.pelvis >= 0 ? feet_in.pelvis : 0),
        source_b(b_in, skeleton_in, feet_in.pelvis >= 0 ? feet_in.pelvis : 0) {}

  const Clip& a;
  const Clip& b;
  const int frame_a, frame_b;
  const Skeleton& skeleton;
  const SkeletonFeet& feet;
  const TransitionOptions& options;
  const double fps;     // the output's: A's
  const double step_b;  // B frames per output frame
  const int joints;
  const int n;  // the duration in output frames, at least 1
  const bool with_translations;
  Source source_a;  // the motion root is the feet's pelvis, else joint 0
  Source source_b;
  JointTransform align;  // B's re-alignment, set by AlignB
};

// Rotates B about Y so that its facing at j is A's at i and moves it so that the motion roots'
// floor positions match; records the turn and the offset.
void AlignB(LiftedTransition& x, TransitionInfo& facts) {
  std::vector<JointTransform> world;
  Frame fa, fb;
  x.source_a.Load(x.frame_a, &fa);
  x.source_b.Load(x.frame_b, &fb);
  const double heading_a = Heading(fa, x.feet, x.source_a.parents(), world);
  const double heading_b = Heading(fb, x.feet, x.source_b.parents(), world);
  const double turn = std::remainder(heading_a - heading_b, 2.0 * kPi);
  x.align.rotation = glm::angleAxis(static_cast<float>(turn), glm::vec3(0.0f, 1.0f, 0.0f));
  const glm::vec3 moved = x.align.rotation * fb.motion.position;
  x.align.position =
      glm::vec3(fa.motion.position.x - moved.x, 0.0f, fa.motion.position.z - moved.z);
  x.source_b.SetAlignment(x.align);
  facts.heading_change = turn;
  facts.offset_x = x.align.position.x;
  facts.offset_z = x.align.position.z;
}

// A's head up to and including frame i, frames as they are; sets the switch frame.
void AppendHead(LiftedTransition& x, TransitionInfo& facts, Clip* out) {
  const int head_first =
      x.options.head_frames < 0 ? 0 : std::max(0, x.frame_a - x.options.head_frames);
  Frame scratch;
  for (int f = head_first; f <= x.frame_a; ++f) {
    x.source_a.Load(f, &scratch);
    AppendFrame(scratch, x.with_translations, out);
  }
  facts.switch_frame = x.frame_a - head_first;
}

// The clips' frame positions through a crossfade, [k] for output frame switch + k (k < n): both
// at a common phase rate when `phase_a` and `phase_b` are set (A's at the fade's start, B's at
// its end), else each at its own rate; then, when B has A's frame rate, B's shifted so that
// its tail plays B's own frames. Returns B's frame position the tail starts before (its last
// position in the fade).
double FadePositions(const LiftedTransition& x, const std::optional<PhaseTimeline>& phase_a,
                     const std::optional<PhaseTimeline>& phase_b, std::vector<double>& a_at,
                     std::vector<double>& b_at) {
  const int n = x.n;
  const double step_b = x.step_b;
  const bool aligned = phase_a.has_value() && phase_b.has_value();
  a_at.assign(n, x.frame_a);
  b_at.assign(n, x.frame_b);
  double a_pos = x.frame_a;
  double b_pos = x.frame_b;
  for (int k = 1; k < n; ++k) {
    const float w = Smoothstep(static_cast<float>(k) / static_cast<float>(n));
    if (aligned) {
      // Both advance by the blended phase rate (phase units per output frame).
      const double pa = phase_a->PhaseAt(a_pos), pb = phase_b->PhaseAt(b_pos);
      const double rate_a = phase_a->PhaseAt(a_pos + 1.0) - pa;
      const double rate_b = phase_b->PhaseAt(b_pos + step_b) - pb;
      const double rate = (1.0 - w) * rate_a + w * rate_b;
      a_pos = rate_a > 0.0 ? phase_a->FrameAt(pa + rate) : a_pos + 1.0;
      b_pos = rate_b > 0.0 ? phase_b->FrameAt(pb + rate) : b_pos + step_b;
    } else {
      a_pos += 1.0;
      b_pos += step_b;
    }
    a_at[k] = a_pos;
    b_at[k] = b_pos;
  }
  // When B has A's frame rate, its tail plays B's own frames: the fractional frame the fade
  // ends on is moved to the nearest whole one, the shift spread over the fade (B's pace
  // changes by at most half a frame per fade). A tail sampled between frames would skate
  // differently from B.
  if (std::abs(step_b - std::round(step_b)) < 1e-9) {
    const double end = b_pos + step_b;
    const double shift = std::round(end) - end;
    for (int k = 1; k < n; ++k) b_at[k] += shift * k / n;
    b_pos += shift;
  }
  return b_pos;
}

// The crossfade after the switch, then B's tail from where the fade left it (moved on by the
// fade's drift, recorded in facts).
void AppendCrossfade(LiftedTransition& x, TransitionInfo& facts, Clip* out) {
  const int n = x.n;
  const int joints = x.joints;
  std::optional<PhaseTimeline> phase_a, phase_b;
  if (x.options.phase_align) {
    phase_a = TimelineOf(x.a, x.skeleton, x.feet);
    if (phase_a) phase_b = TimelineOf(x.b, x.skeleton, x.feet);
  }
  facts.phase_aligned = phase_a.has_value() && phase_b.has_value();
  std::vector<double> a_at, b_at;
  double b_pos = FadePositions(x, phase_a, phase_b, a_at, b_at);
  // The motion root's floor position integrates the blended per-frame displacements (a
  // blend of positions would add the speed at which A and B drift apart); its height and
  // rotation blend directly.
  Frame fa, fb, blended;
  blended.rotations.resize(joints);
  blended.translations.resize(joints);
  x.source_a.Load(x.frame_a, &fa);
  x.source_b.Load(x.frame_b, &fb);
  glm::vec3 floor = fa.motion.position;
  glm::vec3 last_a = fa.motion.position, last_b = fb.motion.position;
  for (int k = 1; k < n; ++k) {
    const float w = Smoothstep(static_cast<float>(k) / static_cast<float>(n));
    x.source_a.Load(a_at[k], &fa);
    x.source_b.Load(b_at[k], &fb);
    for (int j = 1; j < joints; ++j) {
      blended.rotations[j] = FastSlerp(fa.rotations[j], fb.rotations[j], w);
      blended.translations[j] = glm::mix(fa.translations[j], fb.translations[j], w);
    }
    blended.motion.rotation = FastSlerp(fa.motion.rotation, fb.motion.rotation, w);
    floor += glm::mix(fa.motion.position - last_a, fb.motion.position - last_b, w);
    last_a = fa.motion.position;
    last_b = fb.motion.position;
    blended.motion.position = floor;
    blended.motion.position.y = glm::mix(fa.motion.position.y, fb.motion.position.y, w);
    x.source_b.SolveRoot(&blended);
    AppendFrame(blended, x.with_translations, out);
  }
  b_pos += x.step_b;
  // B's tail continues from where the integrated floor position got to.
  x.source_b.Load(b_pos, &fb);
  floor += fb.motion.position - last_b;
  x.align.position +=
      glm::vec3(floor.x - fb.motion.position.x, 0.0f, floor.z - fb.motion.position.z);
  facts.drift_x = floor.x - fb.motion.position.x;
  facts.drift_z = floor.z - fb.motion.position.z;
  x.source_b.SetAlignment(x.align);
  // The tail: B from where the fade left it.
  const int tail_available = std::max(
      0, static_cast<int>(std::floor((x.b.frame_count() - 1 - b_pos) / x.step_b + 1e-9)) + 1);
  const int tail = x.options.tail_frames < 0 ? tail_available
                                             : std::min(x.options.tail_frames + 1, tail_available);
  for (int m = 0; m < std::max(tail, 1); ++m) {
    x.source_b.Load(b_pos + m * x.step_b, &fb);
    AppendFrame(fb, x.with_translations, out);
  }
}

// What inertialization decays at the switch, per joint (j >= 1) and for the motion root: A's
// pose at i minus B's at j, and A's velocity (backward difference into i) minus B's (forward
// difference out of j); rotations as rotation vectors.
struct SwitchOffsets {
  std::vector<glm::vec3> rotation, rotation_velocity, translation, translation_velocity;
  glm::vec3 motion_rotation{0.0f}, motion_rotation_velocity{0.0f};
  glm::vec3 motion_position{0.0f}, motion_velocity{0.0f};
};

SwitchOffsets OffsetsAtSwitch(LiftedTransition& x) {
  const int joints = x.joints;
  Frame fa, fb, a_prev, b_next;
  x.source_a.Load(std::max(0, x.frame_a - 1), &a_prev);
  x.source_a.Load(x.frame_a, &fa);
  x.source_b.Load(x.frame_b, &fb);
  x.source_b.Load(x.frame_b + x.step_b, &b_next);
  const bool a_moves = x.frame_a > 0;
  const bool b_moves = x.frame_b < x.b.frame_count() - 1;
  SwitchOffsets o;
  o.rotation.resize(joints);
  o.rotation_velocity.resize(joints);
  o.translation.resize(joints);
  o.translation_velocity.resize(joints);
  const float inv_dt = static_cast<float>(x.fps);
  for (int j = 1; j < joints; ++j) {
    o.rotation[j] = Log(fa.rotations[j] * glm::conjugate(fb.rotations[j]));
    const glm::vec3 va = a_moves
                             ? Log(fa.rotations[j] * glm::conjugate(a_prev.rotations[j])) * inv_dt
                             : glm::vec3(0.0f);
    const glm::vec3 vb = b_moves
                             ? Log(b_next.rotations[j] * glm::conjugate(fb.rotations[j])) * inv_dt
                             : glm::vec3(0.0f);
    o.rotation_velocity[j] = va - vb;
    o.translation[j] = fa.translations[j] - fb.translations[j];
    o.translation_velocity[j] =
        (a_moves ? (fa.translations[j] - a_prev.translations[j]) * inv_dt : glm::vec3(0.0f)) -
        (b_moves ? (b_next.translations[j] - fb.translations[j]) * inv_dt : glm::vec3(0.0f));
  }
  o.motion_rotation = Log(fa.motion.rotation * glm::conjugate(fb.motion.rotation));
  o.motion_rotation_velocity =
      (a_moves ? Log(fa.motion.rotation * glm::conjugate(a_prev.motion.rotation)) * inv_dt
               : glm::vec3(0.0f)) -
      (b_moves ? Log(b_next.motion.rotation * glm::conjugate(fb.motion.rotation)) * inv_dt
               : glm::vec3(0.0f));
  o.motion_position = fa.motion.position - fb.motion.position;
  o.motion_velocity =
      (a_moves ? (fa.motion.position - a_prev.motion.position) * inv_dt : glm::vec3(0.0f)) -
      (b_moves ? (b_next.motion.position - fb.motion.position) * inv_dt : glm::vec3(0.0f));
  return o;
}

// B from j on with the switch's offsets decaying (DecayOffset), for the nominal duration and
// then as much of B's tail as options.tail_frames asks (all B has left by default).
void AppendInertialized(LiftedTransition& x, Clip* out) {
  const TransitionOptions& options = x.options;
  const double half_life = options.half_life > 0.0 ? options.half_life : options.duration / 4.0;
  const SwitchOffsets o = OffsetsAtSwitch(x);
  const double b_left = (x.b.frame_count() - 1 - x.frame_b) / x.step_b;  // output frames B has
  const int available = std::max(x.n, static_cast<int>(std::floor(b_left + 1e-9)));
  const int frames = options.tail_frames < 0 ? available : x.n + options.tail_frames;
  const double dt = 1.0 / x.fps;
  const double y = kHalfLifeRate / half_life;
  Frame fb, blended;
  blended.rotations.resize(x.joints);
  blended.translations.resize(x.joints);
  for (int k = 1; k <= frames; ++k) {
    const double t = k * dt;
    // x(t) = e^-yt (x0 + (v0 + y x0) t) = e^-yt (1 + y t) x0 + e^-yt t v0.
    const float cx = static_cast<float>(std::exp(-y * t) * (1.0 + y * t));
    const float cv = static_cast<float>(std::exp(-y * t) * t);
    x.source_b.Load(x.frame_b + k * x.step_b, &fb);
    for (int j = 1; j < x.joints; ++j) {
      blended.rotations[j] =
          glm::normalize(Exp(cx * o.rotation[j] + cv * o.rotation_velocity[j]) * fb.rotations[j]);
      blended.translations[j] =
          fb.translations[j] + cx * o.translation[j] + cv * o.translation_velocity[j];
    }
    blended.motion.rotation = glm::normalize(
        Exp(cx * o.motion_rotation + cv * o.motion_rotation_velocity) * fb.motion.rotation);
    blended.motion.position = fb.motion.position + cx * o.motion_position + cv * o.motion_velocity;
    x.source_b.SolveRoot(&blended);
    AppendFrame(blended, x.with_translations, out);
  }
}

// The result's contacts that overlap the frames that mix A and B (inertialize: its nominal
// duration; the offsets left after it are below 1%), planted whole where A or B alone have
// them. Planting slows a foot in the frames around its contact, so the planted result may
// have a contact a frame longer (or one more): those are planted again, on the unplanted
// frames, a few rounds at most.
Status PlantTransition(const Skeleton& skeleton, const SkeletonFeet& feet, TransitionInfo& facts,
                       Clip* out) {
  const int first = facts.switch_frame + 1;
  const int last = facts.switch_frame + facts.transition_frames;
  auto contacts = ContactsOverlapping(*out, skeleton, feet, first, last);
  if (!contacts.ok()) return contacts.status();
  Clip planted;
  for (int round = 0;; ++round) {
    planted = *out;
    MOTIONKB_RETURN_IF_ERROR(PlantFeet(skeleton, feet, *contacts, PlantOptions{}, &planted));
    if (round == kReplantRounds) break;
    auto found = ContactsOverlapping(planted, skeleton, feet, first, last);
    if (!found.ok()) return found.status();
    if (!MergeContacts(*found, first, last, &*contacts)) break;
  }
  *out = std::move(planted);
  facts.planted_contacts = static_cast<int>(contacts->size());
  return Status::Ok();
}

// The transition of lifted clips, already validated (TransitionJob::Validate): B re-aligned,
// A's head, the crossfade or the inertialized switch with B's tail, the feet planted.
Result<Clip> TransitionOfLifted(const Clip& a, int frame_a, const Clip& b, int frame_b,
                                const Skeleton& skeleton, const SkeletonFeet& feet,
                                const TransitionOptions& options, TransitionInfo* info) {
  LiftedTransition x(a, frame_a, b, frame_b, skeleton, feet, options);
  TransitionInfo facts;
  AlignB(x, facts);
  Clip out;
  out.name = a.name + "->" + b.name;
  out.group = a.group;
  out.skeleton_id = a.skeleton_id;
  out.joint_count = x.joints;
  out.fps = x.fps;
  AppendHead(x, facts, &out);
  facts.transition_frames = options.method == TransitionMethod::kCrossfade ? x.n - 1 : x.n;
  if (options.method == TransitionMethod::kCrossfade) {
    AppendCrossfade(x, facts, &out);
  } else {
    AppendInertialized(x, &out);
  }
  if (options.plant_feet && feet.found()) {
    MOTIONKB_RETURN_IF_ERROR(PlantTransition(skeleton, feet, facts, &out));
  }
  if (info != nullptr) *info = facts;
  return out;
}

}  // namespace

Status TransitionJob::Validate() const {
  if (a == nullptr || b == nullptr || skeleton == nullptr || output == nullptr) {
    return Status::InvalidArgument("a transition needs clips a and b, a skeleton and an output");
  }
  MOTIONKB_RETURN_IF_ERROR(a->Validate(*skeleton));
  MOTIONKB_RETURN_IF_ERROR(b->Validate(*skeleton));
  if (a->skeleton_id != 0 && b->skeleton_id != 0 && a->skeleton_id != b->skeleton_id) {
    return Status::InvalidArgument(
        "clips '" + a->name + "' and '" + b->name + "' animate different skeletons (#" +
        std::to_string(a->skeleton_id) + " and #" + std::to_string(b->skeleton_id) +
        "); carry one onto the other's skeleton first (TransitionAcross)");
  }
  if (frame_a < 0 || frame_a >= a->frame_count()) {
    return Status::InvalidArgument(FrameRangeError("from", *a, frame_a));
  }
  if (frame_b < 0 || frame_b >= b->frame_count()) {
    return Status::InvalidArgument(FrameRangeError("to", *b, frame_b));
  }
  if (!(options.duration > 0.0) || !std::isfinite(options.duration)) {
    return Status::InvalidArgument("duration must be a positive number of seconds");
  }
  if (!(options.half_life >= 0.0) || !std::isfinite(options.half_life)) {
    return Status::InvalidArgument("half-life must be a number of seconds >= 0");
  }
  return Status::Ok();
}

Status TransitionJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  const SkeletonFeet feet = DetectFeet(*skeleton);
  // Re-alignment and blending act on the joint that carries the motion; with a static joint 0
  // above it they would drag joint 0 away from the body and blend the carrier's world
  // transform as a local pose. The result keeps A's static joints.
  const Clip* clips[] = {a, b};
  const int carrier = CommonMotionCarrier(*skeleton, clips, feet.pelvis);
  if (carrier == 0) {
    auto out = TransitionOfLifted(*a, frame_a, *b, frame_b, *skeleton, feet, options, info);
    if (!out.ok()) return out.status();
    *output = std::move(out).value();
    return Status::Ok();
  }
  const Clip lifted_a = LiftCarrier(*skeleton, *a, carrier);
  const Clip lifted_b = LiftCarrier(*skeleton, *b, carrier);
  auto out =
      TransitionOfLifted(lifted_a, frame_a, lifted_b, frame_b, *skeleton, feet, options, info);
  if (!out.ok()) return out.status();
  MOTIONKB_RETURN_IF_ERROR(LowerCarrier(*skeleton, *a, carrier, &*out));
  *output = std::move(out).value();
  return Status::Ok();
}

Result<Clip> Transition(const Clip& a, int frame_a, const Clip& b, int frame_b,
                        const Skeleton& skeleton, const TransitionOptions& options,
                        TransitionInfo* info) {
  Clip out;
  MOTIONKB_RETURN_IF_ERROR(
      (TransitionJob{&a, frame_a, &b, frame_b, &skeleton, options, &out, info}.Run()));
  return out;
}

Result<Clip> TransitionAcross(const Clip& a, int frame_a, const Skeleton& skeleton_a, const Clip& b,
                              int frame_b, const Skeleton& skeleton_b,
                              const TransitionOptions& options, TransitionInfo* info) {
  if (!skeleton_a.SameJoints(skeleton_b)) {
    return Status::InvalidArgument(
        "clips '" + a.name + "' and '" + b.name + "' animate different skeletons (#" +
        std::to_string(skeleton_a.id) + " '" + skeleton_a.name + "' and #" +
        std::to_string(skeleton_b.id) + " '" + skeleton_b.name +
        "') whose joint names or parents differ; a transition needs the same joints");
  }
  if (a.skeleton_id == b.skeleton_id || a.skeleton_id == 0 || b.skeleton_id == 0) {
    return Transition(a, frame_a, b, frame_b, skeleton_a, options, info);
  }
  if (skeleton_a.SameStructure(skeleton_b, 0.0f)) {  // two records of one body (e.g. units)
    Clip same = b;
    same.skeleton_id = a.skeleton_id;
    return Transition(a, frame_a, same, frame_b, skeleton_a, options, info);
  }
  auto carried = CarryClipOnto(b, skeleton_b, skeleton_a);
  if (!carried.ok())
    return Status(carried.status().code(), "clip '" + b.name + "': " + carried.status().message());
  carried->skeleton_id = a.skeleton_id;
  return Transition(a, frame_a, *carried, frame_b, skeleton_a, options, info);
}

}  // namespace motionkb
