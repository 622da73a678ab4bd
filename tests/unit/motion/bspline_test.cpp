// Interpolating cubic B-splines (motion/bspline.h): the basis, interpolation at keys, continuity
// across keys measured by finite differences, periodic curves and edge cases.
#include "motion/bspline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "motion/rotation_spline.h"

namespace motionkb {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> NonUniformTimes(int n, std::mt19937& rng, double start = 0.0) {
  std::uniform_real_distribution<double> gap(0.03, 0.6);
  std::vector<double> times(n);
  double t = start;
  for (int i = 0; i < n; ++i) {
    times[i] = t;
    t += gap(rng);
  }
  return times;
}

glm::dquat RandomRotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  glm::dvec3 axis(normal(rng), normal(rng), normal(rng));
  axis = glm::normalize(axis);
  return glm::angleAxis(angle(rng), axis);
}

// Keys that wander at up to `rate` rad/s, each at most `step` radians from the one before.
std::vector<glm::dquat> WanderingRotations(std::span<const double> times, std::mt19937& rng,
                                           double rate, double step) {
  const size_t n = times.size();
  std::vector<glm::dquat> keys(n);
  keys[0] = RandomRotation(rng, kPi);
  for (size_t i = 1; i < n; ++i) {
    const double limit = std::min(step, rate * (times[i] - times[i - 1]));
    keys[i] = keys[i - 1] * RandomRotation(rng, limit);
  }
  return keys;
}

// A smooth cycle sampled at the key times: a swing and a twist of different phases.
std::vector<glm::dquat> CyclicRotations(std::span<const double> times, double period,
                                        double amplitude) {
  std::vector<glm::dquat> keys;
  const glm::dquat base = glm::angleAxis(0.4, glm::normalize(glm::dvec3(1, 2, 3)));
  for (double t : times) {
    const double phase = 2 * kPi * t / period;
    const glm::dvec3 v(amplitude * std::sin(phase), 0.5 * amplitude * std::cos(2 * phase + 1),
                       0.3 * amplitude * std::sin(phase + 2));
    keys.push_back(base * QuatExp(v));
  }
  return keys;
}

// Radians between two rotations (q and -q alike); accurate near 0, unlike acos of a dot.
double AngleBetween(const glm::dquat& a, const glm::dquat& b) {
  return 2.0 * glm::length(QuatLog(glm::conjugate(glm::normalize(a)) * glm::normalize(b)));
}

// Angular velocity (world frame, rad/s) over [t, t + h] by a finite difference.
glm::dvec3 AngularVelocity(const RotationSpline& spline, double t, double h) {
  const glm::dquat a = spline.Evaluate(t);
  const glm::dquat b = spline.Evaluate(t + h);
  return 2.0 * QuatLog(b * glm::conjugate(a)) / h;
}

glm::dvec3 SecondDifference(const PositionSpline& spline, double t, double h) {
  return (spline.Evaluate(t + h) - 2.0 * spline.Evaluate(t) + spline.Evaluate(t - h)) / (h * h);
}

// ---------------------------------------------------------------- basis

