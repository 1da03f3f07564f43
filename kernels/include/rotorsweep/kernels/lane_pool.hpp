// Pooled lanes: the lanes of a CUDA block kept in shared memory and handed out, every round,
// to the block's threads as work items, the lanes that wait for the RK4 stages to the first
// warps and the lanes that move on to the others. A warp then holds items of one kind, which
// a batched warp (warp_batch.hpp) cannot do with its own 32 lanes: in the reference case a
// batched warp's matrix steps ran with 14 of 32 threads. Each item is one lane's own moves of
// warp_batch.hpp (batch_stages, batch_move) on that lane's values, so every lane takes the
// steps it takes alone; the CPU emulation below is checked against lone lanes to the bit.
// Lanes also go from one revolution to the next on their own, so no lane waits for the
// others at a section.
#pragma once

#include <vector>

#include "rotorsweep/kernels/config.hpp"
#include "rotorsweep/kernels/integrate.hpp"
#include "rotorsweep/kernels/warp_batch.hpp"

namespace rotorsweep::kernels {

/// How far a pooled lane goes per item: a moving lane up to `run` cleared windows (or one
/// screened step); a lane that took the stages then up to `chain` windows (0: none), so that
/// it screens its next step in the same item instead of waiting a round for it.
struct pool_schedule {
  int run;
  int chain;
};

/// The schedule the CUDA pool kernel takes (ROTORSWEEP_CUDA_POOL_RUN, _CHAIN; the cost model
/// of bench/warp_schedule and an H100, bench/RESULTS.md).
#ifndef ROTORSWEEP_CUDA_POOL_RUN
#define ROTORSWEEP_CUDA_POOL_RUN 4
#endif
#ifndef ROTORSWEEP_CUDA_POOL_CHAIN
#define ROTORSWEEP_CUDA_POOL_CHAIN 1
#endif
inline constexpr pool_schedule cuda_pool_schedule{ROTORSWEEP_CUDA_POOL_RUN > 0 ? ROTORSWEEP_CUDA_POOL_RUN : 1,
                                                  ROTORSWEEP_CUDA_POOL_CHAIN};

/// What one item did (for the emulation's cost count): its stages, if it took them, and its
/// move.
struct pool_moved {
  bool stages = false;
  batch_moved move;
};

/// One item of a pooled lane: a lane that waits takes its stages and then, while its
/// revolution goes on, a move of up to b.chain windows; any other lane a move of up to b.run
/// windows. True when the lane's revolution has ended (the caller closes it and starts the
/// next: pool_next_revolution).
template <int Blades, int Window, class T, class S, class Matrix, class Stages>
ROTORSWEEP_HD ROTORSWEEP_INLINE bool pool_item(batch_place& q, state4<T>& s, step_observers<T>& ob,
                                               const lane_coeffs<T>& p, const linear_rk4<T>& lin,
                                               const batch_tables<S>& tb, int blades, int N,
                                               const pool_schedule& b, Matrix&& matrix_step, Stages&& stages,
                                               pool_moved* done = nullptr) {
  pool_moved m;
  if (q.wants) {
    m.stages = true;
    batch_stages<Blades>(q, s, ob, tb, stages);
    if (b.chain > 0 && q.n < N)
      m.move = batch_move<Blades, Window>(q, s, ob, p, lin, tb, blades, N, b.chain, matrix_step);
  } else {
    m.move = batch_move<Blades, Window>(q, s, ob, p, lin, tb, blades, N, b.run, matrix_step);
  }
  if (done) *done = m;
  return q.n >= N;
}

/// A pooled lane at its section: integrate_revolutions' close_revolution and sink, then the
/// next revolution from its first step with the contact count reset (as screened_revolution
/// does at its start).
template <class T, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void pool_next_revolution(batch_place& q, int& rev, state4<T>& s,
                                                          step_observers<T>& ob, const lane_coeffs<T>& p,
                                                          Sink&& sink) {
  const bool ok = close_revolution(s, p);
  sink(rev, s, ob, ok);
  ob.contact = T(0);
  q = batch_place{};
  ++rev;
}

/// The CPU's emulation of the CUDA pool kernel for `lanes` trajectories of the state alone
/// over `revs` revolutions: every round, each lane still in its revolutions takes one item,
/// those that wait for the stages first. sink(lane, rev, state, observers, ok) at every
/// section; on_round(stage_items, move_items) sees every round's items in the order the
/// kernel's threads take them (stage items first).
template <contact_law Law, int Blades, int Window, class T, class S, class Sink, class Round>
inline void emulate_pool(state4<T>* s, step_observers<T>* ob, const lane_coeffs<T>* p,
                         const linear_rk4<T>* lin, int lanes, const S* table, int blades, int N, int revs,
                         const pool_schedule& b, Sink&& sink, Round&& on_round) {
  const batch_tables<S> tb = make_batch_tables<Blades>(table, blades, N);
  std::vector<batch_place> q(static_cast<std::size_t>(lanes));
  std::vector<int> rev(static_cast<std::size_t>(lanes), 0), stage_list, move_list;
  std::vector<pool_moved> stage_items, move_items;
  for (int i = 0; i < lanes; ++i) ob[i].contact = T(0);
  for (;;) {
    stage_list.clear();
    move_list.clear();
    for (int i = 0; i < lanes; ++i)
      if (rev[std::size_t(i)] < revs) (q[std::size_t(i)].wants ? stage_list : move_list).push_back(i);
    if (stage_list.empty() && move_list.empty()) break;
    stage_items.clear();
    move_items.clear();
    auto item = [&](int i, std::vector<pool_moved>& items) {
      pool_moved m;
      auto& qi = q[std::size_t(i)];
      if (pool_item<Blades, Window>(
              qi, s[i], ob[i], p[i], lin[i], tb, blades, N, b, [&] { linear_update(s[i], lin[i]); },
              [&](const S* t0, const S* th, const S* t1, T& f0) {
                rk4_stages<Law, Blades>(s[i], p[i], t0, th, t1, blades, f0);
              },
              &m))
        pool_next_revolution(
            qi, rev[std::size_t(i)], s[i], ob[i], p[i],
            [&](int r, const state4<T>& st, const step_observers<T>& o, bool ok) { sink(i, r, st, o, ok); });
      items.push_back(m);
    };
    for (int i : stage_list) item(i, stage_items);
    for (int i : move_list) item(i, move_items);
    on_round(stage_items, move_items);
  }
}

}  // namespace rotorsweep::kernels
