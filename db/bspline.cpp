#include "db/bspline.h"

#include <algorithm>
#include <cmath>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <string>

namespace motionkb {
namespace {

constexpr int kDegree = 3;
constexpr int kMaxFitIterations = 200;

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

glm::dvec3 QuatLog(const glm::dquat& q_in) {
  glm::dquat q = q_in;
  if (q.w < 0.0) q = -q;
  const glm::dvec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (s < 1e-12) return v;
  return v * (std::atan2(s, q.w) / s);
}

glm::dquat QuatExp(const glm::dvec3& v) {
  const double angle = glm::length(v);
  if (angle < 1e-12) return glm::normalize(glm::dquat(1.0, v.x, v.y, v.z));
  const double s = std::sin(angle) / angle;
  return {std::cos(angle), v.x * s, v.y * s, v.z * s};
}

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

// ---------------------------------------------------------------- rotations

namespace {

// The cumulative curve c[a] * prod_k exp(B~k w[a+k]) from explicit control quaternions.
glm::dquat EvaluateCumulative(const BSplineBasis& basis, std::span<const glm::dquat> controls,
                              double t) {
  std::array<double, 4> w{};
  const int first = basis.Evaluate(t, w);
  const int m = basis.control_count();
  auto at = [&](int j) -> const glm::dquat& { return controls[basis.periodic() ? j % m : j]; };
  glm::dquat q = at(first);
  double cumulative = w[1] + w[2] + w[3];
  for (int k = 1; k <= 3; ++k) {
    const glm::dvec3 omega = QuatLog(glm::conjugate(at(first + k - 1)) * at(first + k));
    q = q * QuatExp(cumulative * omega);
    cumulative -= w[k];
  }
  return glm::normalize(q);
}

// Brings each control into the hemisphere of the one before it, so that
// c[j-1] * exp(log(c[j-1]^-1 c[j])) is c[j] itself, not -c[j].
void AlignHemispheres(std::span<glm::dquat> q) {
  for (size_t j = 1; j < q.size(); ++j) {
    if (glm::dot(q[j], q[j - 1]) < 0.0) q[j] = -q[j];
  }
}

}  // namespace

namespace {

// Gaussian elimination with partial pivoting on a dense size x size system (row-major a).
// Used for the smallest periodic systems, where the cyclic block algorithm does not apply.
void SolveDense(std::vector<double>& a, std::vector<double>& b, int size) {
  for (int col = 0; col < size; ++col) {
    int pivot = col;
    for (int r = col + 1; r < size; ++r) {
      if (std::abs(a[r * size + col]) > std::abs(a[pivot * size + col])) pivot = r;
    }
    if (pivot != col) {
      for (int k = 0; k < size; ++k) std::swap(a[col * size + k], a[pivot * size + k]);
      std::swap(b[col], b[pivot]);
    }
    const double d = a[col * size + col];
    if (d == 0.0) continue;
    for (int r = col + 1; r < size; ++r) {
      const double f = a[r * size + col] / d;
      if (f == 0.0) continue;
      for (int k = col; k < size; ++k) a[r * size + k] -= f * a[col * size + k];
      b[r] -= f * b[col];
    }
  }
  for (int r = size - 1; r >= 0; --r) {
    double sum = b[r];
    for (int k = r + 1; k < size; ++k) sum -= a[r * size + k] * b[k];
    const double d = a[r * size + r];
    b[r] = d != 0.0 ? sum / d : 0.0;
  }
}

// Block tridiagonal (3 x 3 blocks) solve of rows [0, count): lower[r] x[r-1] + diag[r] x[r] +
// upper[r] x[r+1] = x[r] on entry. T is glm::dvec3 or glm::dmat3 (several right-hand sides).
template <class T>
void SolveBlockTridiagonal(const std::vector<glm::dmat3>& lower,
                           const std::vector<glm::dmat3>& diag,
                           const std::vector<glm::dmat3>& upper, int count, std::vector<T>& x,
                           std::vector<glm::dmat3>& scratch) {
  scratch.resize(count);
  glm::dmat3 inv = glm::inverse(diag[0]);
  scratch[0] = inv * upper[0];
  x[0] = inv * x[0];
  for (int r = 1; r < count; ++r) {
    inv = glm::inverse(diag[r] - lower[r] * scratch[r - 1]);
    scratch[r] = inv * upper[r];
    x[r] = inv * (x[r] - lower[r] * x[r - 1]);
  }
  for (int r = count - 2; r >= 0; --r) x[r] -= scratch[r] * x[r + 1];
}

// The Newton system of the rotation fit: rows r = 0 .. count-1, each reading unknowns r - 1, r
// and r + 1 (cyclically when `cyclic`; otherwise lower[0] and upper[count-1] are zero).
struct BlockSystem {
  std::vector<glm::dmat3> lower, diag, upper;
  std::vector<glm::dvec3> rhs;

