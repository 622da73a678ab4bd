#pragma once
// How the JSON views write numbers (docs/json-views.md, "Numbers"): a value not measured (NaN,
// an infinity) is null, and angles stored in radians are written in degrees. Shared by the
// view files of app/; not for the shells, which call the views.

#include <cmath>
#include <nlohmann/json.hpp>

#include "base/angles.h"

namespace motionkb::json_numbers {

// Views multiply by base/angles.h kDegPerRad (not divide by kDeg), as they always have; the
// last bit of a written angle depends on which.
using motionkb::kDegPerRad;

inline nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

// Radians (or radians per second) as degrees (per second); null when not measured.
inline nlohmann::json DegreesJson(double radians) { return Number(radians * kDegPerRad); }

// A stored float32 angle as degrees: the float nearest its degrees when that float turns back
// into the same stored float (so JsonText writes its few digits, "4.4751583", and reading it
// back gives the stored angle), else the exact double.
inline nlohmann::json DegreesJson(float radians) {
  if (!std::isfinite(radians)) return nullptr;
  const double degrees = static_cast<double>(radians) * kDegPerRad;
  const auto as_float = static_cast<float>(degrees);
  if (static_cast<float>(static_cast<double>(as_float) / kDegPerRad) == radians) {
    return static_cast<double>(as_float);
  }
  return degrees;
}

}  // namespace motionkb::json_numbers
