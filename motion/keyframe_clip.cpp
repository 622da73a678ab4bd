#include "motion/keyframe_clip.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "base/angles.h"
#include "motion/bspline.h"
#include "motion/joint_limits.h"
#include "motion/rotation_spline.h"

namespace motionkb {
namespace {

// Key times this close to 0 or to the duration count as exactly there (loop seams).
constexpr double kSeamTolerance = 1e-6;
// A loop's key at `duration` must show the same rotation as its key at 0 within this.
constexpr double kLoopSeamRadians = 1e-3;
// More frames than this is a mistake (about 4.6 days at 24 fps).
constexpr double kMaxFrames = 1e7;

std::string Seconds(double t) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", t);
  return text;
}

bool Finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Checks one track's times: finite, inside [0, duration], strictly ascending.
template <class Key>
Status CheckTimes(const std::vector<Key>& keys, double duration, const std::string& track) {
  for (size_t i = 0; i < keys.size(); ++i) {
    const double t = keys[i].time;
    const std::string key = track + " key " + std::to_string(i);
    if (!std::isfinite(t)) return Status::InvalidArgument(key + ": time is not finite");
    if (t < -kMinKeySpacing || t > duration + kMinKeySpacing) {
      return Status::InvalidArgument(key + ": time " + Seconds(t) + " s is outside 0.." +
                                     Seconds(duration) + " s");
    }
    if (i > 0 && !(t > keys[i - 1].time + kMinKeySpacing)) {
      return Status::InvalidArgument(key + " at " + Seconds(t) + " s is " +
                                     (t < keys[i - 1].time ? "before" : "at the same time as") +
                                     " key " + std::to_string(i - 1) + " (key times must ascend)");
    }
  }
  return Status::Ok();
}

// A loop track with keys at both 0 and `duration`: the last key is the first one again.
template <class Key>
bool HasSeamDuplicate(const std::vector<Key>& keys, double duration) {
  return keys.size() >= 2 && keys.front().time <= kSeamTolerance &&
         keys.back().time >= duration - kSeamTolerance;
}

// The keys a track's spline is fitted to: all of them, without the seam duplicate of a loop.
template <class Key>
size_t FittedKeyCount(const KeyframeClip& clip, const std::vector<Key>& keys) {
  return clip.loop && HasSeamDuplicate(keys, clip.duration) ? keys.size() - 1 : keys.size();
}

}  // namespace

int KeyframeClip::frame_count() const {
  const double frames = std::round(duration * fps);
  if (!(frames >= 0.0) || frames > kMaxFrames) return 0;
  return static_cast<int>(frames) + 1;
}

Status KeyframeClip::Validate(const Skeleton& skeleton) const {
  const std::string clip = "keyframe clip '" + name + "'";
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    return Status::InvalidArgument(clip + ": fps must be positive");
  }
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    return Status::InvalidArgument(clip + ": duration must be positive");
  }
  if (duration * fps > kMaxFrames) {
    return Status::InvalidArgument(clip + ": duration " + Seconds(duration) + " s at " +
                                   Seconds(fps) + " fps is more than " + Seconds(kMaxFrames) +
                                   " frames");
  }
  if (rotation_keys.size() != static_cast<size_t>(skeleton.joint_count())) {
    return Status::InvalidArgument(clip + " has " + std::to_string(rotation_keys.size()) +
                                   " rotation tracks but its skeleton has " +
                                   std::to_string(skeleton.joint_count()) + " joints");
  }
  MOTIONKB_RETURN_IF_ERROR(CheckTimes(root_keys, duration, clip + ": root"));
  for (size_t i = 0; i < root_keys.size(); ++i) {
    if (!Finite(root_keys[i].position)) {
      return Status::InvalidArgument(clip + ": root key " + std::to_string(i) +
                                     ": position is not finite");
    }
  }
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const auto& keys = rotation_keys[j];
    const std::string track = clip + ": joint '" + skeleton.joints[j].name + "'";
    MOTIONKB_RETURN_IF_ERROR(CheckTimes(keys, duration, track));
    for (size_t i = 0; i < keys.size(); ++i) {
      const glm::quat& q = keys[i].rotation;
      const float norm2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
      if (!std::isfinite(norm2) || std::abs(norm2 - 1.0f) > 1e-3f) {
        return Status::InvalidArgument(track + " key " + std::to_string(i) +
                                       ": rotation is not a unit quaternion");
      }
    }
    if (loop && HasSeamDuplicate(keys, duration)) {
      const float d = std::abs(glm::dot(keys.front().rotation, keys.back().rotation));
      const double angle = 2.0 * std::acos(std::min(1.0, static_cast<double>(d)));
      if (angle > kLoopSeamRadians) {
        return Status::InvalidArgument(track + " key " + std::to_string(keys.size() - 1) +
                                       " at the loop's end (" + Seconds(keys.back().time) +
                                       " s) differs from key 0 by " + Seconds(angle * 180.0 / kPi) +
                                       " deg; a loop ends where it starts");
      }
    }
  }
  return Status::Ok();
}