TEST(BSplineBasisTest, PartitionOfUnityAndDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(7);
  for (bool periodic : {false, true}) {
    const std::vector<double> times = NonUniformTimes(9, rng, 0.2);
    const SplineEnds ends{periodic, periodic ? times.back() - times.front() + 0.37 : 0.0};
    auto basis = BSplineBasis::Make(times, ends);
    ASSERT_TRUE(basis.ok()) << basis.status().ToString();
    const double h = 1e-6;
    for (double t = times.front() + 0.011; t < times.back() - 0.011; t += 0.0173) {
      std::array<std::array<double, 4>, 3> d{};
      std::array<double, 4> lo{}, hi{};
      const int first = basis->EvaluateDerivatives(t, d);
      ASSERT_EQ(basis->Evaluate(t - h, lo), first) << t;
      ASSERT_EQ(basis->Evaluate(t + h, hi), first) << t;
      double sum = 0.0;
      for (int k = 0; k < 4; ++k) {
        sum += d[0][k];
        EXPECT_GE(d[0][k], -1e-15);
        EXPECT_NEAR(d[1][k], (hi[k] - lo[k]) / (2 * h), 1e-4 * (1 + std::abs(d[1][k])));
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
}

TEST(BSplineBasisTest, RejectsIdenticalAndDescendingTimesNamingTheKey) {
  const std::vector<double> same = {0.0, 0.5, 0.5, 1.0};
  auto basis = BSplineBasis::Make(same, {});
  ASSERT_FALSE(basis.ok());
  EXPECT_EQ(basis.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(basis.status().message().find("key 2"), std::string::npos) << basis.status().message();
  EXPECT_NE(basis.status().message().find("same time as key 1"), std::string::npos);
  const std::vector<double> back = {0.0, 0.5, 0.25};
  EXPECT_FALSE(BSplineBasis::Make(back, {}).ok());
  const std::vector<double> none;
  EXPECT_FALSE(BSplineBasis::Make(none, {}).ok());
  // A periodic curve's keys fit in one period.
  const std::vector<double> wide = {0.0, 0.5, 1.0};
  EXPECT_FALSE(BSplineBasis::Make(wide, {true, 1.0}).ok());
  EXPECT_TRUE(BSplineBasis::Make(wide, {true, 1.1}).ok());
}

// ---------------------------------------------------------------- positions

TEST(PositionSplineTest, InterpolatesNonUniformKeysAndIsC2) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  for (int n : {3, 4, 7, 20}) {
    const std::vector<double> times = NonUniformTimes(n, rng);
    std::vector<glm::dvec3> values(n);
    for (auto& v : values) v = {coord(rng), coord(rng), coord(rng)};
    auto spline = PositionSpline::Fit(times, values, {});
    ASSERT_TRUE(spline.ok()) << spline.status().ToString();
    for (int i = 0; i < n; ++i) {
      EXPECT_LT(glm::length(spline->Evaluate(times[i]) - values[i]), 1e-5) << "key " << i;
    }
    // The second derivative is continuous across every interior key: the difference of
    // second differences just before and just after a key shrinks with h (a C1 spline would
    // keep a jump of the size of the second derivative itself).
    const double h = 1e-4;
    for (int i = 1; i < n - 1; ++i) {
      const glm::dvec3 before = SecondDifference(*spline, times[i] - 2 * h, h);
      const glm::dvec3 after = SecondDifference(*spline, times[i] + 2 * h, h);
      const double scale = std::max(1.0, glm::length(before));
      EXPECT_LT(glm::length(after - before), 2e-2 * scale) << "n " << n << " key " << i;
    }
    // Natural ends: the second derivative, extrapolated linearly to the end key, is zero
    // (relative to the largest second derivative of the curve).
    double largest = 1.0;
    for (int i = 0; i < n; ++i) {
      largest = std::max(largest, glm::length(SecondDifference(*spline, times[i], h)));
    }
    const glm::dvec3 start = 2.0 * SecondDifference(*spline, times[0] + 2 * h, h) -
                             SecondDifference(*spline, times[0] + 4 * h, h);
    const glm::dvec3 end = 2.0 * SecondDifference(*spline, times[n - 1] - 2 * h, h) -
                           SecondDifference(*spline, times[n - 1] - 4 * h, h);
    EXPECT_LT(glm::length(start), 1e-3 * largest) << "n " << n;
    EXPECT_LT(glm::length(end), 1e-3 * largest) << "n " << n;
  }
}

TEST(PositionSplineTest, OneKeyIsConstantTwoKeysAreAStraightLine) {
  const std::vector<double> one_time = {0.4};
  const std::vector<glm::dvec3> one_value = {{1.0, 2.0, 3.0}};
  auto one = PositionSpline::Fit(one_time, one_value, {});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->Evaluate(-5.0), one_value[0]);
  EXPECT_EQ(one->Evaluate(7.0), one_value[0]);
  const std::vector<double> two_times = {0.2, 1.2};
  const std::vector<glm::dvec3> two_values = {{0.0, 0.0, 0.0}, {2.0, -1.0, 4.0}};
  auto two = PositionSpline::Fit(two_times, two_values, {});
  ASSERT_TRUE(two.ok());
  for (double u : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    const glm::dvec3 expected = two_values[0] + u * (two_values[1] - two_values[0]);
    EXPECT_LT(glm::length(two->Evaluate(0.2 + u) - expected), 1e-9) << u;
  }
  // Outside the keys the curve holds the end values.
  EXPECT_LT(glm::length(two->Evaluate(-1.0) - two_values[0]), 1e-12);
  EXPECT_LT(glm::length(two->Evaluate(9.0) - two_values[1]), 1e-12);
}

TEST(PositionSplineTest, PeriodicWithDriftClosesAndStaysC2AcrossTheSeam) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coord(-0.3, 0.3);
  for (int n : {2, 3, 5, 9}) {
    std::vector<double> times = NonUniformTimes(n, rng);
    const double period = times.back() + 0.25;
    std::vector<glm::dvec3> values(n);
    const glm::dvec3 drift(0.4, 0.0, 1.3);
    for (int i = 0; i < n; ++i) {
      values[i] = glm::dvec3(coord(rng), coord(rng), coord(rng)) + drift * (times[i] / period);
    }
    auto spline = PositionSpline::Fit(times, values, {true, period}, drift);
    ASSERT_TRUE(spline.ok()) << spline.status().ToString();
    for (int i = 0; i < n; ++i) {
      EXPECT_LT(glm::length(spline->Evaluate(times[i]) - values[i]), 1e-5) << "key " << i;
      // One period later: the same key, advanced by the drift.
      EXPECT_LT(glm::length(spline->Evaluate(times[i] + period) - values[i] - drift), 1e-5);
    }
    EXPECT_LT(glm::length(spline->Evaluate(period) - spline->Evaluate(0.0) - drift), 1e-9);
    // C2 across the seam at t = period (= t0 of the next cycle) and at every key.
    const double h = 1e-4;
    for (int i = 0; i <= n; ++i) {
      const double t = i < n ? times[i] : period;
      const glm::dvec3 before = SecondDifference(*spline, t - 2 * h, h);
      const glm::dvec3 after = SecondDifference(*spline, t + 2 * h, h);
      EXPECT_LT(glm::length(after - before), 2e-2 * std::max(1.0, glm::length(before)))
          << "n " << n << " at " << t;
    }
  }
}

// ---------------------------------------------------------------- rotations

void ExpectSmoothRotationCurve(const RotationSpline& spline, std::span<const double> times,
                               std::span<const glm::dquat> keys, double seam,
                               const std::string& what) {
  for (size_t i = 0; i < keys.size(); ++i) {
    EXPECT_LT(AngleBetween(spline.Evaluate(times[i]), keys[i]), 1e-4) << what << " key " << i;
  }
  // No angular-velocity jump at keys (nor at a periodic seam).
  const double h = 1e-5;
  std::vector<double> at(times.begin() + 1, times.end() - (seam > 0.0 ? 0 : 1));
  if (seam > 0.0) at.push_back(seam);
  for (double t : at) {
    const glm::dvec3 before = AngularVelocity(spline, t - 2 * h, h);
    const glm::dvec3 after = AngularVelocity(spline, t + h, h);
    EXPECT_LT(glm::length(after - before), 1e-2 * std::max(1.0, glm::length(before)))
        << what << " at " << t << ": " << glm::length(before) << " rad/s before";
  }
  // Unit length and no sign flips between close samples (a periodic curve may flip only at
  // its seam).
  const double start = times.front();
  const double end = seam > 0.0 ? seam - 1e-6 : times.back();
  glm::dquat previous = spline.Evaluate(start);
  for (double t = start; t <= end; t += 0.002) {
    const glm::dquat q = spline.Evaluate(t);
    EXPECT_NEAR(glm::length(q), 1.0, 1e-12);
    EXPECT_GT(glm::dot(q, previous), 0.0) << what << " flips at " << t;
    previous = q;
  }
}

TEST(RotationSplineTest, InterpolatesKeysWithContinuousAngularVelocity) {
  // Up to 60 degrees between keys at up to 5 rad/s, and 90 degrees between evenly spaced keys.
  std::mt19937 rng(3);
  for (double step : {0.2, 1.0, 1.57}) {
    for (int n : {2, 3, 6, 15}) {
      std::vector<double> times = NonUniformTimes(n, rng);
      if (step > 1.5) {
        for (int i = 0; i < n; ++i) times[i] = 0.4 * i;
      }
      const std::vector<glm::dquat> keys = WanderingRotations(times, rng, 5.0, step);
      auto spline = RotationSpline::Fit(times, keys, {});
      ASSERT_TRUE(spline.ok()) << spline.status().ToString();
      ExpectSmoothRotationCurve(*spline, times, keys, 0.0,
                                "step " + std::to_string(step) + " n " + std::to_string(n));
    }
  }
}

TEST(RotationSplineTest, KeysInOppositeHemispheresGiveTheSameCurve) {
  std::mt19937 rng(21);
  const std::vector<double> times = NonUniformTimes(8, rng);
  const std::vector<glm::dquat> keys = WanderingRotations(times, rng, 5.0, 0.8);
  std::vector<glm::dquat> flipped = keys;
  for (size_t i = 1; i < flipped.size(); i += 2) flipped[i] = -flipped[i];
  auto a = RotationSpline::Fit(times, keys, {});
  auto b = RotationSpline::Fit(times, flipped, {});
  ASSERT_TRUE(a.ok() && b.ok());
  for (double t = times.front(); t <= times.back(); t += 0.01) {
    EXPECT_LT(AngleBetween(a->Evaluate(t), b->Evaluate(t)), 1e-9) << t;
  }
  ExpectSmoothRotationCurve(*b, times, flipped, 0.0, "flipped");
}

TEST(RotationSplineTest, PeriodicCurveClosesWithoutAngularVelocityJump) {
  std::mt19937 rng(8);
  for (int n : {2, 3, 5, 12}) {
    const std::vector<double> times = NonUniformTimes(n, rng);
    const double period = times.back() + 0.3;
    // Few keys per cycle need small swings: a periodic cubic's control points stand about
    // three times as far apart as two keys per cycle.
    const std::vector<glm::dquat> keys = CyclicRotations(times, period, n <= 3 ? 0.15 : 0.4);
    auto spline = RotationSpline::Fit(times, keys, {true, period});
    ASSERT_TRUE(spline.ok()) << spline.status().ToString();
    EXPECT_LT(AngleBetween(spline->Evaluate(period), spline->Evaluate(0.0)), 1e-9);
    ExpectSmoothRotationCurve(*spline, times, keys, period, "periodic n " + std::to_string(n));
  }
}

// The rotation the curve turns through from `from` to `to` about the world axis `axis`
// (radians, signed), summed over small samples, so that whole turns count.
double TurnAbout(const RotationSpline& spline, const glm::dvec3& axis, double from, double to) {
  const int samples = 2000;
  double turn = 0.0;
  glm::dquat previous = spline.Evaluate(from);
  for (int s = 1; s <= samples; ++s) {
    const glm::dquat q = spline.Evaluate(from + (to - from) * s / samples);
    turn += 2.0 * glm::dot(QuatLog(q * glm::conjugate(previous)), axis);
    previous = q;
  }
  return turn;
}

double Radians(double degrees) { return degrees * kPi / 180.0; }

TEST(RotationSplineTest, FitsKeysUpTo179DegreesApartTurningTheShorterWay) {
  // Two or three keys of a fast spin or swing about one axis, and zigzags between two poses.
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, 1.0, -0.2));
  const glm::dquat base = glm::angleAxis(0.5, glm::normalize(glm::dvec3(1, 0, 1)));
  for (double step_deg : {120.0, 150.0, 170.0, 179.0}) {
    const double step = Radians(step_deg);
    for (int n : {2, 3, 4, 6}) {
      for (bool zigzag : {false, true}) {
        std::vector<double> times(n);
        std::vector<glm::dquat> keys(n);
        std::vector<double> angles(n);
        for (int i = 0; i < n; ++i) {
          times[i] = 0.25 * i + (i % 2 == 1 ? 0.05 : 0.0);  // not evenly spaced
          angles[i] = zigzag ? (i % 2) * step : i * step;
          keys[i] = glm::angleAxis(angles[i], axis) * base;
        }
        const std::string what = std::to_string(step_deg) + " deg n " + std::to_string(n) +
                                 (zigzag ? " zigzag" : " spin");
        auto spline = RotationSpline::Fit(times, keys, {});
        ASSERT_TRUE(spline.ok()) << what << ": " << spline.status().ToString();
        ExpectSmoothRotationCurve(*spline, times, keys, 0.0, what);
        // The curve turns about the keys' axis the shorter way: from key to key by exactly the
        // keyed step (never the other way round, nor an extra turn).
        for (int i = 1; i < n; ++i) {
          const double turn = TurnAbout(*spline, axis, times[i - 1], times[i]);
          EXPECT_NEAR(turn, angles[i] - angles[i - 1], 1e-3) << what << " keys " << i - 1;
        }
      }
    }
  }
}

