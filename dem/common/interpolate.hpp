#pragma once
// Linear interpolation in a table, the one shared by the FE study, the commands and the reports.
#include <cmath>
#include <cstddef>
#include <vector>

namespace densa::inline common {

// y(x) at `at` for increasing x, linear between the points; NaN outside the table.
inline double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  for (std::size_t k = 1; k < x.size(); ++k)
    if (x[k - 1] <= at && at <= x[k]) return y[k - 1] + (at - x[k - 1]) / (x[k] - x[k - 1]) * (y[k] - y[k - 1]);
  return NAN;
}

}  // namespace densa::inline common
