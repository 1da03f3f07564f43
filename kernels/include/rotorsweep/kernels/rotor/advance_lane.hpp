// One lane of structure-of-arrays storage advanced by whole revolutions, and compile-time
// constants for the model's runtime choices: what the scalar backend and a GPU thread run.
#pragma once

#include <type_traits>

#include "rotorsweep/kernels/core/lanes.hpp"
#include "rotorsweep/kernels/core/schedule.hpp"
#include "rotorsweep/kernels/rotor/revolution.hpp"

namespace rotorsweep::kernels {

/// Raw pointers (host or device) to structure-of-arrays lane storage.
template <class T>
struct soa_lanes {
  T* x;
  T* y;
  T* vx;
  T* vy;
  T* coeffs[coeff_count];
  T* max_force_h;
  T* max_r2;
  // Lyapunov twins (only with Twin = true): the twin state and sum ln(d / eps).
  T* tx;
  T* ty;
  T* tvx;
  T* tvy;
  double* log_sum;
  // Tangents (Mode = variational: 4 vectors, tangent: the first only) x 4 components, and
  // sum ln |R_jj|.
  T* tangent[16];
  double* log_r[4];
};

/// Lane i's coefficients from SoA storage.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE lane_coeffs<T> load_lane_coeffs(const soa_lanes<T>& d, long long i) {
  lane_coeffs<T> p;
  int f = 0;
#define ROTORSWEEP_LOAD_FIELD(name) p.name = d.coeffs[f++][i];
  ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_LOAD_FIELD)
#undef ROTORSWEEP_LOAD_FIELD
  return p;
}

/// Lane i's state and running observers back into SoA storage.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void store_lane(const soa_lanes<T>& d, long long i, const state4<T>& s,
                                                const step_observers<T>& ob) {
  d.x[i] = s.x;
  d.y[i] = s.y;
  d.vx[i] = s.vx;
  d.vy[i] = s.vy;
  d.max_force_h[i] = ob.max_force_h;
  d.max_r2[i] = ob.max_r2;
}

/// Advances lane i of SoA storage by `revs` revolutions, one lane per call (the scalar
/// backend's loop body and a GPU thread's whole work; the CUDA twin method puts base and
/// twin in two threads instead). sched: as in integrate_revolutions.
template <contact_law Law, int Blades, lyapunov_mode Mode, int Window = window_steps,
          class Sched = lane_schedule, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void advance_lane(const soa_lanes<T>& d, long long i, const T* table,
                                                  int blades, int N, int revs, const lane_outputs<T>& out,
                                                  T eps, const Sched& sched = {}) {
  const lane_coeffs<T> p = load_lane_coeffs(d, i);
  state4<T> s{d.x[i], d.y[i], d.vx[i], d.vy[i]};
  step_observers<T> ob{d.max_force_h[i], d.max_r2[i], T(0)};
  auto sink = [&](int r, const state4<T>& st, const step_observers<T>& o, bool ok) {
    out.record(i, r, st.x, st.y, st.vx, st.vy, o.contact, ok);
  };
  if constexpr (Mode == lyapunov_mode::twin) {
    state4<T> w{d.tx[i], d.ty[i], d.tvx[i], d.tvy[i]};
    double logs = d.log_sum[i];
    integrate_twin_revolutions<Law, Blades, Window>(s, w, logs, ob, p, table, blades, N, revs, eps, sink);
    d.tx[i] = w.x;
    d.ty[i] = w.y;
    d.tvx[i] = w.vx;
    d.tvy[i] = w.vy;
    d.log_sum[i] = logs;
  } else if constexpr (tangents_of(Mode) > 0) {
    (void)eps;
    constexpr int V = tangents_of(Mode);
    state4<T> y[V];
    for (int v = 0; v < V; ++v)
      y[v] = {d.tangent[4 * v][i], d.tangent[4 * v + 1][i], d.tangent[4 * v + 2][i], d.tangent[4 * v + 3][i]};
    double lr[V];
    for (int v = 0; v < V; ++v) lr[v] = d.log_r[v][i];
    integrate_variational_revolutions<Law, Blades, V, Window>(s, y, lr, ob, p, table, blades, N, revs, sink,
                                                              sched);
    for (int v = 0; v < V; ++v) {
      d.tangent[4 * v][i] = y[v].x;
      d.tangent[4 * v + 1][i] = y[v].y;
      d.tangent[4 * v + 2][i] = y[v].vx;
      d.tangent[4 * v + 3][i] = y[v].vy;
      d.log_r[v][i] = lr[v];
    }
  } else {
    (void)eps;
    integrate_revolutions<Law, Blades, Window>(s, ob, p, table, blades, N, revs, sink, sched);
  }
  store_lane(d, i, s, ob);
}

/// Calls f(law_constant, blades_constant) with compile-time constants for the runtime law and
/// blade count (3 blades unrolled, any other count through the runtime loop).
template <class F>
inline void dispatch_model(contact_law law, int blades, F&& f) {
  auto with_law = [&](auto lc) {
    if (blades == 3)
      f(lc, std::integral_constant<int, 3>{});
    else
      f(lc, std::integral_constant<int, 0>{});
  };
  switch (law) {
    case contact_law::linear:
      with_law(std::integral_constant<contact_law, contact_law::linear>{});
      break;
    case contact_law::exp:
      with_law(std::integral_constant<contact_law, contact_law::exp>{});
      break;
    case contact_law::exp0:
      with_law(std::integral_constant<contact_law, contact_law::exp0>{});
      break;
  }
}

}  // namespace rotorsweep::kernels
