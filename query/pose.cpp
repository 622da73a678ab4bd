#include "query/pose.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "motion/motion_carrier.h"

namespace motionkb {
namespace {

// Frame positions this close to a whole frame are that frame (t * fps rounds).
constexpr double kFrameSnap = 1e-6;

// Below this dot product (120 degrees apart) FastSlerp's fit drifts past 1e-4 rad: exact slerp.
constexpr float kFastSlerpMinDot = 0.5f;

glm::quat Nlerp(const glm::quat& a, const glm::quat& b, float alpha) {
  const float ia = 1.0f - alpha;
  glm::quat r(ia * a.w + alpha * b.w, ia * a.x + alpha * b.x, ia * a.y + alpha * b.y,
              ia * a.z + alpha * b.z);
  const float inv = 1.0f / std::sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
  return {r.w * inv, r.x * inv, r.y * inv, r.z * inv};
}

glm::quat ExactSlerp(const glm::quat& a, const glm::quat& b, float alpha) {
  // b already on a's hemisphere; dot < kFastSlerpMinDot so sin(theta) is far from 0.
  const float d = std::clamp(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z, -1.0f, 1.0f);
  const float theta = std::acos(d);
  const float s = std::sin(theta);
  const float wa = std::sin((1.0f - alpha) * theta) / s;
  const float wb = std::sin(alpha * theta) / s;
  return {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
}

bool Finite(float w) { return std::isfinite(w); }

std::string SizeError(const char* what, size_t got, size_t want) {
  return std::string(what) + " holds " + std::to_string(got) + " entries for " +
         std::to_string(want) + " joints";
}

}  // namespace

glm::quat FastSlerp(const glm::quat& a, const glm::quat& b_in, float alpha) {
  glm::quat b = b_in;
  float d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0.0f) {
    b = -b;
    d = -d;
  }
  if (d < kFastSlerpMinDot) return ExactSlerp(a, b, alpha);
  // Zeux Kapoulkine, "Approximating slerp" (2015): a cubic correction of nlerp's parameter,
  // its coefficients fitted to the angle through the dot product.
  const float ka = 1.0904f + d * (-3.2452f + d * (3.55645f - d * 1.43519f));
  const float kb = 0.848013f + d * (-1.06021f + d * 0.215638f);
  const float h = alpha - 0.5f;
  const float k = ka * h * h + kb;
  const float corrected = alpha + alpha * h * (alpha - 1.0f) * k;
  return Nlerp(a, b, corrected);
}

namespace {

// The joint whose translation carries a loop's travel (motion/motion_carrier.h, measured from the
// first and last frames only, as a loop joins them): joint 0 when its position changes or the
// clip animates no other translation, else the first joint whose translation changes while
// every joint above it ends as it started (translation and rotation), e.g. `Hips` below
// Bandai's static `joint_Root`. Joint 0 when nothing travels so.
int LoopCarrier(const Clip& clip, const Skeleton& skeleton) {
  const int last = clip.frame_count() - 1;
  const int joints = clip.joint_count;
  if (glm::length(clip.root_positions[last] - clip.root_positions[0]) > kStaticMetres ||
      !clip.has_translations()) {
    return 0;
  }
  const glm::vec3* t0 = clip.translations.data();
  const glm::vec3* t1 = t0 + static_cast<size_t>(last) * joints;
  const glm::quat* r0 = clip.rotations.data();
  const glm::quat* r1 = r0 + static_cast<size_t>(last) * joints;
  const auto same_rotation = [&](int j) {
    return 1.0f - std::abs(glm::dot(r0[j], r1[j])) < 0.125f * kStaticRadians * kStaticRadians;
  };
  for (int j = 1; j < joints; ++j) {
    if (glm::length(t1[j] - t0[j]) <= kStaticMetres) continue;
    bool ancestors_kept = true;
    for (int a = skeleton.joints[j].parent; a >= 0 && ancestors_kept;
         a = skeleton.joints[a].parent) {
      ancestors_kept = same_rotation(a) && (a == 0 || glm::length(t1[a] - t0[a]) <= kStaticMetres);
    }
    if (ancestors_kept) return j;
  }
  return 0;
}

}  // namespace

Status SamplePose(const Clip& clip, const Skeleton& skeleton, double t, TimeWrap wrap,
                  PoseSpan out) {
  const int joints = clip.joint_count;
  const int frames = clip.frame_count();
  if (frames == 0) return Status::InvalidArgument("clip '" + clip.name + "' has no frames");
  if (joints != skeleton.joint_count()) {
    return Status::InvalidArgument("clip '" + clip.name + "' has " + std::to_string(joints) +
                                   " joints but the skeleton has " +
                                   std::to_string(skeleton.joint_count()));
  }
  if (out.root_position == nullptr) {
    return Status::InvalidArgument("output root_position is null");
  }
  if (out.rotations.size() != static_cast<size_t>(joints)) {
    return Status::InvalidArgument(
        SizeError("output rotations", out.rotations.size(), static_cast<size_t>(joints)));
  }
  if (!out.translations.empty() && out.translations.size() != static_cast<size_t>(joints)) {
    return Status::InvalidArgument(
        SizeError("output translations", out.translations.size(), static_cast<size_t>(joints)));
  }
  if (!std::isfinite(t)) return Status::InvalidArgument("time t is not finite");

  // Frame position, wrapped or clamped, and the whole cycles it skipped.
  double f = t * clip.fps;
  double cycles = 0.0;
  const int last = frames - 1;
  if (last == 0) {
    f = 0.0;
  } else if (wrap == TimeWrap::kLoop) {
    cycles = std::floor(f / last);
    f -= cycles * last;
    if (f >= last) {  // rounding: f / last just below a whole number
      f = 0.0;
      cycles += 1.0;
    }
  } else {
    f = std::clamp(f, 0.0, static_cast<double>(last));
  }
  int i0 = static_cast<int>(std::floor(f));
  double frac = f - i0;
  if (frac > 1.0 - kFrameSnap) {
    ++i0;
    frac = 0.0;
  } else if (frac < kFrameSnap) {
    frac = 0.0;
  }
  if (i0 >= frames) {  // only a loop's rounding gets here: the next cycle's first frame
    i0 = 0;
    cycles += 1.0;
  }

  const size_t base0 = static_cast<size_t>(i0) * joints;
  const glm::quat* r0 = clip.rotations.data() + base0;
  glm::vec3 root_offset(0.0f);
  int loop_joint = 0;  // the joint whose translation carries the loop's travel
  glm::vec3 loop_offset(0.0f);
  if (cycles != 0.0) {
    loop_joint = LoopCarrier(clip, skeleton);
    const glm::vec3 travel =
        loop_joint == 0 ? clip.root_positions[last] - clip.root_positions[0]
                        : clip.translations[static_cast<size_t>(last) * joints + loop_joint] -
                              clip.translations[loop_joint];
    (loop_joint == 0 ? root_offset : loop_offset) = static_cast<float>(cycles) * travel;
  }
  const bool want_translations = !out.translations.empty();

  if (frac == 0.0) {
    const glm::vec3 root = clip.root_positions[i0] + root_offset;
    *out.root_position = root;
    std::memcpy(out.rotations.data(), r0, sizeof(glm::quat) * joints);
    if (want_translations) {
      if (clip.has_translations()) {
        std::memcpy(out.translations.data(), clip.translations.data() + base0,
                    sizeof(glm::vec3) * joints);
      } else {
        for (int j = 1; j < joints; ++j) out.translations[j] = skeleton.joints[j].offset;
      }
      out.translations[0] = root;
      if (loop_joint > 0) out.translations[loop_joint] += loop_offset;
    }
    return Status::Ok();
  }

  const int i1 = i0 + 1;
  const size_t base1 = static_cast<size_t>(i1) * joints;
  const glm::quat* r1 = clip.rotations.data() + base1;
  const float alpha = static_cast<float>(frac);
  const glm::vec3 root =
      glm::mix(clip.root_positions[i0], clip.root_positions[i1], alpha) + root_offset;
  *out.root_position = root;
  glm::quat* rq = out.rotations.data();
  for (int j = 0; j < joints; ++j) rq[j] = FastSlerp(r0[j], r1[j], alpha);
  if (want_translations) {
    if (clip.has_translations()) {
      const glm::vec3* t0 = clip.translations.data() + base0;
      const glm::vec3* t1 = clip.translations.data() + base1;
      for (int j = 1; j < joints; ++j) out.translations[j] = glm::mix(t0[j], t1[j], alpha);
    } else {
      for (int j = 1; j < joints; ++j) out.translations[j] = skeleton.joints[j].offset;
    }
    out.translations[0] = root;
    if (loop_joint > 0) out.translations[loop_joint] += loop_offset;
  }
  return Status::Ok();
}

namespace {

// The argument checks of BlendPoses (query/pose.h); `total` gets the weights' sum.
Status CheckBlendArguments(std::span<const PoseView> poses, std::span<const float> weights,
                           std::span<const float> joint_weights, const PoseSpan& out,
                           float& total) {
  const size_t n = poses.size();
  const size_t joints = out.rotations.size();
  if (n == 0) return Status::InvalidArgument("no poses to blend");
  if (weights.size() != n) {
    return Status::InvalidArgument("weights holds " + std::to_string(weights.size()) +
                                   " entries for " + std::to_string(n) + " poses");
  }
  if (out.root_position == nullptr) {
    return Status::InvalidArgument("output root_position is null");
  }
  if (joints == 0) return Status::InvalidArgument("output rotations is empty");
  const bool want_translations = !out.translations.empty();
  if (want_translations && out.translations.size() != joints) {
    return Status::InvalidArgument(
        SizeError("output translations", out.translations.size(), joints));
  }
  total = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    if (!Finite(weights[i]) || weights[i] < 0.0f) {
      return Status::InvalidArgument("weight of pose " + std::to_string(i) +
                                     " is negative or not finite");
    }
    total += weights[i];
    if (poses[i].rotations.size() != joints) {
      return Status::InvalidArgument(SizeError(("pose " + std::to_string(i) + " rotations").c_str(),
                                               poses[i].rotations.size(), joints));
    }
    if (want_translations && poses[i].translations.size() != joints) {
      return Status::InvalidArgument(
          SizeError(("pose " + std::to_string(i) + " translations").c_str(),
                    poses[i].translations.size(), joints));
    }
  }
  if (!(total > 0.0f)) return Status::InvalidArgument("weights sum to 0");
  if (joint_weights.empty()) return Status::Ok();
  if (joint_weights.size() != n * joints) {
    return Status::InvalidArgument("joint_weights holds " + std::to_string(joint_weights.size()) +
                                   " entries for " + std::to_string(n) + " poses of " +
                                   std::to_string(joints) + " joints");
  }
  for (size_t k = 0; k < joint_weights.size(); ++k) {
    if (!Finite(joint_weights[k]) || joint_weights[k] < 0.0f) {
      return Status::InvalidArgument("joint_weights of pose " + std::to_string(k / joints) +
                                     ", joint " + std::to_string(k % joints) +
                                     " is negative or not finite");
    }
  }
  return Status::Ok();
}

// The blend with one weight per pose (no mask): rotations summed on the heaviest pose's
// hemisphere and normalized, positions and translations averaged.
void BlendUnmasked(std::span<const PoseView> poses, std::span<const float> weights, float total,
                   PoseSpan out) {
  const size_t n = poses.size();
  const size_t joints = out.rotations.size();
  const bool want_translations = !out.translations.empty();
  const float inv_total = 1.0f / total;
  const size_t reference =
      static_cast<size_t>(std::max_element(weights.begin(), weights.end()) - weights.begin());
  glm::vec3 root(0.0f);
  for (size_t i = 0; i < n; ++i) {
    root += (weights[i] * inv_total) * poses[i].root_position;
  }
  *out.root_position = root;
  for (size_t j = 0; j < joints; ++j) {
    const glm::quat& ref = poses[reference].rotations[j];
    float qw = 0.0f, qx = 0.0f, qy = 0.0f, qz = 0.0f;
    for (size_t i = 0; i < n; ++i) {
      const glm::quat& q = poses[i].rotations[j];
      const float d = ref.w * q.w + ref.x * q.x + ref.y * q.y + ref.z * q.z;
      const float wi = d < 0.0f ? -weights[i] : weights[i];
      qw += wi * q.w;
      qx += wi * q.x;
      qy += wi * q.y;
      qz += wi * q.z;
    }
    const float inv = 1.0f / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    out.rotations[j] = glm::quat(qw * inv, qx * inv, qy * inv, qz * inv);
    if (want_translations && j > 0) {
      glm::vec3 tr(0.0f);
      for (size_t i = 0; i < n; ++i) tr += (weights[i] * inv_total) * poses[i].translations[j];
      out.translations[j] = tr;
    }
  }
  if (want_translations) out.translations[0] = root;
}

// The blend with a weight per pose and joint (weights[i] * joint_weights[i * joints + j]): each
// joint on its own heaviest pose's hemisphere; a joint nothing weighs on takes pose 0's value.
void BlendMasked(std::span<const PoseView> poses, std::span<const float> weights,
                 std::span<const float> joint_weights, PoseSpan out) {
  const size_t n = poses.size();
  const size_t joints = out.rotations.size();
  const bool want_translations = !out.translations.empty();
  // Poses beyond this many are blended in chunks of weights computed on the fly.
  constexpr size_t kMaxInline = 16;
  float w[kMaxInline];
  const auto weight_of = [&](size_t i, size_t j) {
    return weights[i] * joint_weights[i * joints + j];
  };
  for (size_t j = 0; j < joints; ++j) {
    float sum = 0.0f;
    size_t reference = 0;
    float heaviest = -1.0f;
    for (size_t i = 0; i < n; ++i) {
      const float wi = weight_of(i, j);
      if (i < kMaxInline) w[i] = wi;
      sum += wi;
      if (wi > heaviest) {
        heaviest = wi;
        reference = i;
      }
    }
    if (!(sum > 0.0f)) {  // nothing weighs on this joint: pose 0's value
      out.rotations[j] = poses[0].rotations[j];
      if (j == 0) *out.root_position = poses[0].root_position;
      if (want_translations && j > 0) out.translations[j] = poses[0].translations[j];
      continue;
    }
    const float inv_sum = 1.0f / sum;
    const glm::quat& ref = poses[reference].rotations[j];
    float qw = 0.0f, qx = 0.0f, qy = 0.0f, qz = 0.0f;
    glm::vec3 tr(0.0f);
    for (size_t i = 0; i < n; ++i) {
      const float wi = i < kMaxInline ? w[i] : weight_of(i, j);
      if (wi == 0.0f) continue;
      const glm::quat& q = poses[i].rotations[j];
      const float d = ref.w * q.w + ref.x * q.x + ref.y * q.y + ref.z * q.z;
      const float ws = d < 0.0f ? -wi : wi;
      qw += ws * q.w;
      qx += ws * q.x;
      qy += ws * q.y;
      qz += ws * q.z;
      if (j == 0) {
        tr += (wi * inv_sum) * poses[i].root_position;
      } else if (want_translations) {
        tr += (wi * inv_sum) * poses[i].translations[j];
      }
    }
    const float inv = 1.0f / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    out.rotations[j] = glm::quat(qw * inv, qx * inv, qy * inv, qz * inv);
    if (j == 0) {
      *out.root_position = tr;
    } else if (want_translations) {
      out.translations[j] = tr;
    }
  }
  if (want_translations) out.translations[0] = *out.root_position;
}

}  // namespace

Status BlendPoses(std::span<const PoseView> poses, std::span<const float> weights,
                  std::span<const float> joint_weights, PoseSpan out) {
  float total = 0.0f;
  MOTIONKB_RETURN_IF_ERROR(CheckBlendArguments(poses, weights, joint_weights, out, total));
  if (joint_weights.empty()) {
    BlendUnmasked(poses, weights, total, out);
  } else {
    BlendMasked(poses, weights, joint_weights, out);
  }
  return Status::Ok();
}

}  // namespace motionkb
