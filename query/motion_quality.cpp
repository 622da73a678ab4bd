#include "query/motion_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <string>
#include <utility>

#include "base/angles.h"
#include "motion/forward_kinematics.h"
#include "motion/motion_carrier.h"

namespace motionkb {
namespace {

bool Finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool Finite(const glm::quat& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}

float Horizontal(const glm::vec3& a, const glm::vec3& b) {
  const float dx = a.x - b.x, dz = a.z - b.z;
  return std::sqrt(dx * dx + dz * dz);
}

}  // namespace

Result<SkateReport> MeasureFootSkate(const Skeleton& skeleton, const Clip& clip,
                                     const SkeletonFeet& feet, const ClipAnalysis& analysis,
                                     int first, int last) {
  if (!feet.found()) {
    return Status::InvalidArgument("skeleton '" + skeleton.name + "' has no feet: " + feet.note);
  }
  if (analysis.frame_count != clip.frame_count()) {
    return Status::InvalidArgument("the analysis has " + std::to_string(analysis.frame_count) +
                                   " frames but clip '" + clip.name + "' has " +
                                   std::to_string(clip.frame_count()));
  }
  if (last < 0) last = clip.frame_count() - 1;
  first = std::max(first, 0);
  last = std::min(last, clip.frame_count() - 1);
  const int joints = skeleton.joint_count();
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * joints);
  MOTIONKB_RETURN_IF_ERROR(ComputeWorldPoses(skeleton, clip, world));
  auto position = [&](int frame, int joint) {
    return world[static_cast<size_t>(frame) * joints + joint].position;
  };
  SkateReport report;
  for (const FootContact& contact : analysis.contacts) {
    const int from = std::max(contact.first, first);
    const int to = std::min(contact.last, last);
    if (from > to) continue;
    const LegJoints& leg = contact.foot == Side::kLeft ? feet.left : feet.right;
    double cm = 0.0;
    for (int f = from + 1; f <= to; ++f) {
      float step = Horizontal(position(f, leg.foot), position(f - 1, leg.foot));
      if (leg.toe >= 0)
        step = std::min(step, Horizontal(position(f, leg.toe), position(f - 1, leg.toe)));
      cm += 100.0 * step;
    }
    report.per_contact.push_back({contact.foot, contact.first, contact.last, cm});
  }
  report.contacts = static_cast<int>(report.per_contact.size());
  if (report.contacts > 0) {
    std::vector<double> values;
    for (const ContactSkate& c : report.per_contact) values.push_back(c.cm);
    std::sort(values.begin(), values.end());
    double sum = 0.0;
    for (double v : values) sum += v;
    report.mean_cm = sum / values.size();
    report.max_cm = values.back();
    const size_t rank = static_cast<size_t>(std::ceil(0.95 * values.size()));
    report.p95_cm = values[std::clamp<size_t>(rank, 1, values.size()) - 1];
  }
  return report;
}

ContinuityReport MeasureContinuity(const Skeleton& skeleton, const Clip& clip) {
  ContinuityReport report;
  const int joints = clip.joint_count;
  const int frames = clip.frame_count();
  for (int f = 0; f < frames && report.finite; ++f) {
    bool ok = Finite(clip.root_positions[f]);
    for (int j = 0; j < joints && ok; ++j) {
      const size_t k = static_cast<size_t>(f) * joints + j;
      ok = k < clip.rotations.size() && Finite(clip.rotations[k]) &&
           (!clip.has_translations() ||
            (k < clip.translations.size() && Finite(clip.translations[k])));
    }
    if (!ok) {
      report.finite = false;
      report.first_non_finite = f;
    }
  }
  const int checked = report.finite ? frames : report.first_non_finite;
  // A static joint 0 would report no step however the body jumps: measure the carrier.
  if (report.finite && joints == skeleton.joint_count()) {
    report.root_step_joint = FindMotionCarrier(skeleton, clip, DetectFeet(skeleton).pelvis);
  }
  glm::vec3 previous_root(0.0f);
  for (int f = 0; f < checked; ++f) {
    const glm::vec3 root = report.root_step_joint == 0
                               ? clip.root_positions[f]
                               : CarrierWorld(skeleton, clip, f, report.root_step_joint).position;
    if (f > 0) {
      report.max_root_step_m =
          std::max(report.max_root_step_m, static_cast<double>(glm::distance(root, previous_root)));
    }
    previous_root = root;
    if (f == 0) continue;
    for (int j = 0; j < joints; ++j) {
      const glm::quat& p = clip.rotations[static_cast<size_t>(f - 1) * joints + j];
      const glm::quat& q = clip.rotations[static_cast<size_t>(f) * joints + j];
      const double d = static_cast<double>(p.w) * q.w + static_cast<double>(p.x) * q.x +
                       static_cast<double>(p.y) * q.y + static_cast<double>(p.z) * q.z;
      if (d < 0.0) ++report.sign_flips;
      // Shortest-arc angle: 2 atan2(|vec(p* q)|, |w(p* q)|), robust near 0.
      const glm::dquat r = glm::conjugate(glm::dquat(p)) * glm::dquat(q);
      const double angle =
          2.0 * std::atan2(std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z), std::abs(r.w));
      if (angle > report.max_step_rad) {
        report.max_step_rad = angle;
        report.max_step_joint = j;
        report.max_step_frame = f;
      }
    }
  }
  if (report.finite && joints == skeleton.joint_count()) {
    report.limits = CheckJointLimits(skeleton, clip);
  }
  return report;
}

