/// \file
/// Analysis of recorded Poincare sections (DESIGN 2 "Periods").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rotorsweep/params.hpp"

namespace rotorsweep {

/// Settings of period detection.
struct period_settings {
  double tol = 1e-6;  // in the scaled state (section_scale)
  int max_period = 32;
};

/// The scale of each section component that periods and attractors compare in: delta,
/// delta, delta w_n, delta w_n of the rotor; 1 for a plain model's own state.
std::array<double, 4> section_scale(const model_params& p);

/// The smallest p <= max_period (and <= sections / 2) such that every recorded section
/// matches the one p revolutions later within tol (largest component of the scaled
/// difference); 0 = not periodic (quasi-periodic, chaotic, not settled, or non-finite).
/// sections: [count][4] x, y, vx, vy.
int detect_period(const double* sections, int count, const model_params& p, const period_settings& s);

/// detect_period for every lane of a [lanes][sections][4] array whose lane l has the model
/// params[l / starts].
std::vector<std::int32_t> detect_periods(const std::vector<double>& sections, int sections_per_lane,
                                         const std::vector<model_params>& params, int starts,
                                         const period_settings& s);

}  // namespace rotorsweep