TEST(RotationSplineTest, FitsRandomKeysFarApartInAnyDirection) {
  // Random axes, steps up to 179 degrees, uneven times, clamped and periodic.
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> angle(0.0, Radians(179.0));
  std::uniform_int_distribution<int> count(2, 10);
  int fitted = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const bool periodic = trial % 3 == 2;
    const int n = count(rng);
    const std::vector<double> times = NonUniformTimes(n, rng);
    const double period = times.back() + 0.05 + 0.3 * (trial % 4);
    std::vector<glm::dquat> keys(n);
    keys[0] = RandomRotation(rng, kPi);
    std::normal_distribution<double> normal;
    for (int i = 1; i < n; ++i) {
      const glm::dvec3 axis = glm::normalize(glm::dvec3(normal(rng), normal(rng), normal(rng)));
      keys[i] = keys[i - 1] * glm::angleAxis(angle(rng), axis);
      if (trial % 2 == 1) keys[i] = -keys[i];  // either hemisphere
    }
    const std::string what = "trial " + std::to_string(trial) + " n " + std::to_string(n) +
                             (periodic ? " periodic" : " clamped");
    if (periodic) {
      // The way from the last key back to the first is a step too.
      const double back = AngleBetween(keys[n - 1], keys[0]);
      if (back > kMaxKeyStep) continue;
    }
    auto spline = RotationSpline::Fit(times, keys, {periodic, periodic ? period : 0.0});
    ASSERT_TRUE(spline.ok()) << what << ": " << spline.status().ToString();
    ExpectSmoothRotationCurve(*spline, times, keys, periodic ? period : 0.0, what);
    if (periodic) {
      EXPECT_LT(AngleBetween(spline->Evaluate(period), spline->Evaluate(0.0)), 1e-9) << what;
    }
    ++fitted;
  }
  EXPECT_GE(fitted, 120);
}

