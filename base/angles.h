#pragma once
// Angles: the one home of pi and the degree conversions. Every angle the library stores and
// computes is in radians; `*_deg` fields and flags are degrees, converted at the edge.

#include <numbers>

namespace motionkb {

inline constexpr double kPi = std::numbers::pi;
// Radians per degree: `degrees * kDeg` is radians, `radians / kDeg` is degrees.
inline constexpr double kDeg = kPi / 180.0;

constexpr double Degrees(double radians) { return radians / kDeg; }
constexpr double Radians(double degrees) { return degrees * kDeg; }

}  // namespace motionkb
