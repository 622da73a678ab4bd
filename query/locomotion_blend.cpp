#include "query/locomotion_blend.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "base/angles.h"
#include "motion/forward_kinematics.h"
#include "motion/motion_carrier.h"
#include "query/foot_planting.h"
#include "query/pose.h"

namespace motionkb {
namespace {

const glm::dvec3 kUp(0.0, 1.0, 0.0);

glm::dquat Yaw(double heading) { return glm::angleAxis(heading, kUp); }

// Facing heading from the hips: forward = (left hip - right hip) x up (docs/analysis.md).
double Facing(const glm::vec3& left_hip, const glm::vec3& right_hip) {
  const glm::vec3 across = left_hip - right_hip;
  return std::atan2(-static_cast<double>(across.z), static_cast<double>(across.x));
}

// The integral over [0, s] of a frame moving with constant local velocity (vx, vz) and turn
// rate w (per unit s): the displacement in the starting frame's coordinates (x, z).
glm::dvec2 TwistDisplacement(double vx, double vz, double w, double s) {
  const double theta = w * s;
  double c = 0.0, d = 0.0;  // integrals of cos and sin of w * sigma over [0, s]
  if (std::abs(theta) > 1e-6) {
    c = std::sin(theta) / w;
    d = (1.0 - std::cos(theta)) / w;
  } else {
    c = s - w * w * s * s * s / 6.0;
    d = w * s * s / 2.0;
  }
  return {vx * c + vz * d, -vx * d + vz * c};
}

// The constant local velocity whose integral over one unit with turn w is displacement (dx, dz).
glm::dvec2 TwistFromDisplacement(double dx, double dz, double w) {
  const glm::dvec2 ex = TwistDisplacement(1.0, 0.0, w, 1.0);  // (c, -d)
  const double c = ex.x, d = -ex.y;
  const double det = c * c + d * d;
  return {(c * dx - d * dz) / det, (d * dx + c * dz) / det};
}

glm::quat Aligned(const glm::quat& q, const glm::quat& reference) {
  return glm::dot(q, reference) < 0.0f ? -q : q;
}

// Scratch for one source's sampled relative pose.
struct SourcePose {
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
};

// Samples `p` at cycle phase u into *out, relative to its character frame, loop-corrected.
Status SampleRelative(const PreparedCycle& p, double u, SourcePose* out) {
  double s = 0.0;
  const double frame = CycleFrameAt(p.timeline, p.phase_start, u, &s);
  PoseSpan span{&out->root, out->rotations, out->translations};
  MOTIONKB_RETURN_IF_ERROR(
      SamplePose(*p.clip, *p.skeleton, frame / p.clip->fps, TimeWrap::kClamp, span));
  const double heading = p.frame_heading + p.twist_turn * s;
  const glm::dvec2 d = TwistDisplacement(p.twist_x, p.twist_z, p.twist_turn, s);
  const glm::dvec3 origin = p.frame_position + Yaw(p.frame_heading) * glm::dvec3(d.x, 0.0, d.y);
  const glm::dquat inverse = Yaw(-heading);
  const glm::dvec3 root(out->root);
  out->root = glm::vec3(inverse * glm::dvec3(root.x - origin.x, root.y, root.z - origin.z));
  out->rotations[0] = glm::normalize(glm::quat(inverse) * out->rotations[0]);
  const float sf = static_cast<float>(s);
  const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);
  const size_t joints = out->rotations.size();
  for (size_t j = 0; j < joints; ++j) {
    out->rotations[j] = FastSlerp(identity, p.loop_rotations[j], sf) * out->rotations[j];
  }
  for (size_t j = 1; j < joints; ++j) out->translations[j] += p.loop_translations[j] * sf;
  out->root += p.loop_translations[0] * sf;
  out->translations[0] = out->root;
  return Status::Ok();
}

// The relative pose of `p` at one of its own frames (its character frame at `heading`,
// `origin`), for loop closure.
void RelativeAtFrame(const PreparedCycle& p, int frame, double heading, const glm::dvec3& origin,
                     glm::vec3* root, std::vector<glm::quat>& rotations,
                     std::vector<glm::vec3>& translations) {
  const Clip& clip = *p.clip;
  const int joints = clip.joint_count;
  const glm::dquat inverse = Yaw(-heading);
  const glm::dvec3 r(clip.root_positions[frame]);
  *root = glm::vec3(inverse * glm::dvec3(r.x - origin.x, r.y, r.z - origin.z));
  for (int j = 0; j < joints; ++j) {
    rotations[j] = clip.rotations[static_cast<size_t>(frame) * joints + j];
    translations[j] = j == 0 ? *root : clip.LocalTranslation(*p.skeleton, frame, j);
  }
  rotations[0] = glm::normalize(glm::quat(inverse) * rotations[0]);
}

// The fraction of a cycle the foot stays down after its onset at cycle phase `onset_u`.
double Duty(const PreparedCycle& p, const ClipAnalysis& analysis, Side side, double onset_u,
            double fallback) {
  const double phase = p.phase_start + std::fmod(onset_u - p.phase_start + 2.0, 1.0);
  const double frame = p.timeline.FrameAt(phase);
  for (const FootContact& c : analysis.contacts) {
    if (c.foot == side && std::abs(c.first - frame) < 0.5) {
      const double duty = p.timeline.PhaseAt(c.last) - p.timeline.PhaseAt(c.first);
      return std::clamp(duty, 0.05, 0.95);
    }
  }
  return fallback;
}

// The blended contacts as frames: for each foot, the frames whose phase lies in an onset's
// [on, on + duty] (left onsets at integer phases, right at halves).
std::vector<PlantContact> BlendedContacts(const std::vector<double>& phases, double duty_left,
                                          double duty_right) {
  std::vector<PlantContact> contacts;
  const int n = static_cast<int>(phases.size());
  const int first_cycle = static_cast<int>(std::floor(phases.front())) - 1;
  const int last_cycle = static_cast<int>(std::ceil(phases.back()));
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const double duty = side == Side::kLeft ? duty_left : duty_right;
    const double onset_fraction = side == Side::kLeft ? 0.0 : 0.5;
    for (int k = first_cycle; k <= last_cycle; ++k) {
      const double on = k + onset_fraction;
      const double off = on + duty;
      int a = -1, b = -1;
      for (int f = 0; f < n; ++f) {
        if (phases[f] >= on - 1e-9 && phases[f] <= off + 1e-9) {
          if (a < 0) a = f;
          b = f;
        }
      }
      if (a >= 0) contacts.push_back({side, a, b, -1, {}, {}});
    }
  }
  return contacts;
}

}  // namespace