  // Solves in place: rhs becomes the solution.
  void Solve(bool cyclic) {
    const int count = static_cast<int>(rhs.size());
    std::vector<glm::dmat3> scratch;
    if (!cyclic) {
      SolveBlockTridiagonal(lower, diag, upper, count, rhs, scratch);
      return;
    }
    if (count <= 3) {
      const int size = 3 * count;
      std::vector<double> a(size * size, 0.0);
      std::vector<double> b(size, 0.0);
      auto add = [&](int row, int col, const glm::dmat3& m) {
        const int c = ((col % count) + count) % count;
        for (int i = 0; i < 3; ++i) {
          for (int k = 0; k < 3; ++k) a[(3 * row + i) * size + 3 * c + k] += m[k][i];
        }
      };
      for (int r = 0; r < count; ++r) {
        add(r, r - 1, lower[r]);
        add(r, r, diag[r]);
        add(r, r + 1, upper[r]);
        for (int i = 0; i < 3; ++i) b[3 * r + i] = rhs[r][i];
      }
      SolveDense(a, b, size);
      for (int r = 0; r < count; ++r) rhs[r] = {b[3 * r], b[3 * r + 1], b[3 * r + 2]};
      return;
    }
    // Border the last unknown: x[r] = y[r] + z[r] x[last] for r < last, where y solves the
    // tridiagonal rows 0 .. last-1 and z takes the corner columns; the last row then gives
    // x[last] from a 3 x 3 system.
    const int last = count - 1;
    std::vector<glm::dvec3> y(rhs.begin(), rhs.begin() + last);
    std::vector<glm::dmat3> z(last, glm::dmat3(0.0));
    z[0] = -lower[0];
    z[last - 1] += -upper[last - 1];
    SolveBlockTridiagonal(lower, diag, upper, last, y, scratch);
    SolveBlockTridiagonal(lower, diag, upper, last, z, scratch);
    const glm::dmat3 a = lower[last] * z[last - 1] + diag[last] + upper[last] * z[0];
    const glm::dvec3 x_last =
        glm::inverse(a) * (rhs[last] - lower[last] * y[last - 1] - upper[last] * y[0]);
    for (int r = 0; r < last; ++r) rhs[r] = y[r] + z[r] * x_last;
    rhs[last] = x_last;
  }
};

// The rotation fit as a system of equations F(c) = 0, one 3-vector row per control point.
class RotationFit {
 public:
  RotationFit(const BSplineBasis& basis, std::span<const double> times,
              std::span<const glm::dquat> keys)
      : basis_(basis), times_(times), keys_(keys) {
    const int n = basis.key_count();
    if (!basis.periodic()) {
      std::array<std::array<double, 4>, 3> d{};
      basis.EvaluateDerivatives(times[0], d);
      start_ = {d[2][1] + d[2][2], d[2][2]};
      basis.EvaluateDerivatives(times[n - 1], d);
      end_ = {d[2][2] + d[2][3], d[2][3]};
    }
  }

  int rows() const { return basis_.control_count(); }

  // The control point that unknown `u` of row order stands for.
  int ControlOf(int u) const {
    const int m = basis_.control_count();
    return basis_.periodic() ? ((u + 1) % m + m) % m : u;
  }

  // Row r: for a key, log(q(t)^-1 key) (the rotation still missing there, as a tangent
  // vector); for a clamped end row, the angular acceleration there (a natural end wants 0).
  glm::dvec3 Row(std::span<const glm::dquat> c, int r) const {
    const int n = basis_.key_count();
    const int m = basis_.control_count();
    int key = r;
    if (!basis_.periodic()) {
      if (r == 1 || r == n) {
        const auto& w = r == 1 ? start_ : end_;
        const int base = r == 1 ? 0 : m - 3;
        const glm::dvec3 w1 = QuatLog(glm::conjugate(c[base]) * c[base + 1]);
        const glm::dvec3 w2 = QuatLog(glm::conjugate(c[base + 1]) * c[base + 2]);
        return w[0] * w1 + w[1] * w2;
      }
      key = r == 0 ? 0 : (r == n + 1 ? n - 1 : r - 1);
    }
    const glm::dquat q = EvaluateCumulative(basis_, c, times_[key]);
    return QuatLog(glm::conjugate(q) * keys_[key]);
  }