TEST(RotationSplineTest, LoopedFullSpinKeyedEveryThirdOfATurn) {
  // A 360 degree spin in a loop keyed at 0, 120 and 240 degrees (the key at 360 is the first
  // again): the curve spins at a constant rate and turns once per cycle.
  const glm::dvec3 axis(0.0, 1.0, 0.0);
  for (int n : {3, 4, 6}) {
    const double period = 1.5;
    std::vector<double> times(n);
    std::vector<glm::dquat> keys(n);
    for (int i = 0; i < n; ++i) {
      times[i] = period * i / n;
      keys[i] = glm::angleAxis(2.0 * kPi * i / n, axis);
    }
    const std::string what = "spin n " + std::to_string(n);
    auto spline = RotationSpline::Fit(times, keys, {true, period});
    ASSERT_TRUE(spline.ok()) << what << ": " << spline.status().ToString();
    ExpectSmoothRotationCurve(*spline, times, keys, period, what);
    EXPECT_NEAR(TurnAbout(*spline, axis, 0.0, period), 2.0 * kPi, 1e-6) << what;
    const double rate = 2.0 * kPi / period;
    for (double t = 0.01; t < period; t += 0.0937) {
      const glm::dvec3 velocity = AngularVelocity(*spline, t, 1e-6);
      EXPECT_NEAR(glm::length(velocity - rate * axis), 0.0, 1e-3 * rate) << what << " at " << t;
    }
    EXPECT_LT(AngleBetween(spline->Evaluate(period), spline->Evaluate(0.0)), 1e-9);
  }
}

