#include "rotorsweep/analysis.hpp"

#include <cmath>

namespace rotorsweep {

int detect_period(const double* sec, int count, const model_params& p, const period_settings& s) {
  const double d = p.R - p.L;
  const double scale[4] = {d, d, d * p.omega_n(), d * p.omega_n()};
  for (int i = 0; i < 4 * count; ++i)
    if (!std::isfinite(sec[i])) return 0;
  for (int per = 1; per <= s.max_period && 2 * per <= count; ++per) {
    bool ok = true;
    for (int i = 0; ok && i + per < count; ++i)
      for (int c = 0; c < 4; ++c)
        if (!(std::fabs(sec[4 * (i + per) + c] - sec[4 * i + c]) / scale[c] < s.tol)) {
          ok = false;
          break;
        }
    if (ok) return per;
  }
  return 0;
}

std::vector<std::int32_t> detect_periods(const std::vector<double>& sections, int S,
                                         const std::vector<model_params>& params, int starts,
                                         const period_settings& s) {
  const std::size_t lanes = params.size() * static_cast<std::size_t>(starts);
  std::vector<std::int32_t> out(lanes);
  for (std::size_t l = 0; l < lanes; ++l)
    out[l] = detect_period(sections.data() + l * S * 4, S, params[l / starts], s);
  return out;
}

}  // namespace rotorsweep