Result<PreparedCycle> PrepareCycle(const CycleSource& source) {
  if (source.clip == nullptr || source.skeleton == nullptr || source.analysis == nullptr) {
    return Status::InvalidArgument("a cycle source needs a clip, its skeleton and its analysis");
  }
  const Clip& clip = *source.clip;
  const ClipAnalysis& analysis = *source.analysis;
  const std::string label = "clip '" + clip.name + "'";
  if (source.cycle < 0 || source.cycle >= static_cast<int>(analysis.cycles.size())) {
    return Status::InvalidArgument(label + " has no gait cycle " + std::to_string(source.cycle) +
                                   " (it has " + std::to_string(analysis.cycles.size()) + ")");
  }
  if (!source.feet.found()) {
    return Status::InvalidArgument(label + ": its skeleton's feet are not known (" +
                                   source.feet.note + ")");
  }
  if (clip.joint_count != source.skeleton->joint_count() ||
      analysis.frame_count != clip.frame_count()) {
    return Status::InvalidArgument(label + ": the analysis or skeleton does not match the clip");
  }
  PreparedCycle p;
  p.clip = source.clip;
  p.source_clip = source.clip;
  // Root motion is taken from the carrier: a static joint 0 above it would otherwise be
  // treated as the body's position, metres away from it.
  p.carrier = FindMotionCarrier(*source.skeleton, clip, source.feet.pelvis);
  if (p.carrier > 0) {
    p.lifted = std::make_shared<const Clip>(LiftCarrier(*source.skeleton, clip, p.carrier));
    p.clip = p.lifted.get();
  }
  p.skeleton = source.skeleton;
  p.feet = source.feet;
  p.cycle = analysis.cycles[source.cycle];
  if (p.cycle.first < 0 || p.cycle.last >= clip.frame_count() || p.cycle.last <= p.cycle.first) {
    return Status::InvalidArgument(label + ": gait cycle " + std::to_string(source.cycle) +
                                   " lies outside the clip");
  }
  auto timeline = PhaseTimeline::FromContacts(analysis.contacts);
  if (!timeline.ok()) return Status::InvalidArgument(label + ": " + timeline.status().message());
  p.timeline = std::move(timeline).value();
  auto start = CyclePhaseStart(p.timeline, p.cycle);
  if (!start.ok()) return Status::InvalidArgument(label + ": " + start.status().message());
  p.phase_start = *start;
  p.duration = (p.cycle.last - p.cycle.first) / clip.fps;

  const int joints = clip.joint_count;
  std::vector<JointTransform> world(joints);
  glm::dvec3 pelvis[2];
  double heading[2];
  for (int k = 0; k < 2; ++k) {
    MOTIONKB_RETURN_IF_ERROR(
        ComputeWorldPose(*source.skeleton, *p.clip, k == 0 ? p.cycle.first : p.cycle.last, world));
    pelvis[k] = glm::dvec3(world[source.feet.pelvis].position);
    pelvis[k].y = 0.0;
    heading[k] =
        Facing(world[source.feet.left.hip].position, world[source.feet.right.hip].position);
  }
  p.frame_position = pelvis[0];
  p.frame_heading = heading[0];
  p.twist_turn = WrapAngle(heading[1] - heading[0]);
  const glm::dvec3 d = Yaw(-heading[0]) * (pelvis[1] - pelvis[0]);
  const glm::dvec2 v = TwistFromDisplacement(d.x, d.z, p.twist_turn);
  p.twist_x = v.x;
  p.twist_z = v.y;
  p.stride = std::hypot(d.x, d.z);
  const bool run = p.cycle.gait == GaitClass::kRun;
  p.duty_left = Duty(p, analysis, Side::kLeft, 0.0, run ? 0.35 : 0.6);
  p.duty_right = Duty(p, analysis, Side::kRight, 0.5, run ? 0.35 : 0.6);

  // Loop closure: the relative pose at the cycle's end should be the one at its start.
  glm::vec3 root0, root1;
  std::vector<glm::quat> rot0(joints), rot1(joints);
  std::vector<glm::vec3> tr0(joints), tr1(joints);
  RelativeAtFrame(p, p.cycle.first, heading[0], pelvis[0], &root0, rot0, tr0);
  RelativeAtFrame(p, p.cycle.last, heading[0] + p.twist_turn, pelvis[1], &root1, rot1, tr1);
  p.loop_rotations.resize(joints);
  p.loop_translations.resize(joints);
  for (int j = 0; j < joints; ++j) {
    p.loop_rotations[j] = glm::normalize(rot0[j] * glm::inverse(Aligned(rot1[j], rot0[j])));
    p.loop_rotations[j] = Aligned(p.loop_rotations[j], glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    p.loop_translations[j] = j == 0 ? root0 - root1 : tr0[j] - tr1[j];
  }
  return p;
}

namespace {

// The index of the largest weight (the first on ties).
size_t Heaviest(std::span<const float> weights) {
  size_t heavy = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] > weights[heavy]) heavy = i;
  }
  return heavy;
}