TEST(RotationSplineTest, KeysAHalfTurnApartAreAnErrorNamingThem) {
  // A half turn either way is the same rotation: which way the curve should go is ambiguous.
  const std::vector<double> times = {0.0, 0.1, 0.2, 0.3};
  const glm::dvec3 axis(0, 1, 0);
  const std::vector<glm::dquat> keys = {glm::angleAxis(0.0, axis), glm::angleAxis(0.5, axis),
                                        glm::angleAxis(0.5 + kPi, axis),
                                        glm::angleAxis(1.0 + kPi, axis)};
  auto spline = RotationSpline::Fit(times, keys, {});
  ASSERT_FALSE(spline.ok());
  EXPECT_EQ(spline.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(spline.status().message().find("keys 1 and 2 are 180.0 deg apart"), std::string::npos)
      << spline.status().message();
  EXPECT_NE(spline.status().message().find("add a key between them"), std::string::npos);
  // A loop's way back from the last key to the first counts as a step too.
  const std::vector<double> two = {0.0, 0.5};
  const std::vector<glm::dquat> opposite = {glm::angleAxis(0.0, axis), glm::angleAxis(kPi, axis)};
  auto loop = RotationSpline::Fit(two, opposite, {true, 1.0});
  ASSERT_FALSE(loop.ok());
  EXPECT_NE(loop.status().message().find("keys 0 and 1 are 180.0 deg apart"), std::string::npos)
      << loop.status().message();
  // Just short of the limit fits.
  const std::vector<glm::dquat> near = {glm::angleAxis(0.0, axis),
                                        glm::angleAxis(Radians(179.5), axis)};
  EXPECT_TRUE(RotationSpline::Fit(two, near, {}).ok());
}

TEST(RotationSplineTest, OneKeyIsConstantAndBadKeysAreRejected) {
  const std::vector<double> t1 = {0.5};
  const std::vector<glm::dquat> q1 = {glm::angleAxis(0.7, glm::dvec3(0, 1, 0))};
  auto one = RotationSpline::Fit(t1, q1, {});
  ASSERT_TRUE(one.ok());
  EXPECT_LT(AngleBetween(one->Evaluate(3.0), q1[0]), 1e-12);
  const std::vector<double> t2 = {0.0, 1.0};
  const std::vector<glm::dquat> zero = {glm::dquat(1, 0, 0, 0), glm::dquat(0, 0, 0, 0)};
  auto bad = RotationSpline::Fit(t2, zero, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("key 1"), std::string::npos);
}

}  // namespace
}  // namespace motionkb
