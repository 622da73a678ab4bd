#include "query/retime.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "motion/bspline.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/rotation_spline.h"
#include "query/foot_planting.h"

namespace motionkb {
namespace {

// Spherical interpolation between frames, for a joint the rotation spline cannot fit.
glm::dquat SlerpFrames(const std::vector<glm::dquat>& frames, double fps, double t) {
  const double x = std::clamp(t * fps, 0.0, static_cast<double>(frames.size() - 1));
  const size_t f = std::min(static_cast<size_t>(x), frames.size() - 2);
  return glm::slerp(frames[f], frames[f + 1], x - static_cast<double>(f));
}

// Plants `out`'s feet on the source's contacts, frames scaled by `scale` (output frames per
// source frame): the planted point of output frame g follows the source's at frame g / scale,
// linearly interpolated between source frames. Over PlantOptions::ramp_frames on either side
// of a contact the target fades from that to where `out` has the point, so that an output
// frame that lands on a source frame keeps showing it there too.
Status ReplantContacts(const Clip& clip, const Skeleton& skeleton, double scale, Clip* out) {
  const SkeletonFeet feet = DetectFeet(skeleton);
  if (!feet.found()) return Status::Ok();
  ClipAnalysis analysis;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, clip, feet, AnalysisOptions{}, &analysis));
  if (analysis.contacts.empty()) return Status::Ok();
  const int joints = clip.joint_count;
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * joints);
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(skeleton, clip, world));
  std::vector<JointTransform> out_world(static_cast<size_t>(out->frame_count()) * joints);
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(skeleton, *out, out_world));
  auto floor_of = [&](const std::vector<JointTransform>& w, int f, int joint) {
    const glm::vec3& p = w[static_cast<size_t>(f) * joints + joint].position;
    return glm::vec2(p.x, p.z);
  };
  const int source_last = clip.frame_count() - 1;
  // The source's floor position of `joint` at fractional frame x.
  auto source_at = [&](double x, int joint) {
    x = std::clamp(x, 0.0, static_cast<double>(source_last));
    const int f = std::min(static_cast<int>(x), std::max(source_last - 1, 0));
    if (f + 1 > source_last) return floor_of(world, f, joint);
    return glm::mix(floor_of(world, f, joint), floor_of(world, f + 1, joint),
                    static_cast<float>(x - f));
  };
  PlantOptions options;
  const int ramp = options.ramp_frames;
  options.ramp_frames = 0;  // the fades are in the targets
  const int last_out = out->frame_count() - 1;
  // Each contact's frames in the output, [first, last] (empty when last < first).
  const size_t count = analysis.contacts.size();
  std::vector<int> firsts(count), lasts(count);
  for (size_t i = 0; i < count; ++i) {
    firsts[i] = static_cast<int>(std::ceil(analysis.contacts[i].first * scale - 1e-9));
    lasts[i] =
        std::min(static_cast<int>(std::floor(analysis.contacts[i].last * scale + 1e-9)), last_out);
  }
  std::vector<PlantContact> contacts;
  for (size_t i = 0; i < count; ++i) {
    const FootContact& c = analysis.contacts[i];
    const int first = firsts[i], last = lasts[i];
    if (last < first) continue;
    const LegJoints& leg = c.foot == Side::kLeft ? feet.left : feet.right;
    const int lift = ContactHeelLift(skeleton, leg, world, c.first, c.last, options.heel_lift);
    // The fades stop short of halfway to the same foot's neighbouring contacts.
    int before = std::max(first - ramp, 0), after = std::min(last + ramp, last_out);
    for (size_t k = 0; k < count; ++k) {
      if (k == i || analysis.contacts[k].foot != c.foot || lasts[k] < firsts[k]) continue;
      if (lasts[k] < first) before = std::max(before, (lasts[k] + first) / 2 + 1);
      if (firsts[k] > last) after = std::min(after, (firsts[k] + last + 1) / 2 - 1);
    }
    PlantContact plant;
    plant.foot = c.foot;
    plant.first = std::min(before, first);
    plant.last = std::max(after, last);
    plant.toe_from = plant.last + 1;
    for (int g = plant.first; g <= plant.last; ++g) {
      const double x = g / scale;
      const double inside =
          std::clamp(x, static_cast<double>(c.first), static_cast<double>(c.last));
      const bool toe = leg.toe >= 0 && inside >= lift - 1e-9;
      if (toe) plant.toe_from = std::min(plant.toe_from, g);
      const int joint = toe ? leg.toe : leg.foot;
      const int outside = g < first ? first - g : g > last ? g - last : 0;
      const float k = 1.0f - static_cast<float>(outside) / static_cast<float>(ramp + 1);
      plant.targets.push_back(glm::mix(floor_of(out_world, g, joint), source_at(x, joint), k));
    }
    contacts.push_back(std::move(plant));
  }
  return PlantFeet(skeleton, feet, contacts, options, out);
}

}  // namespace

Result<Clip> RetimeClip(const Clip& clip, const Skeleton& skeleton, double new_duration,
                        const RetimeOptions& options) {
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  if (!(new_duration > 0.0) || !std::isfinite(new_duration)) {
    return Status::InvalidArgument("retime '" + clip.name + "': new duration " +
                                   std::to_string(new_duration) + " s is not positive");
  }
  MOTIONKB_RETURN_IF_ERROR(options.limits.CheckFrames(
      new_duration * clip.fps + 1.0, clip.joint_count, "retime '" + clip.name + "': duration"));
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
  if (options.plant_feet && frames > 1) {
    MOTIONKB_RETURN_IF_ERROR(ReplantContacts(
        clip, skeleton, static_cast<double>(frames - 1) / (source_frames - 1), &out));
  }
  return out;
}

}  // namespace motionkb
