// Warps in turns of one probe: every thread of a CUDA warp takes one probe a turn, a screen
// of its next window or step where it moves on, or the next of its step's four stages where
// that step needs them, so that a warp's threads run the same instructions whatever each one
// needs. A batched warp (warp_batch.hpp) takes a step's four stages in one go (about 530
// instructions in float) while its other threads idle, and its moves while the waiting ones
// idle: 13-15 of 32 threads busy. Here a screen and a stage are the same probe on different
// table entries (probe_key; the stage phases padded like the screens, phase_offset), and what
// differs after it (the matrix steps, a stage's bookkeeping, the contact force) is short. The
// per-thread moves are written once, for the GPU's warp loop and for its emulation on the
// CPU (the tests check the emulated warp's bits against lone lanes).
#pragma once

#include "rotorsweep/kernels/config.hpp"
#include "rotorsweep/kernels/observers.hpp"
#include "rotorsweep/kernels/rk4.hpp"
#include "rotorsweep/kernels/trig.hpp"

namespace rotorsweep::kernels {

/// The table parts a thread of a warp in turns reads, as unsigned 32-bit element offsets
/// from the table (the CUDA backend refuses a table of 2^32 elements or more).
template <class S>
struct turn_tables {
  const S* table;
  unsigned screens;  // step n's screen at table + screens + n * sstride
  unsigned windows;  // window w's screen at table + windows + w * sstride
  unsigned phases;   // stage phase k, padded, at table + phases + k * sstride
  int sstride;       // screen_stride(blades)
};

template <int Blades, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE turn_tables<S> make_turn_tables(const S* table, int blades, int N) {
  const int nb = Blades > 0 ? Blades : blades;
  return {table, static_cast<unsigned>(screen_offset(0, N, nb)),
          static_cast<unsigned>(window_offset(0, N, nb)), static_cast<unsigned>(phase_offset(0, N, nb)),
          static_cast<int>(screen_stride(nb))};
}

/// Where one thread of a warp in turns is in its revolution.
template <class T>
struct turn_place {
  int n = 0;       // the next step
  int dirty = 0;   // steps left of a window that did not clear: screened one by one
  int stage = -1;  // -1: screening the next window or step; 0..3: the stage of step n next
  // While a thread takes a step's stages, its state is the next stage's (s0 + k1, s0 + k2,
  // s0 + 2 k3), so that every probe reads the state itself.
  state4<T> s0{};   // the step's start
  state4<T> k1{};   // rk4_stages' k1
  state4<T> k23{};  // its k2, then k2 + k3
  T f0 = T(0);      // the force at the step's start (its first stage)
};

/// What one thread did in one turn (for the emulation's cost count).
struct turn_taken {
  bool window = false;   // screened a window
  bool cleared = false;  // its screen cleared: matrix steps (Window of them for a window)
  bool stage = false;    // took a stage
  bool touched = false;  // the stage's farthest blade touched
  bool second = false;   // and the runner-up's key was positive too (the other blades' loop)
  bool ended = false;    // the stage was its step's last (the RK4 update and the observers)
};

#if defined(__CUDA_ARCH__)
/// A padded entry (a screen's or a stage phase's) in registers, read in 16-byte loads.
template <int Blades, class S>
using turn_entry = screen_entry<static_cast<int>(screen_stride(Blades)), S>;
#endif

/// One turn of one thread: one probe, a screen or a stage, and what follows from it; the
/// same screens, stages and matrix steps on the same values as screened_revolution's. The
/// thread must be inside its revolution (q.n < N).
template <contact_law Law, int Blades, int Window, class T, class S, class Matrix>
ROTORSWEEP_HD ROTORSWEEP_INLINE turn_taken take_turn(turn_place<T>& q, state4<T>& s, step_observers<T>& ob,
                                                     const lane_coeffs<T>& p, const linear_rk4<T>& lin,
                                                     const turn_tables<S>& tb, int blades, int N,
                                                     Matrix&& matrix_step) {
  static_assert(std::is_arithmetic_v<T>, "a thread's lane");
  const unsigned sstride = Blades > 0 ? static_cast<unsigned>(screen_stride(Blades)) : tb.sstride;
  turn_taken t;
  const bool moving = q.stage < 0;
  const bool window = Window > 1 && moving && q.dirty == 0 &&
                      static_cast<unsigned>(q.n) < static_cast<unsigned>(N) / Window * Window;
  // The probe's entry: the window's screen, the step's, or the stage's phase (2n, 2n + 1,
  // 2n + 1, 2n + 2 for stages 0..3).
  const unsigned n = static_cast<unsigned>(q.n);
  const unsigned base = moving ? (window ? tb.windows : tb.screens) : tb.phases;
  const unsigned index = moving ? (window ? n / Window : n) : 2 * n + static_cast<unsigned>(q.stage + 1) / 2;
  const unsigned at = base + index * sstride;
  const T kx = moving ? (window ? lin.wx : lin.sx) : T(0);
  const T kv = moving ? (window ? lin.wv : lin.sv) : T(0);
  const T sm = moving ? lin.sm : T(0);
#if defined(__CUDA_ARCH__)
  constexpr bool at_once = Blades > 0;
#else
  constexpr bool at_once = false;
#endif
  auto probe_then = [&](const auto& e) {
    const probe_result<T> r = probe_key<Blades, true>(s, p, kx, kv, sm, e, blades);
    if (moving) {
      t.window = window;
      if (r.key < T(0)) {
        t.cleared = true;
        if (window) {
          // No stage touches: the force observer and the contact count stay as they are.
          for (int j = 0; j < Window; ++j) {
            ob.max_r2 = max(radius2(s), ob.max_r2);
            matrix_step();
          }
          q.n += Window;
        } else {
          const T r2 = radius2(s);
          matrix_step();
          observe(ob, T(0), r2);  // the start state is a stage: it touches nowhere
          ++q.n;
          if (q.dirty > 0) --q.dirty;
        }
      } else if (window) {
        q.dirty = Window;
      } else {
        q.stage = 0;
        q.s0 = s;
      }
      return;
    }
    // rk4_stages, one stage a turn.
    t.stage = true;
    t.touched = r.key > T(0);
    t.second = t.touched && penetration_key(r.q, r.f.w2, p) > T(0);
    state4<T> k;
    T f;
    rhs_reached<Law, Blades, false>(s, p, e, blades, r.u, r.q, r.f, r.key, k, f);
    // Selects rather than a branch per stage: the same values, no copies between the cases.
    const state4<T>& s0 = q.s0;
    const int j = q.stage;
    q.f0 = j == 0 ? f : q.f0;
    q.k1 = j == 0 ? k : q.k1;
    const state4<T> k23 = plus(q.k23, k);
    q.k23 = j == 1 ? k : j == 2 ? k23 : q.k23;
    if (j < 3) {
      // s0 + k, s0 + k, s0 + (k + k): m k is exact, so one rounding as in plus.
      const T m = j == 2 ? T(2) : T(1);
      s = {s0.x + m * k.x, s0.y + m * k.y, s0.vx + m * k.vx, s0.vy + m * k.vy};
      ++q.stage;
      return;
    }
    t.ended = true;
    const T third(1.0 / 3.0);
    s.x = s0.x + third * (q.k1.x + k.x + T(2) * q.k23.x);
    s.y = s0.y + third * (q.k1.y + k.y + T(2) * q.k23.y);
    s.vx = s0.vx + third * (q.k1.vx + k.vx + T(2) * q.k23.vx);
    s.vy = s0.vy + third * (q.k1.vy + k.vy + T(2) * q.k23.vy);
    observe(ob, q.f0, radius2(s0));
    ++q.n;
    if (q.dirty > 0) --q.dirty;
    q.stage = -1;
  };
  const S* e = tb.table + at;
  if constexpr (at_once) {
#if defined(__CUDA_ARCH__)
    probe_then(turn_entry<Blades, S>(e));
#endif
  } else {
    probe_then(e);
  }
  return t;
}

/// At a thread's section: section(r), then, while revolutions are left, the next one from
/// its first step with the contact count reset (as screened_revolution does at its start).
template <class T, class Section>
ROTORSWEEP_HD ROTORSWEEP_INLINE bool turn_section(turn_place<T>& q, int& rev, int revs, step_observers<T>& ob,
                                                  Section&& section) {
  section(rev);
  if (++rev >= revs) return false;
  ob.contact = T(0);
  q = turn_place<T>{};
  return true;
}

#if defined(__CUDACC__)
/// `revs` revolutions of one lane, a thread of a warp in turns: each loop pass is a turn of
/// take_turn, and a thread whose revolution ends runs section(r) (its close and sink) and
/// goes on with its next one at once. One flat loop, so that the warp's threads meet at the
/// end of every turn and never wait at a revolution's end for each other.
template <contact_law Law, int Blades, int Window, class T, class S, class Matrix, class Section>
__device__ __forceinline__ void warp_turns(state4<T>& s, step_observers<T>& ob, const lane_coeffs<T>& p,
                                           const linear_rk4<T>& lin, const turn_tables<S>& tb, int blades,
                                           int N, int revs, Matrix&& matrix_step, Section&& section) {
  ob.contact = T(0);
  turn_place<T> q;
  int rev = 0;
  for (;;) {
    if (q.n >= N && !turn_section(q, rev, revs, ob, section)) break;
    take_turn<Law, Blades, Window>(q, s, ob, p, lin, tb, blades, N, matrix_step);
  }
}
#endif

/// What some thread of an emulated warp did in one turn (for the cost count).
struct warp_turn {
  int live = 0;     // threads with revolutions left
  int movers = 0;   // threads that screened
  int stagers = 0;  // threads that took a stage
  bool window_cleared = false;
  bool step_cleared = false;
  bool touched = false;
  bool second = false;
  bool ended = false;
  bool next = false;     // some thread took a stage before its step's last
  bool section = false;  // some thread ended a revolution before its turn
};

/// The CPU's emulation of warp_turns for `lanes` trajectories of the state alone over `revs`
/// revolutions each, on `threads` (at most 32) threads: the same turns in the same order. A
/// thread whose lane has done its revolutions takes the next lane not yet taken (the first
/// `threads` lanes start). section(lane, rev) runs at each lane's section, as the GPU
/// thread's does; on_turn(warp_turn) sees every turn.
template <contact_law Law, int Blades, int Window, class T, class S, class Section, class Turn>
inline void emulate_warp_turns(state4<T>* s, step_observers<T>* ob, const lane_coeffs<T>* p,
                               const linear_rk4<T>* lin, int lanes, const S* table, int blades, int N,
                               int revs, Section&& section, int threads, Turn&& on_turn) {
  const turn_tables<S> tb = make_turn_tables<Blades>(table, blades, N);
  turn_place<T> q[32];
  int rev[32] = {}, at[32] = {};
  int next = 0;
  for (int i = 0; i < threads; ++i) at[i] = next < lanes ? next++ : -1;
  for (int i = 0; i < lanes; ++i) ob[i].contact = T(0);
  for (;;) {
    warp_turn w;
    for (int i = 0; i < threads; ++i) {
      if (at[i] < 0) continue;
      if (q[i].n >= N) {
        w.section = true;
        if (!turn_section(q[i], rev[i], revs, ob[at[i]], [&](int r) { section(at[i], r); })) {
          rev[i] = 0;
          q[i] = turn_place<T>{};
          at[i] = next < lanes ? next++ : -1;
          if (at[i] < 0) continue;
        }
      }
      ++w.live;
      const int l = at[i];
      const turn_taken t = take_turn<Law, Blades, Window>(q[i], s[l], ob[l], p[l], lin[l], tb, blades, N,
                                                          [&] { linear_update(s[l], lin[l]); });
      w.movers += !t.stage;
      w.stagers += t.stage;
      w.window_cleared |= t.window && t.cleared;
      w.step_cleared |= !t.window && t.cleared;
      w.touched |= t.touched;
      w.second |= t.second;
      w.ended |= t.ended;
      w.next |= t.stage && !t.ended;
    }
    if (w.live == 0) break;
    on_turn(w);
  }
}

}  // namespace rotorsweep::kernels
