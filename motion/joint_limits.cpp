#include "motion/joint_limits.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "base/angles.h"

namespace motionkb {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
// |cos(middle angle)| below this: the first and last axes line up (gimbal lock) and only their
// sum or difference is defined, so the split between them is chosen to fit the limits.
constexpr double kLockCosine = 1e-3;

// How far `angle` lies outside [lo, hi], radians.
double Excess(double angle, double lo, double hi) {
  return std::max({0.0, lo - angle, angle - hi});
}

// The representative of angle + 2 pi k closest to [lo, hi] (inside it when one is).
double Wrap(double angle, double lo, double hi) {
  const double mid = 0.5 * (lo + hi);
  double best = angle + kTwoPi * std::round((mid - angle) / kTwoPi);
  double best_excess = Excess(best, lo, hi);
  for (int k = -1; k <= 1; k += 2) {
    const double candidate = best + k * kTwoPi;
    const double e = Excess(candidate, lo, hi);
    if (e < best_excess) {
      best = candidate;
      best_excess = e;
    }
  }
  return best;
}

struct Decomposition {
  std::array<double, 3> angles{};
  double total_excess = 0.0;
};

Decomposition Fit(const std::array<double, 3>& raw, const JointLimits& limits) {
  Decomposition d;
  for (int i = 0; i < 3; ++i) {
    d.angles[i] = Wrap(raw[i], limits.min[i], limits.max[i]);
    d.total_excess += Excess(d.angles[i], limits.min[i], limits.max[i]);
  }
  return d;
}

double QuatDistance(const glm::dquat& a, const glm::dquat& b) {
  return 1.0 - std::abs(glm::dot(a, b));
}

// The Euler angles of q in the limits' order that lie closest to the limits: of the two
// decompositions (a, b, c) and (a + pi, pi - b, c + pi), each angle wrapped by whole turns
// toward its range, and near gimbal lock the free split between the first and last angle.
Decomposition Decompose(const glm::quat& q, const JointLimits& limits) {
  const glm::vec3 e = EulerFromQuat(limits.order, q);
  const std::array<double, 3> first = {e[0], e[1], e[2]};
  const std::array<double, 3> second = {e[0] + kPi, kPi - e[1], e[2] + kPi};
  Decomposition best = Fit(first, limits);
  const Decomposition other = Fit(second, limits);
  if (other.total_excess < best.total_excess) best = other;
  if (best.total_excess == 0.0 || std::abs(std::cos(e[1])) > kLockCosine) return best;

  // Gimbal lock: q depends on a + s c for a sign s; find s, then try splits of the combined
  // angle that put the last angle at its bounds or keep the first at its bounds.
  const glm::dquat target(q);
  const double b = e[1];
  double sign = 1.0;
  {
    const double probe = 0.5;
    const glm::dquat plus(QuatFromEuler(limits.order, glm::vec3(e[0] - probe, b, probe)));
    const glm::dquat minus(QuatFromEuler(limits.order, glm::vec3(e[0] + probe, b, probe)));
    sign = QuatDistance(plus, target) <= QuatDistance(minus, target) ? 1.0 : -1.0;
  }
  const double combined = e[0] + sign * e[2];  // a + s c
  const std::array<double, 3> lastc = {e[2], limits.min[2], limits.max[2]};
  std::array<double, 8> candidates{};
  int count = 0;
  for (double c : lastc) candidates[count++] = c;
  for (double a : {static_cast<double>(limits.min[0]), static_cast<double>(limits.max[0])}) {
    candidates[count++] = (combined - a) * sign;
  }
  candidates[count++] =
      std::clamp(0.0, static_cast<double>(limits.min[2]), static_cast<double>(limits.max[2]));
  for (int i = 0; i < count; ++i) {
    const double c = candidates[i];
    const double a = combined - sign * c;
    const Decomposition d = Fit({a, b, c}, limits);
    // Accept only splits that still reproduce q (float precision of the Euler round trip).
    const glm::dquat back(QuatFromEuler(limits.order, glm::vec3(a, b, c)));
    if (d.total_excess < best.total_excess && QuatDistance(back, target) < 1e-6) best = d;
  }
  return best;
}

char AxisLetter(EulerOrder order, int axis) { return "xyz"[EulerAxis(order, axis)]; }

// Radians as degrees with one decimal, for messages.
std::string DegreesText(double radians) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", radians * 180.0 / kPi);
  return text;
}

