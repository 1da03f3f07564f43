// The one table of a lane's state fields: every per-lane array of an ensemble, its row in a
// backend's buffers, the kernels' pointer for it and when a device backend moves it. The
// ensemble's allocation, the CPU backends' views and the CUDA backend's upload, view and
// collection all walk it.
#pragma once

#include <cstddef>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"

namespace rotorsweep {

/// When a field crosses the bus: always, only while the coefficients are not on the device
/// yet (never back), with the twins, or with the first V tangent vectors.
enum class field_use { always, coefficient, twin, tangent };

/// Rows of T fields and of double counters in the device buffers.
inline constexpr int value_rows = 4 + kernels::coeff_count + 2 + 4 + 16;
inline constexpr int count_rows = 2 + 1 + 4;

/// f(row, the ensemble's array, the kernels' pointer for it, use, index within its group)
/// for every T field, in row order.
template <class T, class F>
void for_each_value_field(ensemble<T>& e, kernels::soa_lanes<T>& d, F&& f) {
  int row = 0;
  f(row++, e.x, d.x, field_use::always, 0);
  f(row++, e.y, d.y, field_use::always, 0);
  f(row++, e.vx, d.vx, field_use::always, 0);
  f(row++, e.vy, d.vy, field_use::always, 0);
  for (int c = 0; c < kernels::coeff_count; ++c)
    f(row++, e.coeffs[c], d.coeffs[c], field_use::coefficient, c);
  f(row++, e.max_force_h, d.max_force_h, field_use::always, 0);
  f(row++, e.max_r2, d.max_r2, field_use::always, 0);
  f(row++, e.tx, d.tx, field_use::twin, 0);
  f(row++, e.ty, d.ty, field_use::twin, 1);
  f(row++, e.tvx, d.tvx, field_use::twin, 2);
  f(row++, e.tvy, d.tvy, field_use::twin, 3);
  for (int k = 0; k < 16; ++k) f(row++, e.tangent[k], d.tangent[k], field_use::tangent, k / 4);
}

/// The same for the double counters: contact and observed steps, the twin's log sum, the
/// tangents' log sums.
template <class T, class F>
void for_each_count_field(ensemble<T>& e, kernels::soa_lanes<T>& d, kernels::lane_outputs<T>& out, F&& f) {
  int row = 0;
  f(row++, e.contact_steps, out.contact_steps, field_use::always, 0);
  f(row++, e.observed_steps, out.observed_steps, field_use::always, 0);
  f(row++, e.log_sum, d.log_sum, field_use::twin, 0);
  for (int v = 0; v < 4; ++v) f(row++, e.log_r[v], d.log_r[v], field_use::tangent, v);
}

/// Whether a field of `use` (index within its group) moves in `mode`.
inline bool field_moves(field_use use, int index, kernels::lyapunov_mode mode) {
  switch (use) {
    case field_use::always:
    case field_use::coefficient:
      return true;
    case field_use::twin:
      return mode == kernels::lyapunov_mode::twin;
    case field_use::tangent:
      return index < kernels::tangents_of(mode);
  }
  return false;
}

}  // namespace rotorsweep
