// Whole revolutions of one lane group (a scalar, a SIMD batch or a GPU thread), with the
// per-step observers kept in registers and handed to a sink at every Poincare section.
#pragma once

#include <type_traits>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/core/lanes.hpp"
#include "rotorsweep/kernels/core/lyapunov.hpp"
#include "rotorsweep/kernels/core/schedule.hpp"
#include "rotorsweep/kernels/rotor/observers.hpp"
#include "rotorsweep/kernels/rotor/rk4.hpp"

namespace rotorsweep::kernels {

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
/// th, t1, f0) by the four stages of that step, for a schedule that takes the revolution
/// itself (Sched::takes_revolutions: the CUDA backend's batched warps).
template <int Blades, int Window, class Sched, class T, class S, class Matrix, class Step, class Stages>
ROTORSWEEP_HD ROTORSWEEP_INLINE void screened_revolution(const Sched& sched, state4<T>& s,
                                                         step_observers<T>& ob, const lane_coeffs<T>& p,
                                                         const linear_rk4<T>& lin, const S* table, int blades,
                                                         int N, Matrix&& matrix_step, Step&& step,
                                                         Stages&& stages) {
  static_assert(Window == 1 || Window == window_steps, "the table holds windows of window_steps");
  using Reads = typename Sched::reads;
  if constexpr (Sched::takes_revolutions) {
    if (sched.active()) {
      sched.template revolution<Blades, Window>(s, ob, p, lin, table, blades, N, matrix_step, stages);
      return;
    }
  } else {
    (void)sched;
    (void)stages;
  }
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
      const auto clear = clear_of_ring_for_window<Blades, Reads>(s, p, lin, ws, blades);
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
template <contact_law Law, int Blades, int Window = window_steps, class Sched = lane_schedule, class T,
          class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void base_revolution(state4<T>& s, step_observers<T>& ob,
                                                     const lane_coeffs<T>& p, const linear_rk4<T>& lin,
                                                     const S* table, int blades, int N,
                                                     const Sched& sched = {}) {
  using Reads = typename Sched::reads;
  screened_revolution<Blades, Window>(
      sched, s, ob, p, lin, table, blades, N, [&] { linear_update(s, lin); },
      [&](const S* t0, const S* th, const S* t1, const S* sc, T& f0, const auto& cleared) {
        rk4_step<Law, Blades, Reads>(s, p, lin, t0, th, t1, sc, blades, f0, cleared);
      },
      [&](const S* t0, const S* th, const S* t1, T& f0) {
        rk4_stages<Law, Blades, Reads>(s, p, t0, th, t1, blades, f0);
      });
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
/// count restarts every revolution. Lanes that fail lane_ok become NaN and stay so. A
/// schedule that takes revolutions runs them back to back, each lane on its own.
template <contact_law Law, int Blades, int Window = window_steps, class Sched = lane_schedule, class T,
          class S, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_revolutions(state4<T>& s, step_observers<T>& ob,
                                                           const lane_coeffs<T>& p, const S* table,
                                                           int blades, int N, int revs, Sink&& sink,
                                                           const Sched& sched = {}) {
  const auto lin = make_linear_rk4(p);
  if constexpr (Sched::takes_revolutions) {
    if (sched.active()) {
      using Reads = typename Sched::reads;
      sched.template revolutions<Blades, Window>(
          s, ob, p, lin, table, blades, N, revs, [&] { linear_update(s, lin); },
          [&](const S* t0, const S* th, const S* t1, T& f0) {
            rk4_stages<Law, Blades, Reads>(s, p, t0, th, t1, blades, f0);
          },
          [&](int r) {
            const auto ok = close_revolution(s, p);
            sink(r, s, ob, ok);
          });
      return;
    }
  }
  for (int r = 0; r < revs; ++r) {
    base_revolution<Law, Blades, Window>(s, ob, p, lin, table, blades, N, sched);
    const auto ok = close_revolution(s, p);
    sink(r, s, ob, ok);
  }
}

/// The twin method of the paper: a second state w = s + eps u integrated beside s in the same
/// lane and renormalised to distance eps (scaled state x/delta, v/(delta w_n)) at every
/// section; log_sum (the lane's running sum, in double) accumulates ln(d / eps). A twin that
/// collapses onto its base (d = 0) is re-seeded along u = (1, 1, 1, 1)/2.
template <contact_law Law, int Blades, int Window = window_steps, class T, class Acc, class S, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_twin_revolutions(state4<T>& s, state4<T>& w, Acc& log_sum,
                                                                step_observers<T>& ob,
                                                                const lane_coeffs<T>& p, const S* table,
                                                                int blades, int N, int revs, const T& eps,
                                                                Sink&& sink) {
  const auto lin = make_linear_rk4(p);
  for (int r = 0; r < revs; ++r) {
    // Base and twin do not interact within a revolution: one after the other keeps each loop
    // as lean as the plain one (interleaved, the scalar loop ran out of registers).
    base_revolution<Law, Blades, Window>(s, ob, p, lin, table, blades, N);
    step_observers<T> twin_ob{T(0), T(0), T(0)};  // the twin's own, not reported
    base_revolution<Law, Blades, Window>(w, twin_ob, p, lin, table, blades, N);
    const auto ok = close_revolution(s, p);
    renormalise_twin(s, w, log_sum, p.inv_dl, p.inv_dv, eps);
    sink(r, s, ob, ok);
  }
}

/// The variational method: V tangent vectors integrated with the Jacobian beside the state
/// and re-orthonormalised every revolution (orthonormalise); V = 4 gives the full spectrum,
/// V = 1 only the largest exponent. log_r: the running sums, in double.
template <contact_law Law, int Blades, int V, int Window = window_steps, class Sched = lane_schedule, class T,
          class Acc, class S, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_variational_revolutions(
    state4<T>& s, state4<T>* y, Acc* log_r, step_observers<T>& ob, const lane_coeffs<T>& p, const S* table,
    int blades, int N, int revs, Sink&& sink, const Sched& sched = {}) {
  using Reads = typename Sched::reads;
  const auto lin = make_linear_rk4(p);
  for (int r = 0; r < revs; ++r) {
    screened_revolution<Blades, Window>(
        sched, s, ob, p, lin, table, blades, N,
        [&] {
          linear_update(s, lin);
          for (int v = 0; v < V; ++v) linear_update(y[v], lin);
        },
        [&](const S* t0, const S* th, const S* t1, const S* sc, T& f0, const auto& cleared) {
          rk4_step_tangent<Law, Blades, V, Reads>(s, y, p, lin, t0, th, t1, sc, blades, f0, cleared);
        },
        [&](const S* t0, const S* th, const S* t1, T& f0) {
          rk4_tangent_stages<Law, Blades, V, Reads>(s, y, p, t0, th, t1, blades, f0);
        });
    const auto ok = close_revolution(s, p);
    orthonormalise<V>(y, log_r, p.inv_dl, p.inv_dv);
    sink(r, s, ob, ok);
  }
}

}  // namespace rotorsweep::kernels