  // The largest key error, radians, and (clamped) how far the end rows are from natural, as
  // the angular acceleration divided by its weights (so also radians).
  double Error(std::span<const glm::dquat> c) const {
    double error = 0.0;
    const int n = basis_.key_count();
    for (int i = 0; i < n; ++i) {
      const glm::dquat q = EvaluateCumulative(basis_, c, times_[i]);
      error = std::max(error, 2.0 * glm::length(QuatLog(glm::conjugate(q) * keys_[i])));
    }
    if (!basis_.periodic()) {
      const double start_scale = std::abs(start_[0]) + std::abs(start_[1]);
      const double end_scale = std::abs(end_[0]) + std::abs(end_[1]);
      if (start_scale > 0.0) error = std::max(error, glm::length(Row(c, 1)) / start_scale);
      if (end_scale > 0.0) error = std::max(error, glm::length(Row(c, n)) / end_scale);
    }
    return error;
  }

  // Newton step: the Jacobian by forward differences of each row in its three unknowns
  // (c_j -> c_j exp(e)), then J delta = -F.
  void NewtonStep(std::vector<glm::dquat>& c, BlockSystem& system) const {
    const int count = rows();
    const bool periodic = basis_.periodic();
    system.lower.assign(count, glm::dmat3(0.0));
    system.diag.assign(count, glm::dmat3(0.0));
    system.upper.assign(count, glm::dmat3(0.0));
    system.rhs.resize(count);
    constexpr double kEps = 1e-7;
    for (int r = 0; r < count; ++r) {
      const glm::dvec3 f = Row(c, r);
      system.rhs[r] = -f;
      for (int side = -1; side <= 1; ++side) {
        const int u = r + side;
        if (!periodic && (u < 0 || u >= count)) continue;
        const int j = ControlOf(periodic ? (u + count) % count : u);
        const glm::dquat saved = c[j];
        glm::dmat3& block =
            side < 0 ? system.lower[r] : (side == 0 ? system.diag[r] : system.upper[r]);
        for (int a = 0; a < 3; ++a) {
          glm::dvec3 e(0.0);
          e[a] = kEps;
          c[j] = saved * QuatExp(e);
          block[a] = (Row(c, r) - f) / kEps;
        }
        c[j] = saved;
      }
    }
    system.Solve(periodic);
  }

 private:
  const BSplineBasis& basis_;
  std::span<const double> times_;
  std::span<const glm::dquat> keys_;
  std::array<double, 2> start_{}, end_{};  // weights of w1 and w2 in the end rows
};

}  // namespace

Result<RotationSpline> RotationSpline::Fit(std::span<const double> times,
                                           std::span<const glm::dquat> values,
                                           const SplineEnds& ends) {
  if (values.size() != times.size()) {
    return Status::InvalidArgument("spline: " + std::to_string(values.size()) + " values for " +
                                   std::to_string(times.size()) + " key times");
  }
  std::vector<glm::dquat> keys(values.begin(), values.end());
  for (size_t i = 0; i < keys.size(); ++i) {
    const glm::dquat& q = keys[i];
    const double len = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!std::isfinite(len) || len < 1e-6) {
      return Status::InvalidArgument("key " + std::to_string(i) + ": rotation is " +
                                     (std::isfinite(len) ? "zero" : "not finite"));
    }
    keys[i] = q / len;
  }
  auto basis = BSplineBasis::Make(times, ends);
  if (!basis.ok()) return basis.status();
  RotationSpline spline;
  spline.basis_ = std::move(basis).value();
  const int n = spline.basis_.key_count();
  const int m = spline.basis_.control_count();
  AlignHemispheres(keys);
  if (n == 1) {
    spline.constant_ = keys[0];
    return spline;
  }

  // Start from the keys themselves: control j sits near key j - 1 (clamped) or j - 1 mod n.
  std::vector<glm::dquat>& c = spline.controls_;
  c.resize(m);
  if (ends.periodic) {
    for (int i = 0; i < n; ++i) c[(i + 1) % n] = keys[i];
  } else {
    c[0] = keys[0];
    for (int j = 1; j <= n; ++j) c[j] = keys[j - 1];
    c[n + 1] = keys[n - 1];
  }

