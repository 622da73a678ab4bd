#include "query/foot_planting.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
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

// Two-bone IK (hip, knee, ankle): moves the ankle to `target` by changing the hip and knee
// local rotations, keeping the ankle's world rotation. First the knee bends so that the hip to
// ankle distance is the target's (clamped to the leg's reach), the thigh turning with it in the
// leg's plane; then the leg swings about the hip onto the target. Exact in one pass, in double
// precision (a float acos near 1 is off by 3e-4 rad: 0.3 mm at the ankle). `bend_axis` is the
// plane's normal when the leg is straight.
void SolveLeg(Clip& clip, int frame, const LegJoints& leg, int knee, const Skeleton& skeleton,
              std::span<const JointTransform> world, const glm::dvec3& target,
              const glm::dvec3& bend_axis) {
  const int joints = clip.joint_count;
  glm::quat* rot = clip.rotations.data() + static_cast<size_t>(frame) * joints;
  const int hip = leg.hip, ankle = leg.foot;
  const glm::dquat parent(world[skeleton.joints[hip].parent].rotation);
  const glm::dvec3 knee_offset(clip.LocalTranslation(skeleton, frame, knee));
  const glm::dvec3 ankle_offset(clip.LocalTranslation(skeleton, frame, ankle));
  auto angle = [](const glm::dvec3& u, const glm::dvec3& v) {
    return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
  };
  const glm::dvec3 a(world[hip].position), b(world[knee].position), c(world[ankle].position);
  const glm::dquat a_gr(world[hip].rotation), b_gr(world[knee].rotation);
  const double lab = glm::length(b - a), lcb = glm::length(c - b);
  if (lab < 1e-5 || lcb < 1e-5 || glm::length(c - a) < 1e-5) return;
  const double lat =
      std::clamp(glm::length(target - a), std::abs(lab - lcb) + 1e-5, lab + lcb - 1e-5);
  // Bend, about the leg plane's normal: the knee to the angle the distance needs, the thigh by
  // the change of the angle at the hip.
  const double ac_ab_0 = angle(c - a, b - a);
  const double ba_bc_0 = angle(a - b, c - b);
  const double ac_ab_1 =
      std::acos(std::clamp((lcb * lcb - lab * lab - lat * lat) / (-2.0 * lab * lat), -1.0, 1.0));
  const double ba_bc_1 =
      std::acos(std::clamp((lat * lat - lab * lab - lcb * lcb) / (-2.0 * lab * lcb), -1.0, 1.0));
  glm::dvec3 normal = glm::cross(c - a, b - a);
  normal = glm::length(normal) > 1e-9 ? glm::normalize(normal) : bend_axis;
  glm::dquat hip_local = glm::normalize(
      glm::dquat(rot[hip]) * glm::angleAxis(ac_ab_1 - ac_ab_0, glm::inverse(a_gr) * normal));
  const glm::dquat knee_local = glm::normalize(
      glm::dquat(rot[knee]) * glm::angleAxis(ba_bc_1 - ba_bc_0, glm::inverse(b_gr) * normal));
  // Swing: the shortest rotation about the hip from the ankle's new direction to the target's.
  const glm::dquat hip_world = parent * hip_local;
  const glm::dvec3 from = hip_world * (knee_offset + knee_local * ankle_offset);
  const glm::dvec3 to = target - a;
  const glm::dvec3 axis = glm::cross(from, to);
  if (glm::length(to) > 1e-5 && glm::length(axis) > 1e-12) {
    const glm::dquat swing = glm::angleAxis(angle(from, to), glm::normalize(axis));
    hip_local = glm::normalize(glm::inverse(parent) * swing * hip_world);
  }
  rot[hip] = Aligned(glm::quat(hip_local), rot[hip]);
  rot[knee] = Aligned(glm::quat(knee_local), rot[knee]);
  const glm::dquat knee_world = parent * hip_local * knee_local;
  rot[ankle] = Aligned(
      glm::quat(glm::normalize(glm::inverse(knee_world) * glm::dquat(world[ankle].rotation))),
      rot[ankle]);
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
  if (options.ramp_frames < 0 || !(options.heel_lift >= 0.0f)) {
    return Status::InvalidArgument("ramp_frames and heel_lift must be >= 0");
  }
  const int ramp = options.ramp_frames;
  std::vector<char> needed(n, 0);
  for (size_t i = 0; i < contacts.size(); ++i) {
    const PlantContact& c = contacts[i];
    if (c.first < 0 || c.last >= n || c.last < c.first) {
      return Status::InvalidArgument(ContactLabel(c, i) + " is outside clip '" + clip->name +
                                     "' (" + std::to_string(n) + " frames)");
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
    for (int f = std::max(0, c.first - ramp); f <= std::min(n - 1, c.last + ramp); ++f) {
      needed[f] = 1;
    }
  }
  if (contacts.empty()) return Status::Ok();

  // World transforms of the frames the contacts and their ramps touch.
  std::vector<int> parents(joints);
  for (int j = 0; j < joints; ++j) parents[j] = skeleton.joints[j].parent;
  std::vector<JointTransform> world(static_cast<size_t>(n) * joints);
  std::vector<glm::vec3> local(joints);
  for (int f = 0; f < n; ++f) {
    if (!needed[f]) continue;
    for (int j = 0; j < joints; ++j) {
      local[j] = j == 0 ? clip->root_positions[f] : clip->LocalTranslation(skeleton, f, j);
    }
    LocalToWorld(parents,
                 std::span<const glm::quat>(
                     clip->rotations.data() + static_cast<size_t>(f) * joints, joints),
                 local,
                 std::span<JointTransform>(world.data() + static_cast<size_t>(f) * joints, joints));
  }
  auto at = [&](int f, int joint) -> const JointTransform& {
    return world[static_cast<size_t>(f) * joints + joint];
  };

  std::vector<glm::vec2> offset(n);
  std::vector<float> strength(n);
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const LegJoints& leg = side == Side::kLeft ? feet.left : feet.right;
    if (leg.hip < 0 || leg.foot < 0) continue;
    const int knee = skeleton.joints[leg.foot].parent;
    if (knee <= 0 || skeleton.joints[knee].parent != leg.hip) continue;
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
        const glm::vec2 roll =
            s <= c.last ? Floor(at(s, leg.toe).position) - Floor(at(s, leg.foot).position)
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
    if (!any) continue;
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
    for (int f = 0; f < n; ++f) {
      if (strength[f] <= 0.0f || glm::length(offset[f]) < 1e-5f) continue;
      const std::span<const JointTransform> pose(world.data() + static_cast<size_t>(f) * joints,
                                                 joints);
      glm::vec3 right(0.0f);
      if (feet.left.hip >= 0 && feet.right.hip >= 0) {
        right = pose[feet.right.hip].position - pose[feet.left.hip].position;
        right.y = 0.0f;
      }
      right = glm::length(right) > 1e-6f ? glm::normalize(right) : glm::vec3(-1.0f, 0.0f, 0.0f);
      const glm::vec3 ankle = pose[leg.foot].position;
      SolveLeg(*clip, f, leg, knee, skeleton, pose,
               glm::dvec3(ankle) + glm::dvec3(offset[f].x, 0.0, offset[f].y), glm::dvec3(right));
    }
  }
  return Status::Ok();
}

}  // namespace motionkb
