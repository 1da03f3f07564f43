// Whole revolutions of one lane group (a scalar, a SIMD batch or a CUDA thread), with the
// per-step observers kept in registers and handed to a sink at every Poincare section.
#pragma once

#include "rotorsweep/kernels/config.hpp"
#include "rotorsweep/kernels/observers.hpp"
#include "rotorsweep/kernels/rk4.hpp"
#include "rotorsweep/kernels/warp_batch.hpp"
#include "rotorsweep/kernels/warp_turns.hpp"

namespace rotorsweep::kernels {

/// Where a backend's lanes put what happens at a section: raw pointers (host or device), so
/// every backend records the same way whatever owns the memory. Lane i is relative to the
/// pointers.
template <class T>
struct lane_outputs {
  T* sections;             // [lane][sections_per_lane][4]
  double* contact_steps;   // steps that started in contact, since the last reset
  double* observed_steps;  // steps since the last reset
  unsigned char* flag;     // 1 = non-finite or runaway
  int sections_per_lane;
  int steps_per_rev;
  int first_rev;  // global index of the call's first revolution
  int transient;  // sections are recorded for global revolutions >= transient

  // The contact counters, like the max observers, count every revolution since the host last
  // reset them (after the transient): `transient` only places the kept sections, which may be
  // just the last few of the recorded revolutions (a map's period window).
  ROTORSWEEP_HD ROTORSWEEP_INLINE void record(long long i, int r, T x, T y, T vx, T vy, T contact,
                                              bool ok) const {
    if (!ok) flag[i] = 1;
    contact_steps[i] += static_cast<double>(contact);
    observed_steps[i] += steps_per_rev;
    const int k = first_rev + r - transient;
    if (k >= 0 && k < sections_per_lane) {
      T* o = sections + (i * sections_per_lane + k) * 4;
      o[0] = x;
      o[1] = y;
      o[2] = vx;
      o[3] = vy;
    }
  }
};

/// True where the lane is finite and inside the runaway bounds.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto lane_ok(const state4<T>& s, const lane_coeffs<T>& p) {
  const T r2 = radius2(s);
  const T v2 = s.vx * s.vx + s.vy * s.vy;
  // NaN and inf compare false, so they fail here too.
  return (r2 * p.inv_pos2 + v2 * p.inv_vel2) < T(1);
}

/// One revolution of N screened steps, observers on. Window = window_steps: a window of
/// steps that clear_of_ring_for_window clears (for every lane of a batch) is taken as matrix
/// steps with no screen per step, about half the cost of a free step; in a window it does not
/// clear for every lane, a lane it clears still takes the matrix steps, so a lane's path
/// depends on its own state alone. Window = 1: every step screened by itself.
/// matrix_step() advances s (and what rides along) by one matrix step; step(t0, th, t1, sc,
/// f0, cleared) by one step of rk4_step's kind, lanes in `cleared` known clear; stages(t0,
/// th, t1, f0) by the four stages of that step (a CUDA warp's threads at their own steps:
/// warp_revolution, when `warp`, the mask of the warp's threads that take part, is not 0).
template <int Blades, int Window, class T, class S, class Matrix, class Step, class Stages>
ROTORSWEEP_HD ROTORSWEEP_INLINE void screened_revolution(state4<T>& s, step_observers<T>& ob,
                                                         const lane_coeffs<T>& p, const linear_rk4<T>& lin,
                                                         const S* table, int blades, int N,
                                                         Matrix&& matrix_step, Step&& step, Stages&& stages,
                                                         unsigned warp) {
  static_assert(Window == 1 || Window == window_steps, "the table holds windows of window_steps");
#if defined(__CUDA_ARCH__) && ROTORSWEEP_CUDA_BATCH > 0
  if constexpr (std::is_arithmetic_v<T>) {
    if (warp != 0) {
      warp_revolution<Blades, Window>(s, ob, p, lin, table, blades, N, matrix_step, stages, warp);
      return;
    }
  }
#else
  (void)stages;
  (void)warp;
#endif
  const int stride = trig_per_blade * blades;
  const int sstride = static_cast<int>(screen_stride(Blades > 0 ? Blades : blades));
  ob.contact = T(0);
  const S* t = table;
  const S* sc = table + screen_offset(0, N, blades);
  int n = 0;
  if constexpr (Window > 1) {
    const int windows = N / Window;
    const S* ws = table + window_offset(0, N, blades);
    for (int w = 0; w < windows; ++w, ws += sstride) {
      const auto clear = clear_of_ring_for_window<Blades>(s, p, lin, ws, blades);
      if (all(clear)) {
        // No stage touches: the force observer and the contact count stay as they are.
        for (int k = 0; k < Window; ++k) {
          ob.max_r2 = max(radius2(s), ob.max_r2);
          matrix_step();
        }
      } else {
        for (int k = 0; k < Window; ++k) {
          const T r2 = radius2(s);
          T f0;
          step(t + 2 * stride * k, t + 2 * stride * k + stride, t + 2 * stride * (k + 1), sc + sstride * k,
               f0, clear);
          observe(ob, f0, r2);
        }
      }
      t += 2 * stride * Window;
      sc += sstride * Window;
    }
    n = windows * Window;
  }
  const auto none = T(0) != T(0);
  for (; n < N; ++n, t += 2 * stride, sc += sstride) {
    const T r2 = radius2(s);
    T f0;
    step(t, t + stride, t + 2 * stride, sc, f0, none);
    observe(ob, f0, r2);
  }
}

