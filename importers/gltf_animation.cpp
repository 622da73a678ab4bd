#include "importers/gltf_document.h"
// The glTF reader: sampling animations into clips (gltf_document.h).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <set>

#include "base/content_hash.h"
#include "importers/gltf_extras.h"

namespace motionkb::gltf_internal {

enum class Path { kTranslation, kRotation };
enum class Interpolation { kStep, kLinear, kCubic };

// One channel's sampler, read and checked (ReadTrack).
struct Track {
  int joint = 0;
  Path path = Path::kRotation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;
  std::vector<float> values;  // 3 or 4 per key; CUBICSPLINE: in-tangent, value, out-tangent
  int components = 4;
};

// What the channels of one animation give: the tracks to sample, and what is left out.
struct AnimationTracks {
  std::vector<Track> tracks;
  std::vector<std::string> scaled;   // joints with a scale track (ignored)
  int ignored = 0;                   // channels on nodes outside the skeleton, or morph weights
  gltf_extras::MotionHasher hasher;  // over the tracks' keys as stored
};

namespace {

namespace fs = std::filesystem;

constexpr double kDefaultFps = 30.0;

glm::quat QuatFromXyzw(const float* v) { return glm::quat(v[3], v[0], v[1], v[2]); }

// Sampler evaluation at time t; `cursor` only moves forward, so a clip is one pass per track.
void Evaluate(const Track& track, double t, size_t& cursor, float* out) {
  const size_t keys = track.times.size();
  const int c = track.components;
  const bool cubic = track.interpolation == Interpolation::kCubic;
  auto value = [&](size_t k) { return track.values.data() + (cubic ? 3 * k + 1 : k) * c; };
  // A key within a float's rounding of t counts as reached: frame times written as float32
  // must select their own key, not the one before.
  const double tolerance = 1e-6 * std::max(1.0, std::abs(t));
  while (cursor + 1 < keys && track.times[cursor + 1] <= t + tolerance) ++cursor;
  if (cursor + 1 == keys || t <= track.times[cursor] + tolerance ||
      track.interpolation == Interpolation::kStep) {
    std::memcpy(out, value(cursor), sizeof(float) * c);
    return;
  }
  const double t0 = track.times[cursor], t1 = track.times[cursor + 1];
  const double dt = t1 - t0;
  const float u = static_cast<float>(std::clamp((t - t0) / dt, 0.0, 1.0));
  const float* a = value(cursor);
  const float* b = value(cursor + 1);
  if (track.interpolation == Interpolation::kLinear) {
    if (c == 4) {
      const glm::quat q = glm::slerp(QuatFromXyzw(a), QuatFromXyzw(b), u);
      out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
    } else {
      for (int i = 0; i < c; ++i) out[i] = a[i] + (b[i] - a[i]) * u;
    }
    return;
  }
  // CUBICSPLINE (glTF 2.0, Appendix C): Hermite between v_k and v_k+1 with the out-tangent of
  // k and the in-tangent of k+1, both scaled by the key interval.
  const float* out_tangent = track.values.data() + (3 * cursor + 2) * c;
  const float* in_tangent = track.values.data() + (3 * (cursor + 1)) * c;
  const float s = u, s2 = s * s, s3 = s2 * s;
  const float h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
              h11 = s3 - s2;
  const float d = static_cast<float>(dt);
  for (int i = 0; i < c; ++i) {
    out[i] = h00 * a[i] + h10 * d * out_tangent[i] + h01 * b[i] + h11 * d * in_tangent[i];
  }
  if (c == 4) {
    const float norm =
        std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
    if (norm > 1e-12f) {
      for (int i = 0; i < 4; ++i) out[i] /= norm;
    } else {
      std::memcpy(out, a, sizeof(float) * 4);
    }
  }
}

}  // namespace

Status Reader::ReadTracks(const tinygltf::Animation& animation, const std::string& label,
                          AnimationTracks& read) const {
  std::set<std::pair<int, int>> targets;
  for (size_t c = 0; c < animation.channels.size(); ++c) {
    const tinygltf::AnimationChannel& channel = animation.channels[c];
    const std::string channel_label = label + " channel " + std::to_string(c);
    if (channel.sampler < 0 || channel.sampler >= static_cast<int>(animation.samplers.size())) {
      return Error(channel_label + " uses sampler " + std::to_string(channel.sampler) +
                   ", but the animation has " + std::to_string(animation.samplers.size()));
    }
    if (channel.target_node == -1) {
      ++read.ignored;
      continue;
    }
    const std::string& path = channel.target_path;
    if (path != "translation" && path != "rotation" && path != "scale" && path != "weights") {
      return Error(channel_label + " has target path '" + path +
                   "' (expected translation, rotation, scale or weights)");
    }
    const int joint = joint_of_node_[channel.target_node];
    if (joint < 0 || path == "weights") {
      ++read.ignored;
      continue;
    }
    if (!targets.insert({joint, path == "translation" ? 0 : path == "rotation" ? 1 : 2}).second) {
      return Error(channel_label + " animates the " + path + " of " +
                   NodeLabel(channel.target_node) + " a second time");
    }
    if (path == "scale") {
      read.scaled.push_back(skeleton_.joints[joint].name);
      continue;
    }
    Track track;
    track.joint = joint;
    track.path = path == "rotation" ? Path::kRotation : Path::kTranslation;
    track.components = track.path == Path::kRotation ? 4 : 3;
    const std::string sampler_label = label + " sampler " + std::to_string(channel.sampler);
    MOTIONKB_RETURN_IF_ERROR(
        ReadTrack(animation.samplers[channel.sampler], sampler_label, read.hasher, track));
    read.tracks.push_back(std::move(track));
  }
  return Status::Ok();
}

Status Reader::ReadTrack(const tinygltf::AnimationSampler& sampler,
                         const std::string& sampler_label, gltf_extras::MotionHasher& hasher,
                         Track& track) const {
  if (sampler.interpolation == "LINEAR") {
    track.interpolation = Interpolation::kLinear;
  } else if (sampler.interpolation == "STEP") {
    track.interpolation = Interpolation::kStep;
  } else if (sampler.interpolation == "CUBICSPLINE") {
    track.interpolation = Interpolation::kCubic;
  } else {
    return Error(sampler_label + " has interpolation '" + sampler.interpolation +
                 "' (expected LINEAR, STEP or CUBICSPLINE)");
  }
  MOTIONKB_RETURN_IF_ERROR(ReadFloats(sampler.input, TINYGLTF_TYPE_SCALAR, false,
                                      sampler_label + " input", track.times));
  for (size_t k = 1; k < track.times.size(); ++k) {
    if (!(track.times[k] > track.times[k - 1])) {
      return Error("accessor " + std::to_string(sampler.input) + " (" + sampler_label +
                   " input): times do not increase at key " + std::to_string(k) + " (" +
                   std::to_string(track.times[k]) + " after " + std::to_string(track.times[k - 1]) +
                   ")");
    }
  }
  MOTIONKB_RETURN_IF_ERROR(ReadFloats(
      sampler.output, track.path == Path::kRotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
      track.path == Path::kRotation, sampler_label + " output", track.values));
  const size_t keys = track.times.size();
  const size_t per_key = track.interpolation == Interpolation::kCubic ? 3 : 1;
  const size_t elements = track.values.size() / track.components;
  if (elements != keys * per_key) {
    return Error("accessor " + std::to_string(sampler.output) + " (" + sampler_label +
                 " output) has " + std::to_string(elements) + " elements for " +
                 std::to_string(keys) + " keys" +
                 (per_key == 3 ? " (CUBICSPLINE needs three per key)" : ""));
  }
  // The hash is of the keys as stored, before the rotations are normalized.
  hasher.Add(track.times);
  hasher.Add(track.values);
  if (track.path != Path::kRotation) return Status::Ok();
  for (size_t k = 0; k < keys; ++k) {
    float* q = track.values.data() + (k * per_key + (per_key == 3 ? 1 : 0)) * 4;
    const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(norm > 1e-6f)) {
      return Error("accessor " + std::to_string(sampler.output) + " (" + sampler_label +
                   " output): rotation key " + std::to_string(k) + " is a zero quaternion");
    }
    for (int i = 0; i < 4; ++i) q[i] /= norm;
  }
  return Status::Ok();
}

