// Batched warps: the threads of a CUDA warp each at their own step of a revolution, taking
// the four RK4 stages together in batches instead of in lockstep. The per-thread moves are
// written once, for the GPU's warp loop and for its emulation on the CPU (the tests check
// the emulated warp's bits against lone lanes).
#pragma once

#include "device_reads.hpp"
#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/rotor/observers.hpp"
#include "rotorsweep/kernels/rotor/rk4.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"
#include "tuning.hpp"

namespace rotorsweep::cuda {

using namespace rotorsweep::kernels;

/// The parts of a revolution's table a batched thread reads: the threads of a warp are at
/// different steps, so each forms its own addresses. Offsets are unsigned 32-bit element
/// counts from the table (the CUDA backend refuses a table of 2^32 elements or more): a
/// thread's address is then one 32-bit multiply-add and one widening multiply-add from the
/// table pointer, a kernel parameter. (With 64-bit bases, formed again from N under the
/// register cap, a profiled build spent 13-20 integer instructions before each screen's
/// loads.)
template <class S>
struct batch_tables {
  const S* table;    // stage phase k at table + k * stride
  unsigned screens;  // step n's screen at table + screens + n * sstride
  unsigned windows;  // window w's screen at table + windows + w * sstride
  int stride;        // trig_per_blade * blades
  int sstride;       // screen_stride(blades)
};

template <int Blades, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE batch_tables<S> make_batch_tables(const S* table, int blades, int N) {
  const int nb = Blades > 0 ? Blades : blades;
  return {table, static_cast<unsigned>(screen_offset(0, N, nb)),
          static_cast<unsigned>(window_offset(0, N, nb)), trig_per_blade * nb,
          static_cast<int>(screen_stride(nb))};
}

/// Where one thread of a batched warp is in its revolution.
struct batch_place {
  int n = 0;           // the next step
  int dirty = 0;       // steps left of a window that did not clear: screened one by one
  bool wants = false;  // step n needs the stages
};

/// What one thread did in one move (for the emulation's cost count).
struct batch_moved {
  int windows = 0;             // cleared windows taken as matrix steps
  bool window_failed = false;  // a window screen that did not clear
  bool screened = false;       // a step screen
  bool matrix = false;         // a step screen that cleared, and its matrix step
};

/// Whether the waiting threads take their stages this turn.
ROTORSWEEP_HD ROTORSWEEP_INLINE bool batch_goes(const batch_schedule& b, int waiting, int live, int held) {
  return waiting > 0 && (waiting >= (live < b.batch ? live : b.batch) || held >= b.wait);
}

/// A thread that does not wait moves on: up to b.run cleared windows, or one screened step
/// (a matrix step where the step's screen clears it, else it waits for the stages from now
/// on). The same screens and steps on the same values as screened_revolution's lockstep.
template <int Blades, int Window, class T, class S, class Matrix>
ROTORSWEEP_HD ROTORSWEEP_INLINE batch_moved batch_move(batch_place& q, state4<T>& s, step_observers<T>& ob,
                                                       const lane_coeffs<T>& p, const linear_rk4<T>& lin,
                                                       const batch_tables<S>& tb, int blades, int N, int run,
                                                       Matrix&& matrix_step) {
  // Strides are compile-time constants where the blade count is.
  const int sstride = Blades > 0 ? static_cast<int>(screen_stride(Blades)) : tb.sstride;
  batch_moved m;
  for (;;) {
    if constexpr (Window > 1) {
      if (q.dirty == 0 && static_cast<unsigned>(q.n) < static_cast<unsigned>(N) / Window * Window) {
        const int w = static_cast<int>(static_cast<unsigned>(q.n) / Window);
        if (clear_of_ring_for_window<Blades, device_reads>(
                s, p, lin, tb.table + (tb.windows + static_cast<unsigned>(w) * sstride), blades)) {
          // No stage touches: the force observer and the contact count stay as they are.
          for (int j = 0; j < Window; ++j) {
            ob.max_r2 = max(radius2(s), ob.max_r2);
            matrix_step();
          }
          q.n += Window;
          if (++m.windows < run && q.n < N) continue;
          return m;
        }
        q.dirty = Window;
        m.window_failed = true;
      }
    }
    m.screened = true;
    const T r2 = radius2(s);
    if (clear_of_ring<Blades, device_reads>(
            s, p, lin, tb.table + (tb.screens + static_cast<unsigned>(q.n) * sstride), blades)) {
      matrix_step();
      observe(ob, T(0), r2);  // the start state is a stage: it touches nowhere
      ++q.n;
      if (q.dirty > 0) --q.dirty;
      m.matrix = true;
    } else {
      q.wants = true;
    }
    return m;
  }
}

/// A waiting thread takes its step's four stages: stages(t0, th, t1, f0).
template <int Blades, class T, class S, class Stages>
ROTORSWEEP_HD ROTORSWEEP_INLINE void batch_stages(batch_place& q, state4<T>& s, step_observers<T>& ob,
                                                  const batch_tables<S>& tb, Stages&& stages) {
  const int stride = Blades > 0 ? trig_per_blade * Blades : tb.stride;
  const T r2 = radius2(s);
  T f0;
  const S* t0 = tb.table + static_cast<unsigned>(q.n) * (2 * stride);
  stages(t0, t0 + stride, t0 + 2 * stride, f0);
  observe(ob, f0, r2);
  ++q.n;
  if (q.dirty > 0) --q.dirty;
  q.wants = false;
}

/// At a thread's section in a batched warp: section(r) (its close and sink), then, while
/// revolutions are left, the next one from its first step with the contact count reset (as
/// screened_revolution does at its start). After the last one the place is left at N, so that
/// a caller of one revolution still reads its contact count.
template <class T, class Section>
ROTORSWEEP_HD ROTORSWEEP_INLINE void batch_section(batch_place& q, int& rev, int revs, step_observers<T>& ob,
                                                   Section&& section) {
  section(rev);
  if (++rev < revs) {
    ob.contact = T(0);
    q = batch_place{};
  }
}

#if defined(__CUDACC__)
/// screened_revolution for the threads of one warp (`warp`: the mask of those that take
/// part), each at its own step, over `revs` revolutions back to back. In lockstep a warp takes
/// the stages whenever one thread needs them, the others idle: 4.9 % of the reference case's
/// lane-steps take the stages but 38 % of its warp-steps do. Here a thread whose next step
/// needs the stages waits while the others move on (batch_move); the waiting threads take
/// the stages together when batch_goes. A thread whose revolution ends runs section(r) (its
/// close and sink) and goes on with its next revolution at once, rather than wait for the
/// warp's slowest thread. Each thread takes the same steps on the same values as a lone
/// lane (the CPU emulation's tests check it to the bit).
template <int Blades, int Window, class T, class S, class Matrix, class Stages, class Section>
__device__ __forceinline__ void warp_revolutions(state4<T>& s, step_observers<T>& ob, const lane_coeffs<T>& p,
                                                 const linear_rk4<T>& lin, const S* table, int blades, int N,
                                                 int revs, Matrix&& matrix_step, Stages&& stages,
                                                 Section&& section, unsigned warp) {
  constexpr batch_schedule b = tuning.batch;
  const batch_tables<S> tb = make_batch_tables<Blades>(table, blades, N);
  ob.contact = T(0);
  batch_place q;
  int rev = 0;
  int held = 0;  // the warp's turns since its first waiting thread began to wait
  for (;;) {
    if (q.n >= N && rev < revs) batch_section(q, rev, revs, ob, section);
    const bool in = rev < revs;
    const unsigned live = __ballot_sync(warp, in);
    if (live == 0) break;
    const unsigned waiting = __ballot_sync(warp, q.wants);
    if (batch_goes(b, __popc(waiting), __popc(live), held)) {
      held = 0;
      if (q.wants) batch_stages<Blades>(q, s, ob, tb, stages);
    } else {
      if (waiting != 0) ++held;
      if (in && !q.wants) batch_move<Blades, Window>(q, s, ob, p, lin, tb, blades, N, b.run, matrix_step);
    }
  }
}

/// One revolution of warp_revolutions, nothing done at the section (the caller closes it).
template <int Blades, int Window, class T, class S, class Matrix, class Stages>
__device__ __forceinline__ void warp_revolution(state4<T>& s, step_observers<T>& ob, const lane_coeffs<T>& p,
                                                const linear_rk4<T>& lin, const S* table, int blades, int N,
                                                Matrix&& matrix_step, Stages&& stages, unsigned warp) {
  warp_revolutions<Blades, Window>(
      s, ob, p, lin, table, blades, N, 1, matrix_step, stages, [](int) {}, warp);
}

/// The kernels' schedule (Sched) for the threads of a warp: revolutions through
/// warp_revolutions, table entries through Reads (device_reads, device_split_reads).
template <class Reads = device_reads>
struct warp_schedule {
  static constexpr bool takes_revolutions = true;
  using reads = Reads;
  unsigned warp;  // the threads that call together
  ROTORSWEEP_HD ROTORSWEEP_INLINE bool active() const { return warp != 0; }
  template <int Blades, int Window, class T, class S, class Matrix, class Stages>
  __device__ __forceinline__ void revolution(state4<T>& s, step_observers<T>& ob, const lane_coeffs<T>& p,
                                             const linear_rk4<T>& lin, const S* table, int blades, int N,
                                             Matrix&& matrix_step, Stages&& stages) const {
    warp_revolution<Blades, Window>(s, ob, p, lin, table, blades, N, matrix_step, stages, warp);
  }
  template <int Blades, int Window, class T, class S, class Matrix, class Stages, class Section>
  __device__ __forceinline__ void revolutions(state4<T>& s, step_observers<T>& ob, const lane_coeffs<T>& p,
                                              const linear_rk4<T>& lin, const S* table, int blades, int N,
                                              int revs, Matrix&& matrix_step, Stages&& stages,
                                              Section&& section) const {
    warp_revolutions<Blades, Window>(s, ob, p, lin, table, blades, N, revs, matrix_step, stages, section,
                                     warp);
  }
};
#endif

/// One turn of an emulated warp, for the cost count.
struct batch_turn {
  int live = 0;                // threads with revolutions left
  int stages = 0;              // threads that took the stages (a go turn)
  int windows = 0;             // the most cleared windows one thread took
  bool window_failed = false;  // some thread's window screen did not clear
  bool screened = false;       // some thread screened a step
  bool matrix = false;         // some thread took a screened matrix step
};

/// The CPU's emulation of warp_revolutions for `lanes` trajectories of the state alone over
/// `revs` revolutions each, schedule b: the same moves in the same order of turns. `threads`
/// (at most 32) threads take the lanes in order, each the next one when its lane has done its
/// revolutions (threads == lanes: one lane a thread, as on the GPU). section(lane, rev) runs at
/// each lane's section, as the GPU thread's does; on_turn(batch_turn) sees every turn.
template <contact_law Law, int Blades, int Window, class T, class S, class Section, class Turn>
inline void emulate_warp_revolutions(state4<T>* s, step_observers<T>* ob, const lane_coeffs<T>* p,
                                     const linear_rk4<T>* lin, int lanes, const S* table, int blades, int N,
                                     int revs, const batch_schedule& b, Section&& section, int threads,
                                     Turn&& on_turn) {
  const batch_tables<S> tb = make_batch_tables<Blades>(table, blades, N);
  batch_place q[32];
  int rev[32] = {}, at[32] = {};
  int next = 0;
  for (int i = 0; i < threads; ++i) at[i] = next < lanes ? next++ : -1;
  for (int i = 0; i < lanes; ++i) ob[i].contact = T(0);
  int held = 0;
  for (;;) {
    batch_turn t;
    int waiting = 0;
    for (int i = 0; i < threads; ++i) {
      if (at[i] < 0) continue;
      // A thread whose lane has done its revolutions takes the next lane in this same pass,
      // so rev[i] < revs here.
      if (q[i].n >= N) batch_section(q[i], rev[i], revs, ob[at[i]], [&](int r) { section(at[i], r); });
      if (rev[i] >= revs) {
        rev[i] = 0;
        q[i] = batch_place{};
        at[i] = next < lanes ? next++ : -1;
        if (at[i] < 0) continue;
      }
      t.live += 1;
      waiting += q[i].wants;
    }
    if (t.live == 0) break;
    if (batch_goes(b, waiting, t.live, held)) {
      held = 0;
      for (int i = 0; i < threads; ++i) {
        if (at[i] < 0 || !q[i].wants) continue;
        const int l = at[i];
        batch_stages<Blades>(q[i], s[l], ob[l], tb, [&](const S* t0, const S* th, const S* t1, T& f0) {
          rk4_stages<Law, Blades, device_reads>(s[l], p[l], t0, th, t1, blades, f0);
        });
        ++t.stages;
      }
    } else {
      if (waiting != 0) ++held;
      for (int i = 0; i < threads; ++i) {
        if (at[i] < 0 || q[i].wants) continue;
        const int l = at[i];
        const batch_moved m = batch_move<Blades, Window>(q[i], s[l], ob[l], p[l], lin[l], tb, blades, N,
                                                         b.run, [&] { linear_update(s[l], lin[l]); });
        t.windows = m.windows > t.windows ? m.windows : t.windows;
        t.window_failed |= m.window_failed;
        t.screened |= m.screened;
        t.matrix |= m.matrix;
      }
    }
    on_turn(t);
  }
}

/// One revolution of emulate_warp_revolutions, nothing done at the section.
template <contact_law Law, int Blades, int Window, class T, class S, class Turn>
inline void emulate_warp_revolution(state4<T>* s, step_observers<T>* ob, const lane_coeffs<T>* p,
                                    const linear_rk4<T>* lin, int lanes, const S* table, int blades, int N,
                                    const batch_schedule& b, Turn&& on_turn) {
  emulate_warp_revolutions<Law, Blades, Window>(
      s, ob, p, lin, lanes, table, blades, N, 1, b, [](int, int) {}, lanes, on_turn);
}

}  // namespace rotorsweep::cuda
