#pragma once
// Order statistics over samples, for the benchmarks' medians and the quality measures.

#include <vector>

namespace motionkb {

// The median of `samples` (the mean of the middle two for an even count); 0 for none. Takes
// the vector by value because it sorts it.
double Median(std::vector<double> samples);

// The sample at quantile `q` in [0, 1], nearest-rank below (`q * (n - 1)` rounded down), of
// samples sorted ascending; 0 for none.
double QuantileOfSorted(const std::vector<double>& sorted, double q);

}  // namespace motionkb