// The blended cycle: the sources' cycle facts weighted (normalised weights), with the options'
// retiming, travel scale and extra turn; the output's frame rate and frame counts.
struct MixedCycle {
  std::vector<float> weights;  // normalised
  double period = 0.0;         // s per cycle, after time_scale (snapped in one-cycle mode)
  double twist_x = 0.0, twist_z = 0.0, turn = 0.0;  // per cycle, after travel_scale, extra_turn
  double duty_left = 0.0, duty_right = 0.0;
  double fps = 0.0;
  int moving = 0;  // frames of motion
  int frames = 0;  // moving plus the hold
};

MixedCycle MixCycles(std::span<const PreparedCycle> sources, std::span<const float> weights,
                     const BlendOptions& options, const PreparedCycle& main) {
  MixedCycle mix;
  double sum = 0.0;
  for (float weight : weights) sum += weight;
  mix.weights.assign(weights.begin(), weights.end());
  for (float& x : mix.weights) x = static_cast<float>(x / sum);
  const std::vector<float>& w = mix.weights;
  for (size_t i = 0; i < sources.size(); ++i) {
    mix.period += w[i] * sources[i].duration;
    mix.twist_x += w[i] * sources[i].twist_x;
    mix.twist_z += w[i] * sources[i].twist_z;
    mix.turn += w[i] * sources[i].twist_turn;
    mix.duty_left += w[i] * sources[i].duty_left;
    mix.duty_right += w[i] * sources[i].duty_right;
  }
  mix.period *= options.time_scale;
  mix.twist_x *= options.travel_scale;
  mix.twist_z *= options.travel_scale;
  mix.turn += options.extra_turn;
  mix.fps = options.fps > 0.0 ? options.fps : main.clip->fps;
  if (options.duration == 0.0) {
    const int steps = std::max(1, static_cast<int>(std::lround(mix.period * mix.fps)));
    mix.period = steps / mix.fps;
    mix.moving = steps + 1;
  } else {
    mix.moving = std::max(2, static_cast<int>(std::lround(options.duration * mix.fps)) + 1);
  }
  mix.frames = mix.moving + static_cast<int>(std::lround(options.hold_seconds * mix.fps));
  return mix;
}

