#include "base/statistics.h"

#include <algorithm>

namespace motionkb {

double Median(std::vector<double> samples) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const size_t n = samples.size();
  return n % 2 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
}

double QuantileOfSorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double clamped = std::clamp(q, 0.0, 1.0);
  return sorted[static_cast<size_t>(clamped * static_cast<double>(sorted.size() - 1))];
}

}  // namespace motionkb
