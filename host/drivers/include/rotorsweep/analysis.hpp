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

/// Settling of adaptive maps (docs/numerics.md "Adaptive maps"): a lane whose sections repeat
/// with a period p <= max_period is settled and stops; its exponents come from the Floquet
/// multipliers of one period.
struct adaptive_settings {
  bool enabled = false;
  int max_period = 8;
  // Largest component of the scaled difference of sections p apart, relative to the orbit's
  // size (the largest scaled component of its sections, at least 1e-12).
  double tol = 1e-9;
  int repeats = 16;  // consecutive section pairs p apart that must all agree
  /// Sections a lane must have behind it before it can settle.
  int history() const { return repeats + max_period; }
};

/// The smallest p <= s.max_period whose last s.repeats section pairs p apart agree within
/// s.tol relative to the orbit's size (the largest scaled component of the sections), or 0. sections: the
/// lane's last `count` sections, [count][4], oldest first; needs count >= s.repeats + p.
int settled_period(const double* sections, int count, const model_params& p, const adaptive_settings& s);

/// Floquet exponents ln |mu| / time of the dim x dim monodromy matrix m (column-major: m[c * dim
/// + r] is row r of column c), descending, into out[0..dim). NaN when m is not finite.
void floquet_exponents(const double* m, int dim, double time, double* out);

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