Result<Clip> BakeKeyframeClip(const KeyframeClip& keys, const Skeleton& skeleton) {
  MOTIONKB_RETURN_IF_ERROR(keys.Validate(skeleton));
  const int frames = keys.frame_count();
  const int joints = skeleton.joint_count();
  Clip clip;
  clip.name = keys.name;
  clip.group = keys.group;
  clip.skeleton_id = keys.skeleton_id;
  clip.joint_count = joints;
  clip.fps = keys.fps;
  clip.tags = keys.tags;
  clip.description = keys.description;
  clip.source_file = keys.source_file;
  clip.content_hash = keys.content_hash;
  clip.root_positions.resize(frames);
  clip.rotations.resize(static_cast<size_t>(frames) * joints);
  const SplineEnds ends{keys.loop, keys.duration};
  const std::string where = "keyframe clip '" + keys.name + "': ";
  std::vector<double> times;
  times.reserve(64);

  // Root positions.
  if (keys.root_keys.empty()) {
    const glm::vec3 rest = joints > 0 ? skeleton.joints[0].offset : glm::vec3(0.0f);
    std::fill(clip.root_positions.begin(), clip.root_positions.end(), rest);
  } else {
    const size_t count = FittedKeyCount(keys, keys.root_keys);
    std::vector<glm::dvec3> values(count);
    times.resize(count);
    for (size_t i = 0; i < count; ++i) {
      times[i] = keys.root_keys[i].time;
      values[i] = glm::dvec3(keys.root_keys[i].position);
    }
    glm::dvec3 drift(0.0);
    if (count < keys.root_keys.size()) {
      drift = glm::dvec3(keys.root_keys.back().position) - values.front();
    }
    auto spline = PositionSpline::Fit(times, values, ends, drift);
    if (!spline.ok()) return Status::InvalidArgument(where + "root " + spline.status().message());
    for (int f = 0; f < frames; ++f) {
      clip.root_positions[f] = glm::vec3(spline->Evaluate(f / keys.fps));
    }
  }

  // Rotations, one joint at a time, each sample in the hemisphere of the one before.
  std::vector<glm::dquat> values;
  values.reserve(64);
  for (int j = 0; j < joints; ++j) {
    const auto& track = keys.rotation_keys[j];
    glm::quat* out = clip.rotations.data() + j;
    if (track.size() <= 1) {
      const glm::quat q = track.empty() ? glm::quat(1.0f, 0.0f, 0.0f, 0.0f)
                                        : glm::normalize(track.front().rotation);
      for (int f = 0; f < frames; ++f) out[static_cast<size_t>(f) * joints] = q;
      continue;
    }
    const size_t count = FittedKeyCount(keys, track);
    times.resize(count);
    values.resize(count);
    for (size_t i = 0; i < count; ++i) {
      times[i] = track[i].time;
      values[i] = glm::dquat(track[i].rotation);
    }
    auto spline = RotationSpline::Fit(times, values, ends);
    if (!spline.ok()) {
      return Status(spline.status().code(),
                    where + "joint '" + skeleton.joints[j].name + "' " + spline.status().message());
    }
    glm::dquat previous = spline->Evaluate(0.0);
    for (int f = 0; f < frames; ++f) {
      glm::dquat q = spline->Evaluate(f / keys.fps);
      if (glm::dot(q, previous) < 0.0) q = -q;
      previous = q;
      out[static_cast<size_t>(f) * joints] = glm::quat(q);
    }
  }
  if (keys.clamp_to_limits) {
    MOTIONKB_RETURN_IF_ERROR(ApplyLimitPolicy(LimitPolicy::kClamp, skeleton, &clip, nullptr));
  }
  return clip;
}

int ClampKeysToLimits(const Skeleton& skeleton, KeyframeClip& keys) {
  keys.clamp_to_limits = true;
  const int joints = std::min(skeleton.joint_count(), static_cast<int>(keys.rotation_keys.size()));
  // The keys as the frames of a clip, frame i holding key i of every track (identity where a
  // track has fewer keys), clamped by the same rule as baked frames.
  size_t frames = 0;
  for (int j = 0; j < joints; ++j) {
    if (skeleton.joints[j].limits) frames = std::max(frames, keys.rotation_keys[j].size());
  }
  if (frames == 0) return 0;
  Clip poses;
  poses.name = keys.name;
  poses.joint_count = skeleton.joint_count();
  poses.fps = keys.fps;
  poses.root_positions.assign(frames, glm::vec3(0.0f));
  poses.rotations.assign(frames * skeleton.joint_count(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  // Only limited joints: `frames` counts their keys, and a joint without limits has nothing
  // to clamp (its track may hold more keys than there are frames here).
  for (int j = 0; j < joints; ++j) {
    if (!skeleton.joints[j].limits) continue;
    const auto& track = keys.rotation_keys[j];
    for (size_t i = 0; i < track.size(); ++i) {
      poses.rotations[i * skeleton.joint_count() + j] = track[i].rotation;
    }
  }
  (void)ApplyLimitPolicy(LimitPolicy::kClamp, skeleton, &poses, nullptr);  // clamp never fails
  int changed = 0;
  for (int j = 0; j < joints; ++j) {
    if (!skeleton.joints[j].limits) continue;
    auto& track = keys.rotation_keys[j];
    for (size_t i = 0; i < track.size(); ++i) {
      const glm::quat& q = poses.rotations[i * skeleton.joint_count() + j];
      const glm::quat& before = track[i].rotation;
      if (q.x != before.x || q.y != before.y || q.z != before.z || q.w != before.w) {
        track[i].rotation = q;
        ++changed;
      }
    }
  }
  return changed;
}

}  // namespace motionkb
