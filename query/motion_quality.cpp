#include "query/motion_quality.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "db/forward_kinematics.h"
#include "db/motion_carrier.h"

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

}  // namespace motionkb