// Every (joint, frame) of the clip through `visit(joint, frame, decomposition, limits)`,
// frame-major, for joints with limits.
template <class Visit>
void ForEachLimited(const Skeleton& skeleton, const Clip& clip, Visit visit) {
  const int joints = std::min(skeleton.joint_count(), clip.joint_count);
  for (int f = 0; f < clip.frame_count(); ++f) {
    for (int j = 0; j < joints; ++j) {
      const auto& limits = skeleton.joints[j].limits;
      if (!limits) continue;
      visit(j, f, *limits);
    }
  }
}

}  // namespace

const char* LimitPolicyName(LimitPolicy policy) {
  switch (policy) {
    case LimitPolicy::kReport:
      return "report";
    case LimitPolicy::kClamp:
      return "clamp";
    case LimitPolicy::kReject:
      return "reject";
  }
  return "report";
}

Result<LimitPolicy> ParseLimitPolicy(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (LimitPolicy policy : {LimitPolicy::kReport, LimitPolicy::kClamp, LimitPolicy::kReject}) {
    if (lower == LimitPolicyName(policy)) return policy;
  }
  return Status::InvalidArgument("limit policy '" + std::string(text) +
                                 "' is not one of report, clamp, reject");
}

LimitReport CheckJointLimits(const Skeleton& skeleton, const Clip& clip, int max_listed) {
  LimitReport report;
  ForEachLimited(skeleton, clip, [&](int j, int f, const JointLimits& limits) {
    const glm::quat& q = clip.rotations[static_cast<size_t>(f) * clip.joint_count + j];
    const Decomposition d = Decompose(q, limits);
    if (d.total_excess == 0.0) return;
    for (int axis = 0; axis < 3; ++axis) {
      const double excess = Excess(d.angles[axis], limits.min[axis], limits.max[axis]);
      if (excess <= kLimitTolerance) continue;
      ++report.violations;
      report.worst_excess = std::max(report.worst_excess, static_cast<float>(excess));
      if (static_cast<int>(report.listed.size()) < max_listed) {
        report.listed.push_back(
            {j, f, axis, static_cast<float>(d.angles[axis]), limits.min[axis], limits.max[axis]});
      }
    }
  });
  return report;
}

std::string DescribeViolation(const Skeleton& skeleton, const LimitViolation& violation) {
  const bool known = violation.joint >= 0 && violation.joint < skeleton.joint_count();
  const std::string name =
      known ? skeleton.joints[violation.joint].name : "#" + std::to_string(violation.joint);
  char axis = '?';
  if (known && skeleton.joints[violation.joint].limits && violation.axis >= 0 &&
      violation.axis < 3) {
    axis = AxisLetter(skeleton.joints[violation.joint].limits->order, violation.axis);
  }
  return "joint '" + name + "' frame " + std::to_string(violation.frame) + ": " + axis + " angle " +
         DegreesText(violation.angle) + " deg outside " + DegreesText(violation.min) + ".." +
         DegreesText(violation.max) + " deg";
}

Status ApplyLimitPolicy(LimitPolicy policy, const Skeleton& skeleton, Clip* clip,
                        LimitReport* report) {
  LimitReport local;
  LimitReport& out = report != nullptr ? *report : local;
  out = CheckJointLimits(skeleton, *clip);
  if (out.ok()) return Status::Ok();
  switch (policy) {
    case LimitPolicy::kReport:
      return Status::Ok();
    case LimitPolicy::kReject:
      return Status::InvalidArgument("clip '" + clip->name + "' leaves its joint limits: " +
                                     DescribeViolation(skeleton, out.listed.front()) + " (" +
                                     std::to_string(out.violations) + " violations in all)");
    case LimitPolicy::kClamp:
      break;
  }
  // Clamp: only rotations with an angle out of range are rewritten, from their clamped angles.
  ForEachLimited(skeleton, *clip, [&](int j, int f, const JointLimits& limits) {
    glm::quat& q = clip->rotations[static_cast<size_t>(f) * clip->joint_count + j];
    const Decomposition d = Decompose(q, limits);
    bool outside = false;
    glm::vec3 clamped;
    for (int axis = 0; axis < 3; ++axis) {
      outside =
          outside || Excess(d.angles[axis], limits.min[axis], limits.max[axis]) > kLimitTolerance;
      clamped[axis] =
          static_cast<float>(std::clamp(d.angles[axis], static_cast<double>(limits.min[axis]),
                                        static_cast<double>(limits.max[axis])));
    }
    if (!outside) return;
    glm::quat fixed = glm::normalize(QuatFromEuler(limits.order, clamped));
    if (glm::dot(fixed, q) < 0.0f) fixed = -fixed;  // keep the clip's hemisphere
    q = fixed;
  });
  return Status::Ok();
}

}  // namespace motionkb
