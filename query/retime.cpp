#include "query/retime.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "db/bspline.h"

namespace motionkb {
namespace {

constexpr double kMaxFrames = 1e7;

// Spherical interpolation between frames, for a joint the rotation spline cannot fit.
glm::dquat SlerpFrames(const std::vector<glm::dquat>& frames, double fps, double t) {
  const double x = std::clamp(t * fps, 0.0, static_cast<double>(frames.size() - 1));
  const size_t f = std::min(static_cast<size_t>(x), frames.size() - 2);
  return glm::slerp(frames[f], frames[f + 1], x - static_cast<double>(f));
}

}  // namespace

Result<Clip> RetimeClip(const Clip& clip, const Skeleton& skeleton, double new_duration) {
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  if (!(new_duration > 0.0) || !std::isfinite(new_duration)) {
    return Status::InvalidArgument("retime '" + clip.name + "': new duration " +
                                   std::to_string(new_duration) + " s is not positive");
  }
  if (new_duration * clip.fps > kMaxFrames) {
    return Status::InvalidArgument("retime '" + clip.name + "': new duration " +
                                   std::to_string(new_duration) + " s at " +
                                   std::to_string(clip.fps) + " fps is too many frames");
  }
  const int source_frames = clip.frame_count();
  const int joints = clip.joint_count;
  const int frames = static_cast<int>(std::round(new_duration * clip.fps)) + 1;
  const double source_duration = clip.duration_seconds();

  Clip out;
  out.name = clip.name;
  out.group = clip.group;
  out.skeleton_id = clip.skeleton_id;
  out.joint_count = joints;
  out.fps = clip.fps;
  out.tags = clip.tags;
  out.description = clip.description;
  out.source_file = clip.source_file;
  out.root_positions.resize(frames);
  out.rotations.resize(static_cast<size_t>(frames) * joints);
  if (clip.has_translations()) out.translations.assign(static_cast<size_t>(frames) * joints, {});

  // Source time of output frame g.
  std::vector<double> at(frames);
  for (int g = 0; g < frames; ++g) {
    at[g] = frames > 1 ? source_duration * g / (frames - 1) : 0.0;
  }
  if (source_frames == 1) {
    for (int g = 0; g < frames; ++g) {
      out.root_positions[g] = clip.root_positions[0];
      for (int j = 0; j < joints; ++j) {
        out.rotations[static_cast<size_t>(g) * joints + j] = clip.rotations[j];
        if (clip.has_translations()) {
          out.translations[static_cast<size_t>(g) * joints + j] = clip.translations[j];
        }
      }
    }
    return out;
  }

  std::vector<double> times(source_frames);
  for (int f = 0; f < source_frames; ++f) times[f] = f / clip.fps;
  std::vector<glm::dvec3> points(source_frames);
  auto fit_positions = [&](const std::vector<glm::vec3>& values, int joint, int stride,
                           glm::vec3* dst) -> Status {
    for (int f = 0; f < source_frames; ++f) {
      points[f] = glm::dvec3(values[static_cast<size_t>(f) * stride + joint]);
    }
    auto spline = PositionSpline::Fit(times, points, {});
    if (!spline.ok()) return spline.status();
    for (int g = 0; g < frames; ++g)
      dst[static_cast<size_t>(g) * stride] = glm::vec3(spline->Evaluate(at[g]));
    return Status::Ok();
  };
  MOTIONKB_RETURN_IF_ERROR(fit_positions(clip.root_positions, 0, 1, out.root_positions.data()));
  if (clip.has_translations()) {
    for (int j = 1; j < joints; ++j) {
      MOTIONKB_RETURN_IF_ERROR(
          fit_positions(clip.translations, j, joints, out.translations.data() + j));
    }
  }

  std::vector<glm::dquat> rotations(source_frames);
  for (int j = 0; j < joints; ++j) {
    for (int f = 0; f < source_frames; ++f) {
      rotations[f] = glm::dquat(clip.rotations[static_cast<size_t>(f) * joints + j]);
      if (f > 0 && glm::dot(rotations[f], rotations[f - 1]) < 0.0) rotations[f] = -rotations[f];
    }
    auto spline = RotationSpline::Fit(times, rotations, {});
    glm::dquat previous = rotations[0];
    for (int g = 0; g < frames; ++g) {
      glm::dquat q =
          spline.ok() ? spline->Evaluate(at[g]) : SlerpFrames(rotations, clip.fps, at[g]);
      if (glm::dot(q, previous) < 0.0) q = -q;
      previous = q;
      out.rotations[static_cast<size_t>(g) * joints + j] = glm::quat(glm::normalize(q));
    }
  }
  return out;
}

}  // namespace motionkb
