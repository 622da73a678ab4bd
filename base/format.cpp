#include "base/format.h"

#include <cmath>
#include <cstdio>

namespace motionkb {

std::string FormatBytes(int64_t bytes) {
  char text[32];
  const double b = static_cast<double>(bytes);
  if (bytes < 1000) {
    std::snprintf(text, sizeof text, "%lld B", static_cast<long long>(bytes));
  } else if (b < 1e6) {
    std::snprintf(text, sizeof text, "%.1f KB", b / 1e3);
  } else if (b < 1e9) {
    std::snprintf(text, sizeof text, "%.1f MB", b / 1e6);
  } else {
    std::snprintf(text, sizeof text, "%.2f GB", b / 1e9);
  }
  return text;
}

std::string FormatDuration(double seconds) {
  char text[32];
  if (seconds < 60.0) {
    std::snprintf(text, sizeof text, "%.2f s", seconds);
  } else if (seconds < 3600.0) {
    const int minutes = static_cast<int>(seconds / 60.0);
    std::snprintf(text, sizeof text, "%dm %04.1fs", minutes, seconds - 60.0 * minutes);
  } else {
    const int hours = static_cast<int>(seconds / 3600.0);
    const int minutes = static_cast<int>(std::fmod(seconds, 3600.0) / 60.0);
    std::snprintf(text, sizeof text, "%dh %02dm", hours, minutes);
  }
  return text;
}

std::string FormatFixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

}  // namespace motionkb
