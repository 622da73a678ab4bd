// The rotation B-spline of motion/bspline.h: the cumulative quaternion curve (Kim, Kim & Shin
// 1995), its evaluation and its fit through keys (a Newton iteration with continuation). The
// basis and the position spline it builds on are in motion/bspline.cpp.
#include "motion/rotation_spline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <string>

#include "base/angles.h"

namespace motionkb {
namespace {

constexpr int kMaxFitIterations = 1000;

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

namespace {

// The tangent v with exp(v) = q or -q (the same rotation) nearest to `ref`: QuatLog's shorter
// arc continued along its axis by whole half-angle turns of pi, so that a control step may grow
// past a half turn (|v| > pi / 2) while it stays the continuation of the step it was.
glm::dvec3 LogNear(const glm::dquat& q, const glm::dvec3& ref) {
  const glm::dvec3 v = QuatLog(q);
  const double angle = glm::length(v);
  if (angle < 1e-12) {
    // q is +-1: the logs are the spheres of radius k pi; take the one through ref's direction.
    const double r = glm::length(ref);
    const double k = std::round(r / kPi);
    return k == 0.0 ? v : v + ref * (k * kPi / r);
  }
  const glm::dvec3 axis = v / angle;
  const double k = std::round((glm::dot(ref, axis) - angle) / kPi);
  return axis * (angle + k * kPi);
}

// c[first] * exp(B~1 w[first+1]) * exp(B~2 w[first+2]) * exp(B~3 w[first+3]) for the basis
// weights `weights` of the span starting at control `first` (indices modulo m when periodic).
// Factors whose cumulative weight is zero are skipped, so the end keys of a clamped curve may
// name the last control with weights {1, 0, 0, 0}.
glm::dquat EvaluateCumulative(std::span<const glm::dquat> c, std::span<const glm::dvec3> w,
                              bool periodic, int first, const std::array<double, 4>& weights) {
  const int m = static_cast<int>(c.size());
  glm::dquat q = c[periodic ? first % m : first];
  double cumulative = weights[1] + weights[2] + weights[3];
  for (int k = 1; k <= 3 && cumulative != 0.0; ++k) {
    q = q * QuatExp(cumulative * w[periodic ? (first + k) % m : first + k]);
    cumulative -= weights[k];
  }
  return glm::normalize(q);
}

// The control before control j: j - 1, wrapping when periodic; -1 for a clamped curve's first.
int Previous(int j, int m, bool periodic) { return j > 0 ? j - 1 : (periodic ? m - 1 : -1); }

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

// The rotation fit as a system of equations F(c) = 0, one 3-vector row per control point. The
// state is the control quaternions c and the control steps w (w[j] a log of c[j-1]^-1 c[j],
// followed continuously from the starting guess, so its length is not limited to pi / 2).
class RotationFit {
 public:
  RotationFit(const BSplineBasis& basis, std::span<const double> times,
              std::span<const glm::dquat> keys)
      : basis_(basis), keys_(keys.begin(), keys.end()) {
    const int n = basis.key_count();
    const int m = basis.control_count();
    key_first_.resize(n);
    key_weights_.resize(n);
    for (int i = 0; i < n; ++i) key_first_[i] = basis.Evaluate(times[i], key_weights_[i]);
    if (!basis.periodic()) {
      // The clamped ends are the end controls themselves.
      key_first_[0] = 0;
      key_weights_[0] = {1.0, 0.0, 0.0, 0.0};
      key_first_[n - 1] = m - 1;
      key_weights_[n - 1] = {1.0, 0.0, 0.0, 0.0};
      std::array<std::array<double, 4>, 3> d{};
      basis.EvaluateDerivatives(times[0], d);
      start_ = {d[2][1] + d[2][2], d[2][2]};
      basis.EvaluateDerivatives(times[n - 1], d);
      end_ = {d[2][2] + d[2][3], d[2][3]};
    }
  }

  int rows() const { return basis_.control_count(); }
  const BSplineBasis& basis() const { return basis_; }

