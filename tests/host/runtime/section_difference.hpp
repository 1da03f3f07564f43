// The tests' measure of two section arrays' difference: the largest difference in the scaled
// state (positions over d, velocities over v), relative to the reference's largest scaled
// magnitude.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace rotorsweep::testing {

inline double scaled_relative_difference(const std::vector<double>& a, const std::vector<double>& ref,
                                         double d, double v) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double sc = (i % 4) < 2 ? d : v;
    num = std::max(num, std::fabs(a[i] - ref[i]) / sc);
    den = std::max(den, std::fabs(ref[i]) / sc);
  }
  return num / den;
}

}  // namespace rotorsweep::testing