/// One revolution of N steps of the state alone, observers on (screened_revolution).
template <contact_law Law, int Blades, int Window = window_steps, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void base_revolution(state4<T>& s, step_observers<T>& ob,
                                                     const lane_coeffs<T>& p, const linear_rk4<T>& lin,
                                                     const S* table, int blades, int N, unsigned warp = 0) {
  screened_revolution<Blades, Window>(
      s, ob, p, lin, table, blades, N, [&] { linear_update(s, lin); },
      [&](const S* t0, const S* th, const S* t1, const S* sc, T& f0, const auto& cleared) {
        rk4_step<Law, Blades>(s, p, lin, t0, th, t1, sc, blades, f0, cleared);
      },
      [&](const S* t0, const S* th, const S* t1, T& f0) {
        rk4_stages<Law, Blades>(s, p, t0, th, t1, blades, f0);
      },
      warp);
}

/// Lanes outside `keep` become NaN.
template <class T, class Mask>
ROTORSWEEP_HD ROTORSWEEP_INLINE void poison_lanes(state4<T>& s, const Mask& keep) {
  const T nan(NAN);
  s.x = select(keep, s.x, nan);
  s.y = select(keep, s.y, nan);
  s.vx = select(keep, s.vx, nan);
  s.vy = select(keep, s.vy, nan);
}

/// At a section: lanes that are non-finite or ran away become NaN (and stay so); returns
/// the mask of good lanes.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto close_revolution(state4<T>& s, const lane_coeffs<T>& p) {
  const auto ok = lane_ok(s, p);
  poison_lanes(s, ok);
  return ok;
}

/// Blades > 0: blade count fixed at compile time; 0: taken from `blades`.
/// Advances `revs` revolutions of N steps each. table: [2N + 1][blades][3], then the screens.
/// sink(rev, state, observers, ok) runs at each section (phase 2 pi); the observers' contact
/// count restarts every revolution. Lanes that fail lane_ok become NaN and stay so. warp: a
/// CUDA warp's mask of the threads that call this together (screened_revolution), else 0.
template <contact_law Law, int Blades, int Window = window_steps, class T, class S, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_revolutions(state4<T>& s, step_observers<T>& ob,
                                                           const lane_coeffs<T>& p, const S* table,
                                                           int blades, int N, int revs, Sink&& sink,
                                                           unsigned warp = 0) {
  const auto lin = make_linear_rk4(p);
#if defined(__CUDA_ARCH__) && ROTORSWEEP_CUDA_BATCH > 0
  if constexpr (std::is_arithmetic_v<T>) {
    if (warp != 0) {
      // A warp's threads go from one revolution to the next each on its own (the same steps).
      warp_revolutions<Blades, Window>(
          s, ob, p, lin, table, blades, N, revs, [&] { linear_update(s, lin); },
          [&](const S* t0, const S* th, const S* t1, T& f0) {
            rk4_stages<Law, Blades>(s, p, t0, th, t1, blades, f0);
          },
          [&](int r) {
            const auto ok = close_revolution(s, p);
            sink(r, s, ob, ok);
          },
          warp);
      return;
    }
  }
#endif
  for (int r = 0; r < revs; ++r) {
    base_revolution<Law, Blades, Window>(s, ob, p, lin, table, blades, N, warp);
    const auto ok = close_revolution(s, p);
    sink(r, s, ob, ok);
  }
}