Result<MotionQuality> MeasureMotionQuality(const Skeleton& skeleton, const Clip& clip) {
  const size_t cells = static_cast<size_t>(clip.frame_count()) * clip.joint_count;
  if (clip.joint_count != skeleton.joint_count() || clip.frame_count() == 0 ||
      clip.rotations.size() != cells ||
      (clip.has_translations() && clip.translations.size() != cells)) {
    // The shape is wrong: Validate says how (values are not judged here).
    MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
    return Status::InvalidArgument("clip '" + clip.name + "' does not fit its skeleton");
  }
  MotionQuality quality;
  quality.continuity = MeasureContinuity(skeleton, clip);
  if (!quality.continuity.finite) {
    quality.note = "frame " + std::to_string(quality.continuity.first_non_finite) +
                   " has values that are not finite; skate not measured";
    return quality;
  }
  const SkeletonFeet feet = DetectFeet(skeleton);
  if (!feet.found()) {
    quality.note = feet.note;
    return quality;
  }
  ClipAnalysis analysis;
  MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, clip, feet, AnalysisOptions{}, &analysis));
  auto skate = MeasureFootSkate(skeleton, clip, feet, analysis);
  if (!skate.ok()) return skate.status();
  quality.has_feet = true;
  quality.skate = std::move(skate).value();
  return quality;
}

namespace {

// Shortest-arc angle between two unit quaternions, robust near 0.
double StepAngle(const glm::quat& p, const glm::quat& q) {
  const glm::dquat r = glm::conjugate(glm::dquat(p)) * glm::dquat(q);
  return 2.0 * std::atan2(std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z), std::abs(r.w));
}

// Radians as degrees with one decimal, for warnings.
std::string DegreesText(double rad) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", Degrees(rad));
  return text;
}

}  // namespace

Result<FacingTravelReport> MeasureFacingTravel(const Skeleton& skeleton, const Clip& clip,
                                               const SkeletonFeet& feet, int first, int last) {
  if (!feet.found()) {
    return Status::InvalidArgument("skeleton '" + skeleton.name + "' has no feet: " + feet.note);
  }
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  TrackBuffers buffers;
  MOTIONKB_RETURN_IF_ERROR(ExtractTracks(skeleton, clip, feet, &buffers));
  const GaitTracks& t = buffers.tracks;
  const int n = clip.frame_count();
  if (last < 0) last = n - 1;
  first = std::max(first, 0);
  last = std::min(last, n - 1);
  FacingTravelReport report;
  std::vector<double> facing(n);
  for (int f = 0; f < n; ++f) {
    const glm::vec3 across = t.left_hip[f] - t.right_hip[f];
    facing[f] = std::atan2(-static_cast<double>(across.z), static_cast<double>(across.x));
  }
  const int half =
      std::max(1, static_cast<int>(std::lround(0.5 * kTravelWindowSeconds * clip.fps)));
  const double min_speed = AnalysisOptions{}.min_travel_speed * t.leg_length;
  std::vector<std::pair<double, int>> off;  // |facing - travel|, frame
  for (int f = first; f <= last; ++f) {
    if (f > first) {
      const double step = std::abs(WrapAngle(facing[f] - facing[f - 1]));
      if (step > report.max_facing_step_rad) {
        report.max_facing_step_rad = step;
        report.max_facing_step_frame = f;
      }
    }
    const int a = std::max(0, f - half), b = std::min(n - 1, f + half);
    if (b <= a) continue;
    const double dx = static_cast<double>(t.pelvis[b].x) - t.pelvis[a].x;
    const double dz = static_cast<double>(t.pelvis[b].z) - t.pelvis[a].z;
    if (std::hypot(dx, dz) < min_speed * (b - a) / clip.fps) continue;
    off.emplace_back(std::abs(WrapAngle(std::atan2(dx, dz) - facing[f])), f);
  }
  report.frames = static_cast<int>(off.size());
  if (!off.empty()) {
    std::sort(off.begin(), off.end());
    report.median_rad = off[off.size() / 2].first;
    const size_t rank = static_cast<size_t>(std::ceil(0.95 * off.size()));
    report.p95_rad = off[std::clamp<size_t>(rank, 1, off.size()) - 1].first;
    report.max_rad = off.back().first;
    report.max_frame = off.back().second;
  }
  return report;
}