// The moving frames: each source sampled at the same cycle phase relative to its character
// frame, the poses blended, then placed on the blended character frame's integrated path.
// phases[m] gets each frame's cycle phase.
Status BlendMovingFrames(std::span<const PreparedCycle> sources, const MixedCycle& mix,
                         const BlendOptions& options, Clip* out, std::vector<double>& phases) {
  const int joints = out->joint_count;
  const bool translations = out->has_translations();
  std::vector<SourcePose> scratch(sources.size());
  std::vector<PoseView> views(sources.size());
  for (SourcePose& s : scratch) {
    s.rotations.resize(joints);
    s.translations.resize(joints);
  }
  glm::vec3 root(0.0f);
  std::vector<glm::quat> rel_rot(joints);
  std::vector<glm::vec3> rel_tr(joints);
  for (int m = 0; m < mix.moving; ++m) {
    const double elapsed = m / mix.fps / mix.period;  // cycles since frame 0
    const double phase = options.start_phase + elapsed;
    const double u = phase - std::floor(phase);
    for (size_t i = 0; i < sources.size(); ++i) {
      MOTIONKB_RETURN_IF_ERROR(SampleRelative(sources[i], u, &scratch[i]));
      views[i] = PoseView{scratch[i].root, scratch[i].rotations, scratch[i].translations};
    }
    MOTIONKB_RETURN_IF_ERROR(BlendPoses(views, mix.weights, {}, PoseSpan{&root, rel_rot, rel_tr}));
    const double heading = mix.turn * elapsed;
    const glm::dvec2 d = TwistDisplacement(mix.twist_x, mix.twist_z, mix.turn, elapsed);
    const glm::dquat yaw = Yaw(heading);
    out->root_positions[m] = glm::vec3(glm::dvec3(d.x, 0.0, d.y) + yaw * glm::dvec3(root));
    glm::quat* rot = out->rotations.data() + static_cast<size_t>(m) * joints;
    std::copy(rel_rot.begin(), rel_rot.end(), rot);
    rot[0] = glm::normalize(glm::quat(yaw) * rel_rot[0]);
    if (translations) {
      glm::vec3* tr = out->translations.data() + static_cast<size_t>(m) * joints;
      std::copy(rel_tr.begin(), rel_tr.end(), tr);
      tr[0] = glm::vec3(0.0f);
    }
    phases[m] = phase;
  }
  return Status::Ok();
}