/// The twin's step at a section: ln(d / eps) into log_sum and w back to distance eps from s
/// (scaled state x/delta, v/(delta w_n)); a twin that collapsed onto s (d = 0, or NaN) is
/// re-seeded along u = (1, 1, 1, 1)/2 and adds nothing.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void renormalise_twin(const state4<T>& s, state4<T>& w, T& log_sum,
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

/// The twin method of the paper: a second state w = s + eps u integrated beside s in the same
/// lane and renormalised to distance eps (scaled state x/delta, v/(delta w_n)) at every
/// section; log_sum accumulates ln(d / eps). A twin that collapses onto its base (d = 0) is
/// re-seeded along u = (1, 1, 1, 1)/2.
template <contact_law Law, int Blades, int Window = window_steps, class T, class S, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_twin_revolutions(state4<T>& s, state4<T>& w, T& log_sum,
                                                                step_observers<T>& ob,
                                                                const lane_coeffs<T>& p, const S* table,
                                                                int blades, int N, int revs, const T& eps,
                                                                Sink&& sink) {
  const auto lin = make_linear_rk4(p);
  for (int r = 0; r < revs; ++r) {
    // Base and twin do not interact within a revolution: one after the other keeps each loop
    // as lean as the plain one (interleaved, the scalar loop ran out of registers: 2.7x).
    base_revolution<Law, Blades, Window>(s, ob, p, lin, table, blades, N);
    step_observers<T> twin_ob{T(0), T(0), T(0)};  // the twin's own, not reported
    base_revolution<Law, Blades, Window>(w, twin_ob, p, lin, table, blades, N);
    const auto ok = close_revolution(s, p);
    renormalise_twin(s, w, log_sum, p.inv_dl, p.inv_dv, eps);
    sink(r, s, ob, ok);
  }
}

/// The variational method: V tangent vectors integrated with the Jacobian beside the state
/// and re-orthonormalised every revolution (modified Gram-Schmidt, i.e. QR, in the scaled
/// state); log_r[j] accumulates ln |R_jj|, the spectrum once divided by the time. V = 4
/// gives the full spectrum; V = 1 only the largest exponent, and the first vector's sum is
/// the same either way (no other vector enters it).
template <contact_law Law, int Blades, int V, int Window = window_steps, class T, class S, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_variational_revolutions(
    state4<T>& s, state4<T>* y, T* log_r, step_observers<T>& ob, const lane_coeffs<T>& p, const S* table,
    int blades, int N, int revs, Sink&& sink, unsigned warp = 0) {
  using std::log;
  using std::sqrt;
  const auto lin = make_linear_rk4(p);
  for (int r = 0; r < revs; ++r) {
    screened_revolution<Blades, Window>(
        s, ob, p, lin, table, blades, N,
        [&] {
          linear_update(s, lin);
          for (int v = 0; v < V; ++v) linear_update(y[v], lin);
        },
        [&](const S* t0, const S* th, const S* t1, const S* sc, T& f0, const auto& cleared) {
          rk4_step_tangent<Law, Blades, V>(s, y, p, lin, t0, th, t1, sc, blades, f0, cleared);
        },
        [&](const S* t0, const S* th, const S* t1, T& f0) {
          rk4_tangent_stages<Law, Blades, V>(s, y, p, t0, th, t1, blades, f0);
        },
        warp);
    const auto ok = close_revolution(s, p);
    // Gram-Schmidt in the scaled state: (x, y) / delta, (vx, vy) / (delta w_n).
    const T wl = p.inv_dl * p.inv_dl, wv = p.inv_dv * p.inv_dv;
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
    sink(r, s, ob, ok);
  }
}

}  // namespace rotorsweep::kernels

#include <type_traits>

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

/// Which Lyapunov computation rides along with the state: nothing, a twin, 4 tangent vectors
/// (the spectrum) or 1 tangent vector (the largest exponent).
enum class lyapunov_mode { none, twin, variational, tangent };