  // What the rows aim at: the keys, and (clamped) the angular accelerations at the ends, as
  // weighted in Row (0 for natural ends). The continuation in RotationSpline::Fit moves them.
  void SetTargets(std::span<const glm::dquat> keys, const glm::dvec3& start,
                  const glm::dvec3& end) {
    keys_.assign(keys.begin(), keys.end());
    start_target_ = start;
    end_target_ = end;
  }
  const glm::dquat& key(int i) const { return keys_[i]; }

  // The control point that unknown `u` of row order stands for.
  int ControlOf(int u) const {
    const int m = basis_.control_count();
    return basis_.periodic() ? ((u + 1) % m + m) % m : u;
  }

  // The key a row stands for, or -1 for a clamped end row.
  int KeyOf(int r) const {
    if (basis_.periodic()) return r;
    const int n = basis_.key_count();
    if (r == 1 || r == n) return -1;
    return r == 0 ? 0 : (r == n + 1 ? n - 1 : r - 1);
  }

  glm::dquat CurveAtKey(std::span<const glm::dquat> c, std::span<const glm::dvec3> w,
                        int key) const {
    return EvaluateCumulative(c, w, basis_.periodic(), key_first_[key], key_weights_[key]);
  }

  // Row r: for a key, log(q(t)^-1 key) (the rotation still missing there, as a tangent
  // vector); for a clamped end row, the angular acceleration there (a natural end wants 0).
  glm::dvec3 Row(std::span<const glm::dquat> c, std::span<const glm::dvec3> w, int r) const {
    const int key = KeyOf(r);
    if (key < 0) {
      const bool start = r == 1;
      const auto& weights = start ? start_ : end_;
      const int base = start ? 0 : basis_.control_count() - 3;
      return weights[0] * w[base + 1] + weights[1] * w[base + 2] -
             (start ? start_target_ : end_target_);
    }
    return QuatLog(glm::conjugate(CurveAtKey(c, w, key)) * keys_[key]);
  }

  // How far a state is from solving the rows. error: the largest key error, radians, and
  // (clamped) how far the end rows are from their targets, as the angular acceleration divided
  // by its weights (so also radians); the fit stops when it is below tolerance. merit: the sum
  // of the squared rows so scaled, which every accepted step lowers.
  struct Measure {
    double merit = 0.0;
    double error = 0.0;
  };
  // Every row into `rows` (rows() of them) and their Measure, in one pass.
  Measure Rows(std::span<const glm::dquat> c, std::span<const glm::dvec3> w,
               std::span<glm::dvec3> rows) const {
    Measure out;
    for (int r = 0; r < this->rows(); ++r) {
      rows[r] = Row(c, w, r);
      double scale = 1.0;
      if (KeyOf(r) < 0) {
        const auto& weights = r == 1 ? start_ : end_;
        scale = std::abs(weights[0]) + std::abs(weights[1]);
        if (!(scale > 0.0)) continue;
        out.error = std::max(out.error, glm::length(rows[r]) / scale);
      } else {
        out.error = std::max(out.error, 2.0 * glm::length(rows[r]));
      }
      const glm::dvec3 scaled = rows[r] / scale;
      out.merit += glm::dot(scaled, scaled);
    }
    return out;
  }

  // The row of key i.
  int RowOfKey(int i) const {
    if (basis_.periodic() || i == 0) return i;
    return i == basis_.key_count() - 1 ? i + 2 : i + 1;
  }

  // Sets w[j] (and w[j + 1]) to the logs of the control steps into (and out of) control j that
  // lie nearest to `ref_in` (`ref_out`).
  void StepsAround(std::span<const glm::dquat> c, std::span<glm::dvec3> w, int j,
                   const glm::dvec3& ref_in, const glm::dvec3& ref_out) const {
    const int m = basis_.control_count();
    const bool periodic = basis_.periodic();
    const int prev = Previous(j, m, periodic);
    if (prev >= 0) w[j] = LogNear(glm::conjugate(c[prev]) * c[j], ref_in);
    const int next = j + 1 < m ? j + 1 : (periodic ? 0 : -1);
    if (next >= 0) w[next] = LogNear(glm::conjugate(c[j]) * c[next], ref_out);
  }

