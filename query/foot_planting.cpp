#include "query/foot_planting.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <string>

#include "motion/forward_kinematics.h"

namespace motionkb {
namespace {

glm::quat Aligned(const glm::quat& q, const glm::quat& reference) {
  return glm::dot(q, reference) < 0.0f ? -q : q;
}

glm::vec2 Floor(const glm::vec3& p) { return {p.x, p.z}; }

std::string ContactLabel(const PlantContact& c, size_t index) {
  return std::string("contact ") + std::to_string(index) + " (" +
         (c.foot == Side::kLeft ? "left" : "right") + " foot, frames " + std::to_string(c.first) +
         ".." + std::to_string(c.last) + ")";
}

double Angle(const glm::dvec3& u, const glm::dvec3& v) {
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}

// A leg (hip a, knee b, ankle c) as posed in one frame, in double precision (a float acos near
// 1 is off by 3e-4 rad: 0.3 mm at the ankle).
struct LegPose {
  glm::dvec3 a, b, c;
  double lab = 0.0, lcb = 0.0;  // thigh and shin lengths
  double knee = 0.0;            // the angle at the knee between thigh and shin (pi: straight)
  bool valid = false;           // false: a bone or the hip-to-ankle distance is degenerate
};

LegPose PoseOfLeg(const LegJoints& leg, int knee, std::span<const JointTransform> world) {
  LegPose p;
  p.a = glm::dvec3(world[leg.hip].position);
  p.b = glm::dvec3(world[knee].position);
  p.c = glm::dvec3(world[leg.foot].position);
  p.lab = glm::length(p.b - p.a);
  p.lcb = glm::length(p.c - p.b);
  p.valid = p.lab >= 1e-5 && p.lcb >= 1e-5 && glm::length(p.c - p.a) >= 1e-5;
  if (p.valid) p.knee = Angle(p.a - p.b, p.c - p.b);
  return p;
}

// The change of the knee's angle that puts the ankle at `target`'s distance from the hip,
// clamped to the leg's reach.
double KneeChangeFor(const LegPose& p, const glm::dvec3& target) {
  const double lat =
      std::clamp(glm::length(target - p.a), std::abs(p.lab - p.lcb) + 1e-5, p.lab + p.lcb - 1e-5);
  const double knee = std::acos(
      std::clamp((lat * lat - p.lab * p.lab - p.lcb * p.lcb) / (-2.0 * p.lab * p.lcb), -1.0, 1.0));
  return knee - p.knee;
}

// Two-bone IK (hip, knee, ankle): turns the knee's angle by `knee_change` (KneeChangeFor the
// target, or less where its pace is limited), the thigh turning with it in the leg's plane so
// that the hip-to-ankle distance is the one that angle gives; then swings the leg about the
// hip so that the ankle lies on the line from the hip to `target` (on the target when the knee
// change is KneeChangeFor's and the target is within reach). Changes the hip and knee local
// rotations and keeps the ankle's world rotation. `bend_axis` is the leg plane's normal when
// the leg is straight.
void SolveLeg(Clip& clip, int frame, const LegJoints& leg, int knee, const Skeleton& skeleton,
              std::span<const JointTransform> world, const LegPose& p, const glm::dvec3& target,
              double knee_change, const glm::dvec3& bend_axis) {
  const int joints = clip.joint_count;
  glm::quat* rot = clip.rotations.data() + static_cast<size_t>(frame) * joints;
  const int hip = leg.hip, ankle = leg.foot;
  const glm::dquat parent(world[skeleton.joints[hip].parent].rotation);
  const glm::dvec3 knee_offset(clip.LocalTranslation(skeleton, frame, knee));
  const glm::dvec3 ankle_offset(clip.LocalTranslation(skeleton, frame, ankle));
  const glm::dquat a_gr(world[hip].rotation), b_gr(world[knee].rotation);
  // The distance the new knee angle gives, and the angle at the hip between thigh and the line
  // to the ankle before and after.
  const double ba_bc_1 = std::clamp(p.knee + knee_change, 0.0, std::numbers::pi);
  const double lat = std::max(
      1e-5, std::sqrt(p.lab * p.lab + p.lcb * p.lcb - 2.0 * p.lab * p.lcb * std::cos(ba_bc_1)));
  const double ac_ab_0 = Angle(p.c - p.a, p.b - p.a);
  const double ac_ab_1 = std::acos(
      std::clamp((p.lcb * p.lcb - p.lab * p.lab - lat * lat) / (-2.0 * p.lab * lat), -1.0, 1.0));
  glm::dvec3 normal = glm::cross(p.c - p.a, p.b - p.a);
  normal = glm::length(normal) > 1e-9 ? glm::normalize(normal) : bend_axis;
  glm::dquat hip_local = glm::normalize(
      glm::dquat(rot[hip]) * glm::angleAxis(ac_ab_1 - ac_ab_0, glm::inverse(a_gr) * normal));
  const glm::dquat knee_local = glm::normalize(
      glm::dquat(rot[knee]) * glm::angleAxis(ba_bc_1 - p.knee, glm::inverse(b_gr) * normal));
  // Swing: the shortest rotation about the hip from the ankle's new direction to the target's.
  const glm::dquat hip_world = parent * hip_local;
  const glm::dvec3 from = hip_world * (knee_offset + knee_local * ankle_offset);
  const glm::dvec3 to = target - p.a;
  const glm::dvec3 axis = glm::cross(from, to);
  if (glm::length(to) > 1e-5 && glm::length(axis) > 1e-12) {
    const glm::dquat swing = glm::angleAxis(Angle(from, to), glm::normalize(axis));
    hip_local = glm::normalize(glm::inverse(parent) * swing * hip_world);
  }
  rot[hip] = Aligned(glm::quat(hip_local), rot[hip]);
  rot[knee] = Aligned(glm::quat(knee_local), rot[knee]);
  const glm::dquat knee_world = parent * hip_local * knee_local;
  rot[ankle] = Aligned(
      glm::quat(glm::normalize(glm::inverse(knee_world) * glm::dquat(world[ankle].rotation))),
      rot[ankle]);
}

// The contacts checked against the clip (PlantFeet's contract); `needed` marks the frames the
// contacts and their ramps touch, and one more frame on each side.
Status CheckContacts(const Clip& clip, std::span<const PlantContact> contacts, int ramp,
                     std::vector<char>& needed) {
  const int n = clip.frame_count();
  needed.assign(n, 0);
  for (size_t i = 0; i < contacts.size(); ++i) {
    const PlantContact& c = contacts[i];
    if (c.first < 0 || c.last >= n || c.last < c.first) {
      return Status::InvalidArgument(ContactLabel(c, i) + " is outside clip '" + clip.name + "' (" +
                                     std::to_string(n) + " frames)");
    }
    const size_t frames = static_cast<size_t>(c.last) - static_cast<size_t>(c.first) + 1;
    if (c.toe_from != -1 && c.toe_from < c.first) {
      return Status::InvalidArgument(ContactLabel(c, i) + ": toe_from " +
                                     std::to_string(c.toe_from) + " is before its first frame");
    }
    if (!c.targets.empty() && c.targets.size() != frames) {
      return Status::InvalidArgument(ContactLabel(c, i) + " has " +
                                     std::to_string(c.targets.size()) +
                                     " targets, not one per frame");
    }
    if (!c.weights.empty()) {
      double sum = 0.0;
      bool negative = false;
      for (float w : c.weights) {
        sum += w;
        negative = negative || !(w >= 0.0f) || !std::isfinite(w);
      }
      if (c.weights.size() != frames || negative || !(sum > 0.0)) {
        return Status::InvalidArgument(ContactLabel(c, i) +
                                       ": weights must be one per frame, >= 0, not all 0");
      }
    }
    // (And one frame more each side: where the knee's pace is measured from.)
    for (int f = std::max(0, c.first - ramp - 1); f <= std::min(n - 1, c.last + ramp + 1); ++f) {
      needed[f] = 1;
    }
  }
  return Status::Ok();
}

// World transforms of the clip's `needed` frames ([frame * joints + joint]; others unset).
std::vector<JointTransform> WorldOfFrames(const Skeleton& skeleton, const Clip& clip,
                                          const std::vector<char>& needed) {
  const int n = clip.frame_count(), joints = clip.joint_count;
  std::vector<int> parents(joints);
  for (int j = 0; j < joints; ++j) parents[j] = skeleton.joints[j].parent;
  std::vector<JointTransform> world(static_cast<size_t>(n) * joints);
  std::vector<glm::vec3> local(joints);
  for (int f = 0; f < n; ++f) {
    if (!needed[f]) continue;
    for (int j = 0; j < joints; ++j) {
      local[j] = j == 0 ? clip.root_positions[f] : clip.LocalTranslation(skeleton, f, j);
    }
    LocalToWorld(
        parents,
        std::span<const glm::quat>(clip.rotations.data() + static_cast<size_t>(f) * joints, joints),
        local, std::span<JointTransform>(world.data() + static_cast<size_t>(f) * joints, joints));
  }
  return world;
}

// Per frame, how far the ankle is to move in the floor plane (`offset`) and how much of the
// correction applies (`strength`: 1 in a contact, fading over the ramps, 0 elsewhere), for the
// contacts of `side`. False when `side` has none.
bool ContactOffsets(const Skeleton& skeleton, const LegJoints& leg, Side side,
                    std::span<const JointTransform> world, std::span<const PlantContact> contacts,
                    const PlantOptions& options, std::vector<glm::vec2>& offset,
                    std::vector<float>& strength) {
  const int n = static_cast<int>(offset.size()), joints = skeleton.joint_count();
  auto at = [&](int f, int joint) -> const JointTransform& {
    return world[static_cast<size_t>(f) * joints + joint];
  };
  std::fill(offset.begin(), offset.end(), glm::vec2(0.0f));
  std::fill(strength.begin(), strength.end(), 0.0f);
  bool any = false;
  for (const PlantContact& c : contacts) {
    if (c.foot != side) continue;
    any = true;
    // Which point is planted: the ankle before s, the toe from s on.
    int s = c.last + 1;
    if (leg.toe >= 0) {
      s = c.toe_from >= 0
              ? std::min(c.toe_from, c.last + 1)
              : ContactHeelLift(skeleton, leg, world, c.first, c.last, options.heel_lift);
    }
    auto planted = [&](int f) { return Floor(at(f, f < s ? leg.foot : leg.toe).position); };
    if (c.targets.empty()) {
      // Held still: the ankle at A until s, then the toe at A + (toe - ankle at s), with A the
      // weighted mean of where it would have to be for no correction at each frame.
      const glm::vec2 roll = s <= c.last
                                 ? Floor(at(s, leg.toe).position) - Floor(at(s, leg.foot).position)
                                 : glm::vec2(0.0f);
      glm::dvec2 sum(0.0);
      double total = 0.0;
      for (int f = c.first; f <= c.last; ++f) {
        const double w = c.weights.empty() ? 1.0 : c.weights[f - c.first];
        sum += w * glm::dvec2(planted(f) - (f < s ? glm::vec2(0.0f) : roll));
        total += w;
      }
      const glm::vec2 anchor(sum / total);
      for (int f = c.first; f <= c.last; ++f) {
        offset[f] = anchor + (f < s ? glm::vec2(0.0f) : roll) - planted(f);
        strength[f] = 1.0f;
      }
    } else {
      for (int f = c.first; f <= c.last; ++f) {
        offset[f] = c.targets[f - c.first] - planted(f);
        strength[f] = 1.0f;
      }
    }
  }
  if (!any) return false;
  const int ramp = options.ramp_frames;
  for (const PlantContact& c : contacts) {
    if (c.foot != side) continue;
    for (int r = 1; r <= ramp; ++r) {
      const float k = 1.0f - static_cast<float>(r) / static_cast<float>(ramp + 1);
      for (const auto& [f, edge] :
           {std::pair{c.first - r, c.first}, std::pair{c.last + r, c.last}}) {
        if (f < 0 || f >= n || strength[f] >= k) continue;
        offset[f] = offset[edge] * k;
        strength[f] = k;
      }
    }
  }
  return true;
}

// Limits how fast the corrected knee angle (`knee` + `change`, frame by frame) moves: from one
// frame to the next by no more than the source knee's own step plus `margin`. Frames not
// `corrected` keep their angle (change 0), so each run of corrected frames starts and ends
// from the source's. A forward pass, then a backward one, so that a limited jump is spread on
// both sides of where it was asked rather than lagging behind it.
void LimitKneePace(const std::vector<double>& knee, const std::vector<char>& corrected,
                   double margin, std::vector<double>& change) {
  const int n = static_cast<int>(change.size());
  auto limit = [&](int f) { return std::abs(knee[f] - knee[f - 1]) + margin; };
  for (int f = 1; f < n; ++f) {
    if (!corrected[f]) continue;
    const double previous = knee[f - 1] + (corrected[f - 1] ? change[f - 1] : 0.0);
    change[f] = std::clamp(knee[f] + change[f], previous - limit(f), previous + limit(f)) - knee[f];
  }
  for (int f = n - 2; f >= 0; --f) {
    if (!corrected[f]) continue;
    const double next = knee[f + 1] + (corrected[f + 1] ? change[f + 1] : 0.0);
    change[f] = std::clamp(knee[f] + change[f], next - limit(f + 1), next + limit(f + 1)) - knee[f];
  }
}

// Plants one leg: the frames' targets (the ankle moved by `offset` x `strength`), the knee's
// correction towards each, its pace limited (PlantOptions::max_knee_step), then the IK.
void PlantLeg(const Skeleton& skeleton, const SkeletonFeet& feet, const LegJoints& leg, int knee,
              std::span<const JointTransform> world, const std::vector<char>& needed,
              const std::vector<glm::vec2>& offset, const std::vector<float>& strength,
              const PlantOptions& options, Clip& clip) {
  const int n = clip.frame_count(), joints = clip.joint_count;
  std::vector<LegPose> poses(n);
  std::vector<double> knees(n, 0.0);
  std::vector<glm::dvec3> targets(n);
  std::vector<double> change(n, 0.0);
  std::vector<char> corrected(n, 0);
  for (int f = 0; f < n; ++f) {
    if (!needed[f]) continue;
    const std::span<const JointTransform> pose(world.data() + static_cast<size_t>(f) * joints,
                                               joints);
    poses[f] = PoseOfLeg(leg, knee, pose);
    knees[f] = poses[f].knee;
    if (strength[f] <= 0.0f || glm::length(offset[f]) < 1e-5f || !poses[f].valid) continue;
    targets[f] = poses[f].c + glm::dvec3(offset[f].x, 0.0, offset[f].y);
    change[f] = KneeChangeFor(poses[f], targets[f]);
    corrected[f] = 1;
  }
  if (options.max_knee_step > 0.0f) {
    LimitKneePace(knees, corrected, options.max_knee_step, change);
  }
  for (int f = 0; f < n; ++f) {
    if (!corrected[f]) continue;
    const std::span<const JointTransform> pose(world.data() + static_cast<size_t>(f) * joints,
                                               joints);
    glm::vec3 right(0.0f);
    if (feet.left.hip >= 0 && feet.right.hip >= 0) {
      right = pose[feet.right.hip].position - pose[feet.left.hip].position;
      right.y = 0.0f;
    }
    right = glm::length(right) > 1e-6f ? glm::normalize(right) : glm::vec3(-1.0f, 0.0f, 0.0f);
    SolveLeg(clip, f, leg, knee, skeleton, pose, poses[f], targets[f], change[f],
             glm::dvec3(right));
  }
}

}  // namespace

int HeelLiftFrame(std::span<const float> ankle_heights, int first, int last, float lift) {
  if (first < 0 || last >= static_cast<int>(ankle_heights.size()) || last < first) return last + 1;
  int lowest = first;
  for (int f = first + 1; f <= last; ++f) {
    if (ankle_heights[f] < ankle_heights[lowest]) lowest = f;
  }
  for (int f = lowest + 1; f <= last; ++f) {
    if (ankle_heights[f] > ankle_heights[lowest] + lift) return f;
  }
  return last + 1;
}

int ContactHeelLift(const Skeleton& skeleton, const LegJoints& leg,
                    std::span<const JointTransform> world, int first, int last, float heel_lift) {
  if (leg.toe < 0 || leg.foot < 0 || leg.hip < 0 || last < first) return last + 1;
  const size_t joints = skeleton.joints.size();
  auto at = [&](int f, int joint) { return world[f * joints + joint].position; };
  const int knee = skeleton.joints[leg.foot].parent;
  const float length = glm::distance(at(first, leg.hip), at(first, knee)) +
                       glm::distance(at(first, knee), at(first, leg.foot));
  std::vector<float> heights(last - first + 1);
  for (int f = first; f <= last; ++f) heights[f - first] = at(f, leg.foot).y;
  return first + HeelLiftFrame(heights, 0, last - first, heel_lift * length);
}

Status PlantFeet(const Skeleton& skeleton, const SkeletonFeet& feet,
                 std::span<const PlantContact> contacts, const PlantOptions& options, Clip* clip) {
  if (!feet.found()) {
    return Status::InvalidArgument("skeleton '" + skeleton.name + "' has no feet: " + feet.note);
  }
  const int n = clip->frame_count(), joints = clip->joint_count;
  if (joints != skeleton.joint_count() ||
      clip->rotations.size() != static_cast<size_t>(n) * joints ||
      (clip->has_translations() && clip->translations.size() != clip->rotations.size())) {
    return Status::InvalidArgument("clip '" + clip->name + "' does not fit skeleton '" +
                                   skeleton.name + "'");
  }
  if (options.ramp_frames < 0 || !(options.heel_lift >= 0.0f) || !(options.max_knee_step >= 0.0f)) {
    return Status::InvalidArgument("ramp_frames, heel_lift and max_knee_step must be >= 0");
  }
  std::vector<char> needed;
  MOTIONKB_RETURN_IF_ERROR(CheckContacts(*clip, contacts, options.ramp_frames, needed));
  if (contacts.empty()) return Status::Ok();
  const std::vector<JointTransform> world = WorldOfFrames(skeleton, *clip, needed);
  std::vector<glm::vec2> offset(n);
  std::vector<float> strength(n);
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const LegJoints& leg = side == Side::kLeft ? feet.left : feet.right;
    if (leg.hip < 0 || leg.foot < 0) continue;
    const int knee = skeleton.joints[leg.foot].parent;
    if (knee <= 0 || skeleton.joints[knee].parent != leg.hip) continue;
    if (!ContactOffsets(skeleton, leg, side, world, contacts, options, offset, strength)) continue;
    PlantLeg(skeleton, feet, leg, knee, world, needed, offset, strength, options, *clip);
  }
  return Status::Ok();
}

}  // namespace motionkb