Clip Reader::SampleTracks(const std::vector<Track>& tracks, double fps, double start,
                          int frames) const {
  const int joints = skeleton_.joint_count();
  Clip clip;
  clip.fps = fps;
  clip.joint_count = joints;
  // The rest pose where no track says otherwise.
  clip.root_positions.assign(frames, skeleton_.joints[0].offset);
  clip.rotations.resize(static_cast<size_t>(frames) * joints);
  for (int f = 0; f < frames; ++f) {
    std::copy(rest_rotations_.begin(), rest_rotations_.end(),
              clip.rotations.begin() + static_cast<ptrdiff_t>(f) * joints);
  }
  const bool joint_translations = std::any_of(tracks.begin(), tracks.end(), [](const Track& t) {
    return t.path == Path::kTranslation && t.joint != 0;
  });
  if (joint_translations) {
    clip.translations.resize(static_cast<size_t>(frames) * joints);
    for (int f = 0; f < frames; ++f) {
      clip.translations[static_cast<size_t>(f) * joints] = glm::vec3(0.0f);
      for (int j = 1; j < joints; ++j) {
        clip.translations[static_cast<size_t>(f) * joints + j] = skeleton_.joints[j].offset;
      }
    }
  }
  const glm::quat above_rotation(above_root_.rotation);
  const glm::vec3 above_translation(above_root_.translation);
  const float above_scale = static_cast<float>(above_root_.scale);
  for (const Track& track : tracks) {
    size_t cursor = 0;
    float v[4];
    for (int f = 0; f < frames; ++f) {
      const double t = start + f / fps;
      Evaluate(track, t, cursor, v);
      const size_t at = static_cast<size_t>(f) * joints + track.joint;
      if (track.path == Path::kRotation) {
        const glm::quat q = QuatFromXyzw(v);
        clip.rotations[at] = track.joint == 0 ? glm::normalize(above_rotation * q) : q;
      } else if (track.joint == 0) {
        clip.root_positions[f] =
            above_rotation * (above_scale * glm::vec3(v[0], v[1], v[2])) + above_translation;
      } else {
        clip.translations[at] = above_scale * glm::vec3(v[0], v[1], v[2]);
      }
    }
  }
  return clip;
}

