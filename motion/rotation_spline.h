#pragma once
// Rotation keys through a unit quaternion curve: the cumulative B-spline quaternion curve of
// Kim, Kim & Shin 1995 over the knots of motion/bspline.h's BSplineBasis. docs/authoring.md,
// "Rotations", specifies it. A fitted curve is immutable; evaluate it from any number of threads.

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "base/angles.h"
#include "base/status.h"
#include "motion/bspline.h"

namespace motionkb {

// The rotation fit iterates until every key is hit within this many radians.
inline constexpr double kRotationFitTolerance = 1e-7;
// Consecutive rotation keys further apart than this (radians, 179.9 degrees) are refused: the
// curve turns the shorter way between keys, and this close to a half turn which way is shorter
// is not something an author can see.
inline constexpr double kMaxKeyStep = 179.9 * kPi / 180.0;

// A unit quaternion curve, C2 (so angular velocity and acceleration are continuous), through
// rotation keys: q(t) = c[a] * exp(B~1(t) w[a+1]) * exp(B~2(t) w[a+2]) * exp(B~3(t) w[a+3]) with
// w[j] a log of c[j-1]^-1 c[j] and B~ the cumulative basis. The control quaternions c are solved
// iteratively so that the curve passes through every key within kRotationFitTolerance; the
// steps w[j] are followed continuously, so they may exceed half a turn (keys far apart).
// Keys may come in either hemisphere; q and -q are the same rotation. Between consecutive keys
// the curve turns the shorter way (docs/authoring.md, "Rotations").
class RotationSpline {
 public:
  // Errors as BSplineBasis::Make, plus kInvalidArgument when a key is not finite or zero, when
  // two consecutive keys (periodic: also the last and the first) are more than kMaxKeyStep
  // apart, or when the fit does not converge, naming the pair of keys and their angle.
  static Result<RotationSpline> Fit(std::span<const double> times,
                                    std::span<const glm::dquat> values, const SplineEnds& ends);
  // Unit length. Consecutive samples of one curve may differ in sign only across the seam of a
  // periodic curve; callers that need one hemisphere align each sample to the previous one.
  glm::dquat Evaluate(double t) const;
  const BSplineBasis& basis() const { return basis_; }
  int iterations() const { return iterations_; }  // of the fit, for tests

 private:
  BSplineBasis basis_;
  std::vector<glm::dquat> controls_;
  std::vector<glm::dvec3> omega_axis_;       // [j]: unit axis of w[j] (w[0] wraps when periodic)
  std::vector<double> omega_angle_;          // [j]: |w[j]|, half the step's rotation angle
  glm::dquat constant_{1.0, 0.0, 0.0, 0.0};  // the single key's value
  int iterations_ = 0;
};

// log and exp of unit quaternions as 3-vectors: q = (cos|v|, sin|v| v/|v|), so |v| is half the
// rotation angle. QuatLog takes the shorter arc (it treats q and -q alike).
glm::dvec3 QuatLog(const glm::dquat& q);
glm::dquat QuatExp(const glm::dvec3& v);

}  // namespace motionkb