std::vector<double> MaxJointSteps(const Clip& clip, int first, int last) {
  const int joints = clip.joint_count;
  std::vector<double> steps(std::max(joints, 0), 0.0);
  if (last < 0) last = clip.frame_count() - 1;
  first = std::max(first, 0);
  last = std::min(last, clip.frame_count() - 1);
  for (int f = first + 1; f <= last; ++f) {
    for (int j = 0; j < joints; ++j) {
      steps[j] =
          std::max(steps[j], StepAngle(clip.rotations[static_cast<size_t>(f - 1) * joints + j],
                                       clip.rotations[static_cast<size_t>(f) * joints + j]));
    }
  }
  return steps;
}

Result<BodyMotion> MeasureBodyMotion(const Skeleton& skeleton, const Clip& clip,
                                     const SkeletonFeet& feet, int first, int last) {
  BodyMotion out;
  out.fps = clip.fps;
  auto facing = MeasureFacingTravel(skeleton, clip, feet, first, last);
  if (!facing.ok()) return facing.status();
  out.facing = *facing;
  out.joint_steps = MaxJointSteps(clip, first, last);
  return out;
}

Result<AgainstSources> CompareToSources(const Skeleton& skeleton, const BodyMotion& result,
                                        std::span<const BodyMotion> sources,
                                        std::span<const double> weights) {
  if (sources.empty() || weights.size() != sources.size()) {
    return Status::InvalidArgument("a comparison needs sources and one weight for each");
  }
  if (!(result.fps > 0.0)) return Status::InvalidArgument("the result has no frame rate");
  const size_t joints = result.joint_steps.size();
  AgainstSources out;
  out.result = result;
  out.sources_joint_steps.assign(joints, 0.0);
  double weight_sum = 0.0;
  for (size_t i = 0; i < sources.size(); ++i) {
    const BodyMotion& s = sources[i];
    if (s.joint_steps.size() != joints || !(s.fps > 0.0)) {
      return Status::InvalidArgument("source " + std::to_string(i) +
                                     " has another joint count or no frame rate");
    }
    // A step per frame at the source's rate, as a step per frame at the result's.
    const double rate = s.fps / result.fps;
    const double w = std::max(0.0, weights[i]);
    weight_sum += w;
    out.sources_facing_median_rad += w * s.facing.median_rad;
    out.sources_facing_max_rad = std::max(out.sources_facing_max_rad, s.facing.max_rad);
    out.sources_facing_step_rad =
        std::max(out.sources_facing_step_rad, s.facing.max_facing_step_rad * rate);
    for (size_t j = 0; j < joints; ++j) {
      out.sources_joint_steps[j] = std::max(out.sources_joint_steps[j], s.joint_steps[j] * rate);
    }
  }
  if (!(weight_sum > 0.0)) return Status::InvalidArgument("the source weights sum to 0");
  out.sources_facing_median_rad /= weight_sum;
  for (size_t j = 0; j < joints; ++j) {
    const double excess = result.joint_steps[j] - out.sources_joint_steps[j];
    if (out.worst_joint < 0 || excess > out.worst_joint_excess_rad) {
      out.worst_joint = static_cast<int>(j);
      out.worst_joint_excess_rad = excess;
    }
  }
  const FacingTravelReport& f = result.facing;
  if (f.frames > 0 && f.median_rad > out.sources_facing_median_rad + kFacingMarginRad) {
    out.warnings.push_back("the body faces " + DegreesText(f.median_rad) +
                           " deg off its path (median), its sources " +
                           DegreesText(out.sources_facing_median_rad));
  }
  if (f.frames > 0 && f.p95_rad > out.sources_facing_max_rad + kFacingMarginRad) {
    out.warnings.push_back("the body faces up to " + DegreesText(f.max_rad) +
                           " deg off its path (frame " + std::to_string(f.max_frame) + "; p95 " +
                           DegreesText(f.p95_rad) + "), its sources at most " +
                           DegreesText(out.sources_facing_max_rad));
  }
  if (f.max_facing_step_rad > out.sources_facing_step_rad + kStepMarginRad) {
    out.warnings.push_back("the body's facing turns " + DegreesText(f.max_facing_step_rad) +
                           " deg in one frame (frame " + std::to_string(f.max_facing_step_frame) +
                           "), its sources at most " + DegreesText(out.sources_facing_step_rad));
  }
  for (size_t j = 0; j < joints; ++j) {
    if (result.joint_steps[j] > out.sources_joint_steps[j] + kStepMarginRad) ++out.joints_over;
  }
  const int over = out.joints_over;
  if (over > 0) {
    const int j = out.worst_joint;
    const std::string name =
        j < skeleton.joint_count() ? skeleton.joints[j].name : "#" + std::to_string(j);
    out.warnings.push_back(std::to_string(over) + " joint" + (over == 1 ? "" : "s") +
                           " rotate more in one frame than their sources; the worst, " + name +
                           ", " + DegreesText(result.joint_steps[j]) + " deg against " +
                           DegreesText(out.sources_joint_steps[j]));
  }
  return out;
}

}  // namespace motionkb
