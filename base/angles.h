#pragma once
// Angles: the one home of pi and the degree conversions. Every angle the library stores and
// computes is in radians; `*_deg` fields and flags are degrees, converted at the edge.

#include <cmath>
#include <numbers>

namespace motionkb {

inline constexpr double kPi = std::numbers::pi;
// Radians per degree: `degrees * kDeg` is radians, `radians / kDeg` is degrees.
inline constexpr double kDeg = kPi / 180.0;

// Degrees per radian, for the readers and writers of angle text: `radians * kDegPerRad` is
// degrees and `degrees / kDegPerRad` radians, one constant both ways so that a written angle
// reads back as the same float. (Degrees() and Radians() round differently in the last bit.)
inline constexpr double kDegPerRad = 180.0 / kPi;

constexpr double Degrees(double radians) { return radians / kDeg; }
constexpr double Radians(double degrees) { return degrees * kDeg; }

// a wrapped to (-pi, pi]; fast for angles a few turns away (std::remainder is slow). A value
// that is not finite comes back as it is (the loops would never end on an infinity).
inline double WrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace motionkb