/// Tangent vectors integrated in a mode.
ROTORSWEEP_HD ROTORSWEEP_INLINE constexpr int tangents_of(lyapunov_mode m) {
  return m == lyapunov_mode::variational ? 4 : m == lyapunov_mode::tangent ? 1 : 0;
}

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
/// backend's loop body and a CUDA thread's whole work; the CUDA twin method puts base and
/// twin in two threads instead, cuda/cuda_backend.cu). warp: as in integrate_revolutions.
template <contact_law Law, int Blades, lyapunov_mode Mode, int Window = window_steps, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void advance_lane(const soa_lanes<T>& d, long long i, const T* table,
                                                  int blades, int N, int revs, const lane_outputs<T>& out,
                                                  T eps, unsigned warp = 0) {
  const lane_coeffs<T> p = load_lane_coeffs(d, i);
  state4<T> s{d.x[i], d.y[i], d.vx[i], d.vy[i]};
  step_observers<T> ob{d.max_force_h[i], d.max_r2[i], T(0)};
  auto sink = [&](int r, const state4<T>& st, const step_observers<T>& o, bool ok) {
    out.record(i, r, st.x, st.y, st.vx, st.vy, o.contact, ok);
  };
  if constexpr (Mode == lyapunov_mode::twin) {
    state4<T> w{d.tx[i], d.ty[i], d.tvx[i], d.tvy[i]};
    T logs(0);
    integrate_twin_revolutions<Law, Blades, Window>(s, w, logs, ob, p, table, blades, N, revs, eps, sink);
    d.tx[i] = w.x;
    d.ty[i] = w.y;
    d.tvx[i] = w.vx;
    d.tvy[i] = w.vy;
    d.log_sum[i] += static_cast<double>(logs);
  } else if constexpr (tangents_of(Mode) > 0) {
    (void)eps;
    constexpr int V = tangents_of(Mode);
    state4<T> y[V];
    for (int v = 0; v < V; ++v)
      y[v] = {d.tangent[4 * v][i], d.tangent[4 * v + 1][i], d.tangent[4 * v + 2][i], d.tangent[4 * v + 3][i]};
    T lr[V];
    for (int v = 0; v < V; ++v) lr[v] = T(0);
    integrate_variational_revolutions<Law, Blades, V, Window>(s, y, lr, ob, p, table, blades, N, revs, sink,
                                                              warp);
    for (int v = 0; v < V; ++v) {
      d.tangent[4 * v][i] = y[v].x;
      d.tangent[4 * v + 1][i] = y[v].y;
      d.tangent[4 * v + 2][i] = y[v].vx;
      d.tangent[4 * v + 3][i] = y[v].vy;
      d.log_r[v][i] += static_cast<double>(lr[v]);
    }
  } else {
    (void)eps;
    integrate_revolutions<Law, Blades, Window>(s, ob, p, table, blades, N, revs, sink, warp);
  }
  store_lane(d, i, s, ob);
}

#if defined(__CUDACC__)
/// advance_lane's plain mode for a thread of a warp in turns (warp_turns.hpp), the table's
/// parts given as offsets (a kernel parameter, so that no thread forms them again from N).
template <contact_law Law, int Blades, int Window = window_steps, class T>
__device__ __forceinline__ void advance_lane_in_turns(const soa_lanes<T>& d, long long i,
                                                      const turn_tables<T>& tb, int blades, int N, int revs,
                                                      const lane_outputs<T>& out) {
  const lane_coeffs<T> p = load_lane_coeffs(d, i);
  const auto lin = make_linear_rk4(p);
  state4<T> s{d.x[i], d.y[i], d.vx[i], d.vy[i]};
  step_observers<T> ob{d.max_force_h[i], d.max_r2[i], T(0)};
  warp_turns<Law, Blades, Window>(
      s, ob, p, lin, tb, blades, N, revs, [&] { linear_update(s, lin); },
      [&](int r) {
        const bool ok = close_revolution(s, p);
        out.record(i, r, s.x, s.y, s.vx, s.vy, ob.contact, ok);
      });
  store_lane(d, i, s, ob);
}
#endif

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

/// Calls f(mode_constant) for the runtime Lyapunov mode.
template <class F>
inline void dispatch_lyapunov(lyapunov_mode mode, F&& f) {
  switch (mode) {
    case lyapunov_mode::none:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::none>{});
      break;
    case lyapunov_mode::twin:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::twin>{});
      break;
    case lyapunov_mode::variational:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::variational>{});
      break;
    case lyapunov_mode::tangent:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::tangent>{});
      break;
  }
}

}  // namespace rotorsweep::kernels