// The hold: frames from `moving` on repeat the last moving frame (and its phase).
void HoldLastFrame(int moving, Clip* out, std::vector<double>& phases) {
  const int joints = out->joint_count;
  const bool translations = out->has_translations();
  for (int m = moving; m < out->frame_count(); ++m) {
    out->root_positions[m] = out->root_positions[moving - 1];
    std::copy_n(out->rotations.begin() + static_cast<std::ptrdiff_t>(moving - 1) * joints, joints,
                out->rotations.begin() + static_cast<std::ptrdiff_t>(m) * joints);
    if (translations) {
      std::copy_n(out->translations.begin() + static_cast<std::ptrdiff_t>(moving - 1) * joints,
                  joints, out->translations.begin() + static_cast<std::ptrdiff_t>(m) * joints);
    }
    phases[m] = phases[moving - 1];
  }
}

// A static root sits where the output starts, at the origin facing +Z, whatever place and
// way the source was recorded in: its turn about the vertical and its floor position are
// taken off, its height and any tilt (a Z-up rig's) kept. The carrier is lowered below it.
Status PlaceStaticRoot(const PreparedCycle& main, Clip* out) {
  const Clip& reference = *main.source_clip;
  const glm::quat root = reference.rotations[0];
  const glm::quat twist = glm::normalize(glm::quat(root.w, 0.0f, root.y, 0.0f));
  JointTransform placement;
  placement.rotation = glm::conjugate(twist);
  const glm::vec3 turned = placement.rotation * reference.root_positions[0];
  placement.position = glm::vec3(-turned.x, 0.0f, -turned.z);
  return LowerCarrier(*main.skeleton, reference, main.carrier, out, placement);
}

// No sign flips between consecutive frames: each rotation takes the hemisphere of the one
// before it.
void RemoveSignFlips(Clip* out) {
  const int joints = out->joint_count;
  for (int m = 1; m < out->frame_count(); ++m) {
    for (int j = 0; j < joints; ++j) {
      glm::quat& q = out->rotations[static_cast<size_t>(m) * joints + j];
      q = Aligned(q, out->rotations[static_cast<size_t>(m - 1) * joints + j]);
    }
  }
}

}  // namespace

Status BlendCyclesJob::Validate() const {
  if (output == nullptr) return Status::InvalidArgument("a blend needs an output clip");
  if (sources.empty()) return Status::InvalidArgument("a blend needs at least one source cycle");
  if (weights.size() != sources.size()) {
    return Status::InvalidArgument("a blend of " + std::to_string(sources.size()) +
                                   " sources got " + std::to_string(weights.size()) + " weights");
  }
  double sum = 0.0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0.0f) {
      return Status::InvalidArgument("weight " + std::to_string(i) + " is negative or not finite");
    }
    sum += weights[i];
  }
  if (!(sum > 0.0)) return Status::InvalidArgument("the blend weights sum to 0");
  if (!(options.time_scale > 0.0) || !(options.travel_scale > 0.0) ||
      !std::isfinite(options.time_scale) || !std::isfinite(options.travel_scale) ||
      !std::isfinite(options.extra_turn) || !std::isfinite(options.start_phase)) {
    return Status::InvalidArgument("time_scale and travel_scale must be positive and finite");
  }
  if (!(options.duration >= 0.0) || !std::isfinite(options.duration) || !(options.fps >= 0.0) ||
      !(options.hold_seconds >= 0.0)) {
    return Status::InvalidArgument("duration, fps and hold_seconds must be >= 0");
  }
  const PreparedCycle& main = sources[Heaviest(weights)];
  if (main.clip == nullptr || main.skeleton == nullptr) {
    return Status::InvalidArgument("a source cycle is not prepared (PrepareCycle)");
  }
  const Skeleton& skeleton = *main.skeleton;
  for (const PreparedCycle& s : sources) {
    if (s.clip == nullptr || s.skeleton == nullptr) {
      return Status::InvalidArgument("a source cycle is not prepared (PrepareCycle)");
    }
    if (!s.skeleton->SameJoints(skeleton)) {
      return Status::InvalidArgument("clip '" + s.clip->name +
                                     "' animates a skeleton with other joints than clip '" +
                                     main.clip->name + "'; blended sources share one skeleton");
    }
    if (s.loop_rotations.size() != static_cast<size_t>(skeleton.joint_count())) {
      return Status::InvalidArgument("clip '" + s.clip->name +
                                     "' is not prepared (PrepareCycle) for its skeleton");
    }
    if (s.cycle.gait != main.cycle.gait) {
      return Status::InvalidArgument(
          "clip '" + s.clip->name + "' cycle " + std::to_string(s.cycle.first) + "-" +
          std::to_string(s.cycle.last) + " is a " + GaitClassName(s.cycle.gait) + ", not a " +
          GaitClassName(main.cycle.gait) + "; phase alignment blends one gait class");
    }
  }
  return Status::Ok();
}

