#include "motion/bspline.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace motionkb {
namespace {

constexpr int kDegree = 3;

// The kDegree + 1 non-zero basis functions at t in knot span s (knots[s] <= t < knots[s + 1]):
// Cox-de Boor recursion (The NURBS Book, A2.2).
void BasisFunctions(const double* knots, int s, double t, std::array<double, 4>& n) {
  std::array<double, 4> left{};
  std::array<double, 4> right{};
  n[0] = 1.0;
  for (int j = 1; j <= kDegree; ++j) {
    left[j] = t - knots[s + 1 - j];
    right[j] = knots[s + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double temp = n[r] / (right[r + 1] + left[j - r]);
      n[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    n[j] = saved;
  }
}

// Basis functions and their first and second derivatives (The NURBS Book, A2.3).
void BasisDerivatives(const double* knots, int s, double t,
                      std::array<std::array<double, 4>, 3>& ders) {
  constexpr int p = kDegree;
  constexpr int nd = 2;
  double ndu[p + 1][p + 1];
  double left[p + 1];
  double right[p + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - knots[s + 1 - j];
    right[j] = knots[s + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  double a[2][p + 1];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0;
    int s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= nd; ++k) {
      double d = 0.0;
      const int rk = r - k;
      const int pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= nd; ++k) {
    for (int j = 0; j <= p; ++j) ders[k][j] *= factor;
    factor *= (p - k);
  }
}

// Solves a tridiagonal system in place (Thomas algorithm): x holds the right-hand side on entry.
// B-spline collocation matrices are totally positive, so elimination without pivoting is stable.
template <class T>
void SolveTridiagonal(std::span<const double> sub, std::span<const double> diag,
                      std::span<const double> super, std::span<T> x, std::vector<double>& scratch) {
  const size_t n = x.size();
  scratch.assign(n, 0.0);
  double beta = diag[0];
  x[0] = x[0] / beta;
  for (size_t i = 1; i < n; ++i) {
    scratch[i] = super[i - 1] / beta;
    beta = diag[i] - sub[i] * scratch[i];
    x[i] = (x[i] - sub[i] * x[i - 1]) / beta;
  }
  for (size_t i = n - 1; i-- > 0;) x[i] -= scratch[i + 1] * x[i + 1];
}

}  // namespace

// ---------------------------------------------------------------- basis

Result<BSplineBasis> BSplineBasis::Make(std::span<const double> times, const SplineEnds& ends) {
  const int n = static_cast<int>(times.size());
  if (n == 0) return Status::InvalidArgument("a spline needs at least one key");
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(times[i])) {
      return Status::InvalidArgument("key " + std::to_string(i) + ": time is not finite");
    }
    if (i > 0 && !(times[i] > times[i - 1] + kMinKeySpacing)) {
      return Status::InvalidArgument("key " + std::to_string(i) + " at " +
                                     std::to_string(times[i]) + " s is " +
                                     (times[i] < times[i - 1] ? "before" : "at the same time as") +
                                     " key " + std::to_string(i - 1) + " (key times must ascend)");
    }
  }
  BSplineBasis basis;
  basis.key_count_ = n;
  basis.periodic_ = ends.periodic;
  basis.period_ = ends.period;
  basis.first_time_ = times[0];
  basis.last_time_ = times[n - 1];
  if (ends.periodic) {
    if (!(ends.period > 0.0) || !std::isfinite(ends.period)) {
      return Status::InvalidArgument("a periodic spline needs a positive period");
    }
    if (!(times[n - 1] < times[0] + ends.period - kMinKeySpacing)) {
      return Status::InvalidArgument("key " + std::to_string(n - 1) + " at " +
                                     std::to_string(times[n - 1]) +
                                     " s is not inside one period after key 0");
    }
    basis.control_count_ = n;
  } else {
    basis.control_count_ = n == 1 ? 1 : n + 2;
  }
  if (n == 1) return basis;

  // Knots: clamped t0 x4, t1 .. t(n-2), t(n-1) x4; periodic the key times continued by whole
  // periods, knots[3 + i] = t(i). Either way n + 6 of them and knots[3 + i] == t(i).
  basis.knots_.resize(n + 6);
  for (int j = 0; j < n + 6; ++j) {
    if (ends.periodic) {
      const int k = j - 3;
      const int cycle = k >= 0 ? k / n : -((-k + n - 1) / n);
      basis.knots_[j] = times[k - cycle * n] + cycle * ends.period;
    } else {
      basis.knots_[j] = times[std::clamp(j - 3, 0, n - 1)];
    }
  }

  // The interpolation system.
  const int m = basis.control_count_;
  basis.sub_.assign(m, 0.0);
  basis.diag_.assign(m, 0.0);
  basis.super_.assign(m, 0.0);
  std::array<double, 4> w{};
  if (ends.periodic) {
    // Row i: the curve at t(i) = w0 P[i] + w1 P[i+1] + w2 P[i+2]; unknowns are ordered
    // Q[r] = P[r + 1] so that the system is cyclic tridiagonal.
    for (int i = 0; i < n; ++i) {
      BasisFunctions(basis.knots_.data(), 3 + i, times[i], w);
      basis.sub_[i] = w[0];
      basis.diag_[i] = w[1];
      basis.super_[i] = w[2];
    }
  } else {
    std::array<std::array<double, 4>, 3> d{};
    // Row 0 and row n + 1: the end keys (clamped knots make the curve start at control 0).
    basis.diag_[0] = 1.0;
    basis.diag_[m - 1] = 1.0;
    // Row 1: second derivative at t0 (controls 0, 1, 2).
    BasisDerivatives(basis.knots_.data(), 3, times[0], d);
    basis.sub_[1] = d[2][0];
    basis.diag_[1] = d[2][1];
    basis.super_[1] = d[2][2];
    // Rows 2 .. n - 1: interior keys (controls i, i + 1, i + 2 for key i).
    for (int i = 1; i <= n - 2; ++i) {
      BasisFunctions(basis.knots_.data(), 3 + i, times[i], w);
      basis.sub_[i + 1] = w[0];
      basis.diag_[i + 1] = w[1];
      basis.super_[i + 1] = w[2];
    }
    // Row n: second derivative at t(n-1) (controls n - 1, n, n + 1) in the last span.
    BasisDerivatives(basis.knots_.data(), n + 1, times[n - 1], d);
    basis.sub_[n] = d[2][1];
    basis.diag_[n] = d[2][2];
    basis.super_[n] = d[2][3];
  }
  return basis;
}

int BSplineBasis::Span(double t, double* wrapped) const {
  const int n = key_count_;
  if (periodic_) {
    double u = first_time_ + std::fmod(t - first_time_, period_);
    if (u < first_time_) u += period_;
    if (u >= first_time_ + period_) u -= period_;
    if (!(u >= first_time_)) u = first_time_;  // NaN
    *wrapped = u;
    const auto it = std::upper_bound(knots_.begin() + 3, knots_.begin() + 3 + n, u);
    return std::clamp(static_cast<int>(it - knots_.begin()) - 1, 3, n + 2);
  }
  const double u = std::clamp(t, first_time_, last_time_);
  *wrapped = std::isnan(t) ? first_time_ : u;
  const auto it = std::upper_bound(knots_.begin() + 3, knots_.begin() + 2 + n, *wrapped);
  return std::clamp(static_cast<int>(it - knots_.begin()) - 1, 3, n + 1);
}

double BSplineBasis::Greville(int control) const {
  if (key_count_ == 1) return first_time_;
  return (knots_[control + 1] + knots_[control + 2] + knots_[control + 3]) / 3.0;
}

int BSplineBasis::Evaluate(double t, std::array<double, 4>& weights) const {
  double u = 0.0;
  const int s = Span(t, &u);
  BasisFunctions(knots_.data(), s, u, weights);
  return s - 3;
}

int BSplineBasis::EvaluateDerivatives(double t, std::array<std::array<double, 4>, 3>& ders) const {
  double u = 0.0;
  const int s = Span(t, &u);
  BasisDerivatives(knots_.data(), s, u, ders);
  return s - 3;
}

void BSplineBasis::Solve(std::span<const glm::dvec3> keys, const glm::dvec3& start_rhs,
                         const glm::dvec3& end_rhs, std::span<glm::dvec3> controls) const {
  const int n = key_count_;
  const int m = control_count_;
  std::vector<double> scratch;
  if (n == 1) {
    controls[0] = keys[0];
    return;
  }
  if (!periodic_) {
    controls[0] = keys[0];
    controls[1] = start_rhs;
    for (int i = 1; i <= n - 2; ++i) controls[i + 1] = keys[i];
    controls[n] = end_rhs;
    controls[n + 1] = keys[n - 1];
    SolveTridiagonal<glm::dvec3>(sub_, diag_, super_, controls, scratch);
    return;
  }
  std::vector<glm::dvec3> q(keys.begin(), keys.end());
  if (n == 2) {
    // Q[r-1] and Q[r+1] are the same unknown: a 2 x 2 system.
    const double a = diag_[0], b = sub_[0] + super_[0];
    const double c = sub_[1] + super_[1], d = diag_[1];
    const double det = a * d - b * c;
    const glm::dvec3 q0 = (d * q[0] - b * q[1]) / det;
    const glm::dvec3 q1 = (a * q[1] - c * q[0]) / det;
    q[0] = q0;
    q[1] = q1;
  } else {
    // Cyclic tridiagonal by Sherman-Morrison (Numerical Recipes' cyclic).
    const double alpha = super_[n - 1];  // row n - 1, column 0
    const double beta = sub_[0];         // row 0, column n - 1
    const double gamma = -diag_[0];
    std::vector<double> bb(diag_);
    bb[0] = diag_[0] - gamma;
    bb[n - 1] = diag_[n - 1] - alpha * beta / gamma;
    SolveTridiagonal<glm::dvec3>(sub_, bb, super_, q, scratch);
    std::vector<double> z(n, 0.0);
    z[0] = gamma;
    z[n - 1] = alpha;
    SolveTridiagonal<double>(sub_, bb, super_, z, scratch);
    const double denom = 1.0 + z[0] + beta * z[n - 1] / gamma;
    const glm::dvec3 fact = (q[0] + beta * q[n - 1] / gamma) / denom;
    for (int i = 0; i < n; ++i) q[i] -= fact * z[i];
  }
  for (int r = 0; r < m; ++r) controls[(r + 1) % n] = q[r];
}

// ---------------------------------------------------------------- positions

Result<PositionSpline> PositionSpline::Fit(std::span<const double> times,
                                           std::span<const glm::dvec3> values,
                                           const SplineEnds& ends, const glm::dvec3& drift) {
  if (values.size() != times.size()) {
    return Status::InvalidArgument("spline: " + std::to_string(values.size()) + " values for " +
                                   std::to_string(times.size()) + " key times");
  }
  for (size_t i = 0; i < values.size(); ++i) {
    const glm::dvec3& v = values[i];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
      return Status::InvalidArgument("key " + std::to_string(i) + ": position is not finite");
    }
  }
  auto basis = BSplineBasis::Make(times, ends);
  if (!basis.ok()) return basis.status();
  PositionSpline spline;
  spline.basis_ = std::move(basis).value();
  spline.drift_ = ends.periodic ? drift : glm::dvec3(0.0);
  const int n = spline.basis_.key_count();
  std::vector<glm::dvec3> keys(values.begin(), values.end());
  if (ends.periodic) {
    for (int i = 0; i < n; ++i) keys[i] -= spline.drift_ * (times[i] / ends.period);
  }
  if (n == 1) {
    spline.constant_ = keys[0];
    return spline;
  }
  spline.controls_.resize(spline.basis_.control_count());
  spline.basis_.Solve(keys, glm::dvec3(0.0), glm::dvec3(0.0), spline.controls_);
  return spline;
}

glm::dvec3 PositionSpline::Evaluate(double t) const {
  const glm::dvec3 drift = basis_.periodic() ? drift_ * (t / basis_.period()) : glm::dvec3(0.0);
  if (basis_.key_count() == 1) return constant_ + drift;
  std::array<double, 4> w{};
  const int first = basis_.Evaluate(t, w);
  const int m = basis_.control_count();
  glm::dvec3 sum(0.0);
  if (basis_.periodic()) {
    for (int k = 0; k < 4; ++k) sum += w[k] * controls_[(first + k) % m];
  } else {
    for (int k = 0; k < 4; ++k) sum += w[k] * controls_[first + k];
  }
  return sum + drift;
}

}  // namespace motionkb
