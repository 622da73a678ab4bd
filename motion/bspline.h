#pragma once
// Interpolating cubic B-splines through keys at arbitrary (non-uniform) times: the basis and
// positions in R^3 here, rotations on the unit quaternion sphere in motion/rotation_spline.h.
// docs/authoring.md specifies the construction, its continuity and tolerances.
//
// Both kinds share one knot vector built from the key times: clamped (natural end conditions,
// the value held constant outside the keys' range) or periodic (period `period`, keys in
// [t0, t0 + period)). Evaluation does not allocate; fitting allocates once per curve.
// Thread safety: a fitted curve is immutable; evaluate it from any number of threads.

#include <array>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "base/status.h"

namespace motionkb {

// Keys closer in time than this are "at the same time" (seconds).
inline constexpr double kMinKeySpacing = 1e-9;
struct SplineEnds {
  bool periodic = false;  // a cycle: period > 0 and every key time in [t0, t0 + period)
  double period = 0.0;    // seconds
};

// The knots and basis of a cubic B-spline whose knots are the key times.
class BSplineBasis {
 public:
  // kInvalidArgument naming the key index when times are not finite, not ascending by more than
  // kMinKeySpacing, or (periodic) do not fit in one period. At least one key.
  static Result<BSplineBasis> Make(std::span<const double> times, const SplineEnds& ends);

  int key_count() const { return key_count_; }
  // Control points: key_count + 2 when clamped, key_count when periodic (1 for a single key).
  int control_count() const { return control_count_; }
  bool periodic() const { return periodic_; }
  double period() const { return period_; }
  double first_time() const { return first_time_; }
  double last_time() const { return last_time_; }
  // The Greville abscissa of a control point (the mean of its three inner knots): the control
  // points P_j = a + b * Greville(j) give the straight line a + b t.
  double Greville(int control) const;

  // The four basis functions that are non-zero at t: weights[k] belongs to control point
  // first + k (indices modulo control_count when periodic). t is clamped into
  // [first_time, last_time] (clamped) or wrapped into [first_time, first_time + period).
  // Returns `first`, the index of the first of the four. Needs key_count >= 2.
  int Evaluate(double t, std::array<double, 4>& weights) const;
  // The same, with the first and second derivatives of the basis functions.
  int EvaluateDerivatives(double t, std::array<std::array<double, 4>, 3>& ders) const;

  // Solves for control points: the curve passes through `keys` (key_count values) and, when
  // clamped, its second derivative at the first and last key is start_rhs and end_rhs
  // (0 for a natural spline). `controls` receives control_count values.
  void Solve(std::span<const glm::dvec3> keys, const glm::dvec3& start_rhs,
             const glm::dvec3& end_rhs, std::span<glm::dvec3> controls) const;

 private:
  int Span(double t, double* wrapped) const;
  double KnotAt(int i) const;  // periodic knots continue the key times by whole periods

  int key_count_ = 0;
  int control_count_ = 0;
  bool periodic_ = false;
  double period_ = 0.0;
  double first_time_ = 0.0;
  double last_time_ = 0.0;
  std::vector<double> knots_;  // clamped: t0 x4, t1..t(n-2), t(n-1) x4; periodic: t0..t(n-1)
  // The interpolation system, tridiagonal (cyclic when periodic): row r reads
  // sub[r] * x[r-1] + diag[r] * x[r] + super[r] * x[r+1].
  std::vector<double> sub_, diag_, super_;
};

// A C2 cubic B-spline through position keys (natural ends when clamped). Periodic curves may
// drift: value(t + period) = value(t) + drift (the spline is fitted to key - drift * t / period).
class PositionSpline {
 public:
  // Errors as BSplineBasis::Make; values.size() must equal times.size().
  static Result<PositionSpline> Fit(std::span<const double> times,
                                    std::span<const glm::dvec3> values, const SplineEnds& ends,
                                    const glm::dvec3& drift = glm::dvec3(0.0));
  glm::dvec3 Evaluate(double t) const;
  const BSplineBasis& basis() const { return basis_; }

 private:
  BSplineBasis basis_;
  std::vector<glm::dvec3> controls_;
  glm::dvec3 drift_{0.0};
  glm::dvec3 constant_{0.0};  // the single key's value
};

}  // namespace motionkb