  // Two kinds of step on F(c) = 0 (RotationFit). Cheap: the residuals, as tangent vectors,
  // go through the Euclidean interpolation system (exact for small rotations between keys, so
  // dense keys converge in a few steps). Newton: the true Jacobian's block tridiagonal system,
  // for keys far apart. Each step is halved until the key error falls; cheap steps give way to
  // Newton when they stop gaining.
  const RotationFit fit(spline.basis_, times, keys);
  BlockSystem system;
  std::vector<glm::dvec3> residual(n);
  std::vector<glm::dvec3> delta(m);
  std::vector<glm::dquat> trial(m);
  bool newton = false;
  double error = fit.Error(c);
  int iteration = 0;
  for (; error > kRotationFitTolerance && iteration < kMaxFitIterations; ++iteration) {
    if (newton) {
      fit.NewtonStep(c, system);
      for (int u = 0; u < m; ++u) delta[fit.ControlOf(u)] = system.rhs[u];
    } else {
      glm::dvec3 start_rhs(0.0);
      glm::dvec3 end_rhs(0.0);
      for (int i = 0; i < n; ++i) {
        const glm::dquat q = EvaluateCumulative(spline.basis_, c, times[i]);
        residual[i] = QuatLog(glm::conjugate(q) * keys[i]);
      }
      if (!ends.periodic) {
        start_rhs = -fit.Row(c, 1);
        end_rhs = -fit.Row(c, n);
      }
      spline.basis_.Solve(residual, start_rhs, end_rhs, delta);
    }
    double step = 1.0;
    double trial_error = error;
    for (int halving = 0; halving < 12; ++halving, step *= 0.5) {
      for (int j = 0; j < m; ++j) trial[j] = glm::normalize(c[j] * QuatExp(step * delta[j]));
      AlignHemispheres(trial);
      trial_error = fit.Error(trial);
      if (trial_error < error) break;
    }
    if (trial_error < error) {
      c.swap(trial);
      if (!newton && trial_error > 0.5 * error) newton = true;
      error = trial_error;
    } else if (!newton) {
      newton = true;
    } else {
      break;  // no progress even with Newton steps
    }
  }
  if (error > kRotationFitTolerance * 10.0) {
    // Name the widest step between keys: the usual cause is keys too far apart for a control
    // polygon of less than half-turn steps.
    int widest = 1;
    double widest_angle = 0.0;
    for (int i = 1; i <= (ends.periodic ? n : n - 1); ++i) {
      const glm::dquat& a = keys[i - 1];
      const glm::dquat& b = keys[i % n];  // periodic: the last key and the first again
      const double angle = 2.0 * glm::length(QuatLog(glm::conjugate(a) * b));
      if (angle > widest_angle) {
        widest_angle = angle;
        widest = i;
      }
    }
    return Status::InvalidArgument(
        "the rotation curve cannot pass through its keys (still " + std::to_string(error) +
        " rad off after " + std::to_string(iteration) + " iterations); keys " +
        std::to_string(widest - 1) + " and " + std::to_string(widest % n) + " are " +
        std::to_string(static_cast<int>(std::lround(widest_angle * 180.0 / 3.14159265358979))) +
        " deg apart: add a key between them");
  }
  spline.iterations_ = iteration;
  spline.omega_axis_.resize(m);
  spline.omega_angle_.resize(m);
  for (int j = 0; j < m; ++j) {
    const int prev = j == 0 ? (ends.periodic ? m - 1 : 0) : j - 1;
    const glm::dvec3 omega = QuatLog(glm::conjugate(c[prev]) * c[j]);
    const double angle = glm::length(omega);
    spline.omega_angle_[j] = angle;
    spline.omega_axis_[j] = angle > 1e-15 ? omega / angle : glm::dvec3(0.0);
  }
  return spline;
}

glm::dquat RotationSpline::Evaluate(double t) const {
  if (basis_.key_count() == 1) return constant_;
  std::array<double, 4> w{};
  const int first = basis_.Evaluate(t, w);
  const int m = basis_.control_count();
  const bool periodic = basis_.periodic();
  glm::dquat q = controls_[periodic ? first % m : first];
  double cumulative = w[1] + w[2] + w[3];
  for (int k = 1; k <= 3; ++k) {
    const int j = periodic ? (first + k) % m : first + k;
    const double half = cumulative * omega_angle_[j];
    const double s = std::sin(half);
    const glm::dvec3& axis = omega_axis_[j];
    q = q * glm::dquat(std::cos(half), axis.x * s, axis.y * s, axis.z * s);
    cumulative -= w[k];
  }
  return glm::normalize(q);
}

}  // namespace motionkb