Status BlendCyclesJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  const PreparedCycle& main = sources[Heaviest(weights)];
  const Skeleton& skeleton = *main.skeleton;
  const int joints = skeleton.joint_count();
  bool translations = false;
  for (const PreparedCycle& s : sources) translations = translations || s.clip->has_translations();
  const MixedCycle mix = MixCycles(sources, weights, options, main);
  const int n = mix.frames;

  Clip out;
  out.fps = mix.fps;
  out.joint_count = joints;
  out.skeleton_id = skeleton.id;
  out.root_positions.resize(n);
  out.rotations.resize(static_cast<size_t>(n) * joints);
  if (translations) out.translations.resize(static_cast<size_t>(n) * joints);
  std::vector<double> phases(n);
  MOTIONKB_RETURN_IF_ERROR(BlendMovingFrames(sources, mix, options, &out, phases));
  HoldLastFrame(mix.moving, &out, phases);
  if (options.plant_feet) {
    const std::vector<PlantContact> contacts =
        BlendedContacts(phases, mix.duty_left, mix.duty_right);
    MOTIONKB_RETURN_IF_ERROR(PlantFeet(skeleton, main.feet, contacts, PlantOptions{}, &out));
  }
  if (main.carrier > 0) MOTIONKB_RETURN_IF_ERROR(PlaceStaticRoot(main, &out));
  RemoveSignFlips(&out);
  if (info != nullptr) {
    info->cycle_duration = mix.period;
    const glm::dvec2 chord = TwistDisplacement(mix.twist_x, mix.twist_z, mix.turn, 1.0);
    info->stride = std::hypot(chord.x, chord.y);
    info->turn = mix.turn;
    info->speed = info->stride / mix.period;
    info->end_phase = phases[mix.moving - 1];
    info->moving_frames = mix.moving;
  }
  *output = std::move(out);
  return Status::Ok();
}

Result<Clip> BlendCycles(std::span<const PreparedCycle> sources, std::span<const float> weights,
                         const BlendOptions& options, BlendInfo* info) {
  Clip out;
  MOTIONKB_RETURN_IF_ERROR((BlendCyclesJob{sources, weights, options, &out, info}.Run()));
  return out;
}

float MinConsecutiveDot(const Clip& clip) {
  float lowest = 1.0f;
  const int joints = clip.joint_count;
  for (int f = 1; f < clip.frame_count(); ++f) {
    for (int j = 0; j < joints; ++j) {
      lowest = std::min(lowest, glm::dot(clip.rotations[static_cast<size_t>(f) * joints + j],
                                         clip.rotations[static_cast<size_t>(f - 1) * joints + j]));
    }
  }
  return lowest;
}

}  // namespace motionkb