  // Every control step followed from `from` to the controls c.
  void Steps(std::span<const glm::dquat> c, std::span<const glm::dvec3> from,
             std::span<glm::dvec3> w) const {
    const int m = basis_.control_count();
    const bool periodic = basis_.periodic();
    for (int j = 0; j < m; ++j) {
      const int prev = Previous(j, m, periodic);
      w[j] = prev >= 0 ? LogNear(glm::conjugate(c[prev]) * c[j], from[j]) : glm::dvec3(0.0);
    }
  }

  // Newton step: the Jacobian by forward differences of each row in its three unknowns
  // (c_j -> c_j exp(e), the steps into and out of c_j followed), then J delta = -F.
  void NewtonStep(std::vector<glm::dquat>& c, std::vector<glm::dvec3>& w,
                  std::span<const glm::dvec3> rows, BlockSystem& system) const {
    const int count = this->rows();
    const int m = basis_.control_count();
    const bool periodic = basis_.periodic();
    system.lower.assign(count, glm::dmat3(0.0));
    system.diag.assign(count, glm::dmat3(0.0));
    system.upper.assign(count, glm::dmat3(0.0));
    system.rhs.resize(count);
    constexpr double kEps = 1e-7;
    for (int r = 0; r < count; ++r) {
      const glm::dvec3& f = rows[r];
      system.rhs[r] = -f;
      for (int side = -1; side <= 1; ++side) {
        const int u = r + side;
        if (!periodic && (u < 0 || u >= count)) continue;
        const int j = ControlOf(periodic ? (u + count) % count : u);
        const int next = j + 1 < m ? j + 1 : (periodic ? 0 : j);
        const glm::dquat saved = c[j];
        const glm::dvec3 saved_in = w[j];
        const glm::dvec3 saved_out = w[next];
        glm::dmat3& block =
            side < 0 ? system.lower[r] : (side == 0 ? system.diag[r] : system.upper[r]);
        for (int a = 0; a < 3; ++a) {
          glm::dvec3 e(0.0);
          e[a] = kEps;
          c[j] = saved * QuatExp(e);
          StepsAround(c, w, j, saved_in, saved_out);
          block[a] = (Row(c, w, r) - f) / kEps;
        }
        c[j] = saved;
        w[j] = saved_in;
        w[next] = saved_out;
      }
    }
    system.Solve(periodic);
  }