void Reader::NameClip(const tinygltf::Animation& animation, int index,
                      const gltf_extras::ClipFacts& facts, const std::string& motion_hash,
                      int frames, Clip& clip) const {
  const std::string stem = fs::path(label_).stem().string();
  clip.name = !animation.name.empty()         ? animation.name
              : facts.name                    ? *facts.name
              : model_.animations.size() == 1 ? stem
                                              : stem + "_" + std::to_string(index);
  if (facts.group) clip.group = *facts.group;
  if (facts.tags) clip.tags = *facts.tags;
  if (facts.description) clip.description = *facts.description;
  clip.source_file = fs::path(label_).filename().string();
  clip.content_hash = ContentHash(bytes_);
  // The original source survives a round trip only when the motion is what motionkb wrote.
  if (facts.source_file && facts.content_hash && facts.motion_hash &&
      *facts.motion_hash == motion_hash && facts.fps && *facts.fps == clip.fps &&
      facts.frame_count && *facts.frame_count == frames) {
    clip.source_file = *facts.source_file;
    clip.content_hash = *facts.content_hash;
  }
}

Status Reader::ReadAnimation(int index, ImportedMotions& out) {
  const tinygltf::Animation& animation = model_.animations[index];
  const std::string label = "animation " + std::to_string(index) +
                            (animation.name.empty() ? "" : " ('" + animation.name + "')");
  AnimationTracks read;
  MOTIONKB_RETURN_IF_ERROR(ReadTracks(animation, label, read));
  const std::vector<Track>& tracks = read.tracks;
  if (tracks.empty() && skin_index_ >= 0) return Status::Ok();  // another skin's
  if (!read.scaled.empty()) {
    out.notes.push_back(label + ": scale tracks on " + std::to_string(read.scaled.size()) +
                        " joint(s) ignored (first: '" + read.scaled.front() + "')");
  }
  if (read.ignored > 0) {
    out.notes.push_back(label + ": " + std::to_string(read.ignored) +
                        " channel(s) animate nodes outside the skeleton or morph weights; ignored");
  }
  if (tracks.empty()) {
    out.notes.push_back(label + " animates no joint of the skeleton; skipped");
    return Status::Ok();
  }

  // The frames: at fps from the first key of any track to the last.
  const gltf_extras::ClipFacts facts = gltf_extras::ReadAnimationExtras(animation.extras);
  const double fps = options_.fps > 0.0 ? options_.fps : facts.fps ? *facts.fps : kDefaultFps;
  double start = tracks.front().times.front(), end = tracks.front().times.back();
  for (const Track& track : tracks) {
    start = std::min<double>(start, track.times.front());
    end = std::max<double>(end, track.times.back());
  }
  if (Status s = options_.limits.CheckFps(fps, label); !s.ok()) return Error(s.message());
  const double frames_exact = (end - start) * fps;
  if (Status s =
          options_.limits.CheckFrames(std::floor(frames_exact + 1e-3) + 1, skeleton_.joint_count(),
                                      label + " (" + std::to_string(end - start) + " s)");
      !s.ok()) {
    return Error(s.message());
  }
  const int frames = static_cast<int>(std::floor(frames_exact + 1e-3)) + 1;

  Clip clip = SampleTracks(tracks, fps, start, frames);
  NameClip(animation, index, facts, read.hasher.Finish(), frames, clip);
  out.clips.push_back(std::move(clip));
  animations_read_.push_back(index);
  return Status::Ok();
}

}  // namespace motionkb::gltf_internal
