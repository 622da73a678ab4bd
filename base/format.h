#pragma once
// Human-readable figures for command-line output.

#include <cstdint>
#include <string>

namespace motionkb {

// "1.5 KB", "40.0 MB" (decimal units, as file managers show sizes).
std::string FormatBytes(int64_t bytes);
// "6.47 s", "17m 43.6s", "2h 05m".
std::string FormatDuration(double seconds);
// `value` with exactly `digits` decimals, as printf's "%.*f" writes it ("1.50", "-0.3"): the
// figures in messages that name a range or an asked value.
std::string FormatFixed(double value, int digits);

}  // namespace motionkb
