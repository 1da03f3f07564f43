// The Lyapunov methods' steps at a section, on any lane group: the twin's renormalisation
// and the tangent vectors' re-orthonormalisation, both in a scaled state (positions times
// inv_dl, velocities times inv_dv).
#pragma once

#include <cmath>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/core/lanes.hpp"

namespace rotorsweep::kernels {

/// The twin's step at a section: ln(d / eps) into log_sum and w back to distance eps from s
/// (scaled state x/delta, v/(delta w_n)); a twin that collapsed onto s (d = 0, or NaN) is
/// re-seeded along u = (1, 1, 1, 1)/2 and adds nothing. log_sum is the lane's running sum in
/// double, one addition per section, so that it does not depend on how the revolutions were
/// split into calls (threads, batch sizes, GPU launches).
template <class T, class Acc>
ROTORSWEEP_HD ROTORSWEEP_INLINE void renormalise_twin(const state4<T>& s, state4<T>& w, Acc& log_sum,
                                                      const T& inv_dl, const T& inv_dv, const T& eps) {
  using std::log;
  using std::sqrt;
  const T dx = (w.x - s.x) * inv_dl, dy = (w.y - s.y) * inv_dl;
  const T dvx = (w.vx - s.vx) * inv_dv, dvy = (w.vy - s.vy) * inv_dv;
  const T d = sqrt(dx * dx + dy * dy + dvx * dvx + dvy * dvy);
  const auto good = d > T(0);
  const T k = select(good, eps / d, T(0));
  const T half = T(0.5) * eps;
  w.x = s.x + select(good, (w.x - s.x) * k, half / inv_dl);
  w.y = s.y + select(good, (w.y - s.y) * k, half / inv_dl);
  w.vx = s.vx + select(good, (w.vx - s.vx) * k, half / inv_dv);
  w.vy = s.vy + select(good, (w.vy - s.vy) * k, half / inv_dv);
  log_sum += select(good, log(d / eps), T(0));
}

/// Modified Gram-Schmidt (QR) of V tangent vectors in the scaled state; log_r[j] accumulates
/// ln |R_jj|, the spectrum once divided by the time. The first vector's sum does not depend
/// on the others, so V = 1 gives the largest exponent alone. log_r: running sums in double,
/// as renormalise_twin's.
template <int V, class T, class Acc>
ROTORSWEEP_HD ROTORSWEEP_INLINE void orthonormalise(state4<T>* y, Acc* log_r, const T& inv_dl,
                                                    const T& inv_dv) {
  using std::log;
  using std::sqrt;
  const T wl = inv_dl * inv_dl, wv = inv_dv * inv_dv;
  auto dot = [&](const state4<T>& a, const state4<T>& b) {
    return wl * (a.x * b.x + a.y * b.y) + wv * (a.vx * b.vx + a.vy * b.vy);
  };
  for (int j = 0; j < V; ++j) {
    for (int i = 0; i < j; ++i) {
      const T c = dot(y[i], y[j]);
      y[j] = {y[j].x - c * y[i].x, y[j].y - c * y[i].y, y[j].vx - c * y[i].vx, y[j].vy - c * y[i].vy};
    }
    const T norm = sqrt(dot(y[j], y[j]));
    const T inv = T(1) / norm;
    y[j] = {y[j].x * inv, y[j].y * inv, y[j].vx * inv, y[j].vy * inv};
    log_r[j] += log(norm);
  }
}

}  // namespace rotorsweep::kernels