 private:
  const BSplineBasis& basis_;
  std::vector<glm::dquat> keys_;
  glm::dvec3 start_target_{0.0}, end_target_{0.0};
  std::vector<int> key_first_;                      // [key]: first control of its span
  std::vector<std::array<double, 4>> key_weights_;  // [key]: basis weights at its time
  std::array<double, 2> start_{}, end_{};           // weights of w1 and w2 in the end rows
};

// The starting guess: the keys unrolled into one tangent space (p_i = sum of the shorter-arc
// steps between consecutive keys, exact when every step turns about one axis), the Euclidean
// interpolating spline through them (periodic: fitted with the whole turn per cycle taken out
// as a drift, as PositionSpline does), and from its control points P_j the controls
// c_j = key_a exp(P_j - p_a) near their own key a and the steps w_j = P_j - P_(j-1).
void StartingGuess(const BSplineBasis& basis, std::span<const double> times,
                   std::span<const glm::dquat> keys, std::vector<glm::dquat>& c,
                   std::vector<glm::dvec3>& w) {
  const int n = basis.key_count();
  const int m = basis.control_count();
  const bool periodic = basis.periodic();
  std::vector<glm::dvec3> p(n);
  p[0] = glm::dvec3(0.0);
  for (int i = 1; i < n; ++i) p[i] = p[i - 1] + QuatLog(glm::conjugate(keys[i - 1]) * keys[i]);
  std::vector<glm::dvec3> controls(m);
  glm::dvec3 drift(0.0);
  if (periodic) {
    drift = p[n - 1] + QuatLog(glm::conjugate(keys[n - 1]) * keys[0]);
    std::vector<glm::dvec3> level(n);
    const double t0 = basis.first_time();
    for (int i = 0; i < n; ++i) level[i] = p[i] - drift * ((times[i] - t0) / basis.period());
    basis.Solve(level, glm::dvec3(0.0), glm::dvec3(0.0), controls);
    for (int j = 0; j < m; ++j) controls[j] += drift * ((basis.Greville(j) - t0) / basis.period());
  } else {
    basis.Solve(p, glm::dvec3(0.0), glm::dvec3(0.0), controls);
  }
  c.resize(m);
  w.assign(m, glm::dvec3(0.0));
  for (int j = 0; j < m; ++j) {
    // Control j stands near key j - 1 (periodic: control 0 near key n - 1 a cycle earlier).
    int a = j - 1;
    glm::dvec3 at(0.0);
    if (periodic) {
      a = (j + m - 1) % m;
      at = j == 0 ? p[a] - drift : p[a];
    } else {
      a = std::clamp(a, 0, n - 1);
      at = p[a];
    }
    c[j] = glm::normalize(keys[a] * QuatExp(controls[j] - at));
  }
  for (int j = 0; j < m; ++j) {
    const int prev = Previous(j, m, periodic);
    if (prev < 0) continue;
    const glm::dvec3 ref = controls[j] - controls[prev] + (j == 0 ? drift : glm::dvec3(0.0));
    w[j] = LogNear(glm::conjugate(c[prev]) * c[j], ref);
  }
}

// Steps on F(c) = 0 from (c, w) until every row is within `tolerance` (Error) or no step
// gains; returns the error and counts the steps in `iterations`.
double Iterate(const RotationFit& fit, std::vector<glm::dquat>& c, std::vector<glm::dvec3>& w,
               double tolerance, int& iterations) {
  // Two kinds of step on F(c) = 0 (RotationFit). Cheap: the residuals, as tangent vectors,
  // go through the Euclidean interpolation system (exact for small rotations between keys, so
  // dense keys converge in a few steps). Newton: the true Jacobian's block tridiagonal system,
  // for keys far apart. Each step is halved until the key error falls; cheap steps give way to
  // Newton when they stop gaining.
  const BSplineBasis& basis = fit.basis();
  const int n = basis.key_count();
  const int m = basis.control_count();
  BlockSystem system;
  std::vector<glm::dvec3> residual(n);
  std::vector<glm::dvec3> delta(m);
  std::vector<glm::dquat> trial(m);
  std::vector<glm::dvec3> trial_w(m);
  std::vector<glm::dvec3> rows(fit.rows());
  std::vector<glm::dvec3> trial_rows(fit.rows());
  bool newton = false;
  RotationFit::Measure now = fit.Rows(c, w, rows);
  for (; now.error > tolerance && iterations < kMaxFitIterations; ++iterations) {
    if (newton) {
      fit.NewtonStep(c, w, rows, system);
      for (int u = 0; u < m; ++u) delta[fit.ControlOf(u)] = system.rhs[u];
    } else {
      for (int i = 0; i < n; ++i) residual[i] = rows[fit.RowOfKey(i)];
      const glm::dvec3 start_rhs = basis.periodic() ? glm::dvec3(0.0) : -rows[1];
      const glm::dvec3 end_rhs = basis.periodic() ? glm::dvec3(0.0) : -rows[n];
      basis.Solve(residual, start_rhs, end_rhs, delta);
    }
    double step = 1.0;
    RotationFit::Measure next = now;
    for (int halving = 0; halving < 16; ++halving, step *= 0.5) {
      for (int j = 0; j < m; ++j) trial[j] = glm::normalize(c[j] * QuatExp(step * delta[j]));
      fit.Steps(trial, w, trial_w);
      next = fit.Rows(trial, trial_w, trial_rows);
      if (next.merit < now.merit) break;
    }
    if (next.merit < now.merit) {
      c.swap(trial);
      w.swap(trial_w);
      rows.swap(trial_rows);
      if (!newton && next.merit > 0.25 * now.merit) newton = true;
      now = next;
    } else if (!newton) {
      newton = true;
    } else {
      break;  // no progress even with Newton steps
    }
  }
  return now.error;
}

// Continuation on the fit's targets: `path(s, targets, start, end)` gives them for s in [0, 1],
// (c, w) fitting them at s = 0; s advances in adaptive strides, each stage solved from the one
// before. Returns the error at s = 1, or infinity when a stage cannot be solved.
template <class Path>
double Continue(RotationFit& fit, std::vector<glm::dquat>& c, std::vector<glm::dvec3>& w,
                const Path& path, int& iterations) {
  std::vector<glm::dquat> targets(fit.basis().key_count());
  glm::dvec3 start(0.0);
  glm::dvec3 end(0.0);
  std::vector<glm::dquat> stage_c;
  std::vector<glm::dvec3> stage_w;
  double done = 0.0;
  double stride = 0.25;
  while (stride > 1.0 / 512.0 && iterations < kMaxFitIterations) {
    const double s = std::min(1.0, done + stride);
    path(s, targets, start, end);
    fit.SetTargets(targets, start, end);
    stage_c = c;
    stage_w = w;
    const bool last = s == 1.0;
    const double error =
        Iterate(fit, stage_c, stage_w, last ? kRotationFitTolerance : 1e-5, iterations);
    if (error <= (last ? kRotationFitTolerance * 10.0 : 1e-4)) {
      c.swap(stage_c);
      w.swap(stage_w);
      if (last) return error;
      done = s;
      stride *= 1.5;
    } else {
      stride *= 0.5;
    }
  }
  return std::numeric_limits<double>::infinity();
}

// The keys as unit quaternions; an error names a key that is zero or not finite.
Result<std::vector<glm::dquat>> UnitKeys(std::span<const glm::dquat> values) {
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
  return keys;
}

// The keys of step i (periodic: step n is key n-1 to key 0).
std::pair<int, int> StepKeys(std::span<const glm::dquat> keys, int i) {
  return {i - 1, i % static_cast<int>(keys.size())};
}

// The angle the curve turns through between the keys of step i.
double StepAngle(std::span<const glm::dquat> keys, int i) {
  const auto [a, b] = StepKeys(keys, i);
  return 2.0 * glm::length(QuatLog(glm::conjugate(keys[a]) * keys[b]));
}

// "keys 3 and 4 are 95.0 deg apart", for the errors.
std::string StepText(std::span<const glm::dquat> keys, int i) {
  const auto [a, b] = StepKeys(keys, i);
  const double degrees = StepAngle(keys, i) * 180.0 / kPi;
  char text[96];
  std::snprintf(text, sizeof(text), "keys %d and %d are %.1f deg apart", a, b, degrees);
  return std::string(text);
}

// When Iterate from the starting guess fails: continuation from the starting guess, whose own
// values at the key times it meets (the targets move from those values to the keys, and the
// end rows to natural), then from rest (every step between keys grows from nothing to its full
// turn; at s = 0 all keys are key 0 and the constant curve fits them). Returns the error of
// the first that fits, else `direct_error`; the fit's targets are the keys again after it.
double FitByContinuation(RotationFit& fit, std::span<const double> times,
                         std::span<const glm::dquat> keys, bool periodic, double direct_error,
                         std::vector<glm::dquat>& c, std::vector<glm::dvec3>& w, int& iteration) {
  const int n = static_cast<int>(keys.size());
  StartingGuess(fit.basis(), times, keys, c, w);
  std::vector<glm::dquat> from(n);
  std::vector<glm::dvec3> missing(n);
  for (int i = 0; i < n; ++i) {
    from[i] = fit.CurveAtKey(c, w, i);
    missing[i] = QuatLog(glm::conjugate(from[i]) * keys[i]);
  }
  const glm::dvec3 start_from = periodic ? glm::dvec3(0.0) : fit.Row(c, w, 1);
  const glm::dvec3 end_from = periodic ? glm::dvec3(0.0) : fit.Row(c, w, n);
  double error = Continue(
      fit, c, w,
      [&](double s, std::vector<glm::dquat>& targets, glm::dvec3& start, glm::dvec3& end) {
        for (int i = 0; i < n; ++i) targets[i] = from[i] * QuatExp(s * missing[i]);
        start = (1.0 - s) * start_from;
        end = (1.0 - s) * end_from;
      },
      iteration);
  if (error > kRotationFitTolerance * 10.0) {
    std::vector<glm::dvec3> step(n);
    for (int i = 1; i < n; ++i) step[i] = QuatLog(glm::conjugate(keys[i - 1]) * keys[i]);
    std::fill(c.begin(), c.end(), keys[0]);
    std::fill(w.begin(), w.end(), glm::dvec3(0.0));
    error = Continue(
        fit, c, w,
        [&](double s, std::vector<glm::dquat>& targets, glm::dvec3& start, glm::dvec3& end) {
          targets[0] = keys[0];
          for (int i = 1; i < n; ++i) targets[i] = targets[i - 1] * QuatExp(s * step[i]);
          start = glm::dvec3(0.0);
          end = glm::dvec3(0.0);
        },
        iteration);
  }
  if (error > kRotationFitTolerance * 10.0) error = direct_error;
  fit.SetTargets(keys, glm::dvec3(0.0), glm::dvec3(0.0));
  return error;
}

}  // namespace

Result<RotationSpline> RotationSpline::Fit(std::span<const double> times,
                                           std::span<const glm::dquat> values,
                                           const SplineEnds& ends) {
  if (values.size() != times.size()) {
    return Status::InvalidArgument("spline: " + std::to_string(values.size()) + " values for " +
                                   std::to_string(times.size()) + " key times");
  }
  auto unit_keys = UnitKeys(values);
  if (!unit_keys.ok()) return unit_keys.status();
  std::vector<glm::dquat> keys = std::move(unit_keys).value();
  auto basis = BSplineBasis::Make(times, ends);
  if (!basis.ok()) return basis.status();
  RotationSpline spline;
  spline.basis_ = std::move(basis).value();
  const int n = spline.basis_.key_count();
  const int m = spline.basis_.control_count();
  // Each key in the hemisphere of the one before: the curve turns the shorter way between
  // consecutive keys.
  for (int i = 1; i < n; ++i) {
    if (glm::dot(keys[i], keys[i - 1]) < 0.0) keys[i] = -keys[i];
  }
  if (n == 1) {
    spline.constant_ = keys[0];
    return spline;
  }
  const int steps = ends.periodic ? n : n - 1;
  for (int i = 1; i <= steps; ++i) {
    if (StepAngle(keys, i) > kMaxKeyStep) {
      return Status::InvalidArgument(StepText(keys, i) +
                                     ": so close to a half turn, which way round the curve "
                                     "should go is ambiguous; add a key between them");
    }
  }

  std::vector<glm::dquat>& c = spline.controls_;
  std::vector<glm::dvec3> w;
  StartingGuess(spline.basis_, times, keys, c, w);

  RotationFit fit(spline.basis_, times, keys);
  int iteration = 0;
  double error = Iterate(fit, c, w, kRotationFitTolerance, iteration);
  if (error > kRotationFitTolerance * 10.0) {
    error = FitByContinuation(fit, times, keys, ends.periodic, error, c, w, iteration);
  }
  if (error > kRotationFitTolerance * 10.0) {
    // Name the widest step between keys: the usual cause is keys far apart.
    int widest = 1;
    for (int i = 2; i <= steps; ++i) {
      if (StepAngle(keys, i) > StepAngle(keys, widest)) widest = i;
    }
    return Status::InvalidArgument("the rotation curve cannot pass through its keys (still " +
                                   std::to_string(error) + " rad off after " +
                                   std::to_string(iteration) + " iterations); " +
                                   StepText(keys, widest) + ": add a key between them");
  }
  // Signs: each control as its predecessor times its step, so that the curve is continuous as
  // a quaternion across spans (only the seam of a periodic curve may change sign).
  for (int j = 1; j < m; ++j) {
    if (glm::dot(c[j - 1] * QuatExp(w[j]), c[j]) < 0.0) c[j] = -c[j];
  }
  spline.iterations_ = iteration;
  spline.omega_axis_.resize(m);
  spline.omega_angle_.resize(m);
  for (int j = 0; j < m; ++j) {
    const double angle = glm::length(w[j]);
    spline.omega_angle_[j] = angle;
    spline.omega_axis_[j] = angle > 1e-15 ? w[j] / angle : glm::dvec3(0.0);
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
