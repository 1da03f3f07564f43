// A cost model of the CUDA warp schedules, run on the CPU: the reference case's lanes (or
// twin pairs) go through their revolutions in emulated 32-thread warps, in lockstep and
// batched (kernels/warp_batch.hpp, the same moves as the GPU's warp loop), in turns of one
// probe (kernels/warp_turns.hpp), and in pools of a block's lanes (kernels/lane_pool.hpp),
// with K lanes a thread and with a queue of lanes a warp's threads take from (schedules of
// this file only, not built for the GPU); every warp's divergent paths are counted as warp
// instructions. It leaves out latency, occupancy and memory; with the costs below it came
// within 4 % of the batched float kernel's instruction count on an H100.
//   rotorsweep_warp_schedule [lanes=1024] [revs=8] [steps_per_rev=4096] [--warp-costs]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/integrate.hpp"
#include "rotorsweep/kernels/lane_pool.hpp"
#include "rotorsweep/kernels/warp_turns.hpp"
#include "rotorsweep/lane_sink.hpp"
#include "rotorsweep/throughput.hpp"

namespace k = rotorsweep::kernels;

namespace {

// Warp instructions per path: ncu's per-instruction counts of the batched float kernel on an
// H100 (commit 3f7b064; bench/RESULTS.md). A pool item loads and stores its lane (~50), and
// a pool round costs each warp of the block its lists and three barriers (~30).
constexpr double window_screen = 58, matrix_step = 17.75, step_screen = 53, stages = 530, turn_votes = 20,
                 pool_item = 50, pool_round = 30;
// A warp in turns of one probe (kernels/warp_turns.hpp; ROTORSWEEP_CUDA_TURNS): every turn
// runs the probe (entry address, selects, 3 16-byte loads, the key) and each path some
// thread took: a window's 4 matrix steps, a step's one, a stage's bookkeeping, its contact
// force (and the other blades' loop), its step's end (the RK4 update, the observers), a
// section. Counted from the SASS of the float plain kernel (bench/RESULTS.md).
constexpr double turn_probe = 69, turn_mover = 8, turn_window = 65, turn_step = 26, turn_stager = 32,
                 turn_next = 13, turn_contact = 38, turn_second = 95, turn_end = 31, turn_section = 65;
// Parked lanes (not built for the GPU): a swap stores one lane and loads another (~40 values
// each way through the thread's own shared-memory slots), a lane's section ~40.
constexpr double lane_swap = 90, lane_section = 40;

struct lane {
  k::state4<double> s;
  k::step_observers<double> ob{0, 0, 0};
  k::lane_coeffs<double> p;
  k::linear_rk4<double> lin;
};

struct cost {
  double warp = 0;    // warp instructions
  double thread = 0;  // instructions of the threads' own paths (the no-divergence floor x 32)
  double steps = 0;   // lane-steps
};

// One lockstep revolution of a warp (screened_revolution's loop, each thread's branch its own).
void lockstep_revolution(std::vector<lane>& w, const double* table, int N, cost& c) {
  const int blades = 3, stride = k::trig_per_blade * blades;
  const int windows = N / k::window_steps;
  std::vector<char> clear(w.size()), free(w.size());
  for (int n = 0; n < N;) {
    const bool windowed = n / k::window_steps < windows;
    bool any_clear = false, any_dirty = false;
    if (windowed) {
      c.warp += window_screen;
      for (std::size_t i = 0; i < w.size(); ++i) {
        c.thread += window_screen;
        clear[i] = k::clear_of_ring_for_window<3>(
            w[i].s, w[i].p, w[i].lin, table + k::window_offset(n / k::window_steps, N, blades), blades);
        any_clear |= clear[i] != 0;
        any_dirty |= clear[i] == 0;
        if (clear[i]) {
          c.thread += k::window_steps * matrix_step;
          for (int j = 0; j < k::window_steps; ++j) {
            w[i].ob.max_r2 = k::max(k::radius2(w[i].s), w[i].ob.max_r2);
            k::linear_update(w[i].s, w[i].lin);
          }
        }
      }
      if (any_clear) c.warp += k::window_steps * matrix_step;
    } else {
      std::fill(clear.begin(), clear.end(), 0);
      any_dirty = true;
    }
    const int steps = windowed ? k::window_steps : 1;
    for (int j = 0; j < steps && any_dirty; ++j) {
      const int m = n + j;
      bool any_stage = false, any_free = false;
      c.warp += step_screen;
      for (std::size_t i = 0; i < w.size(); ++i) {
        if (clear[i]) continue;
        c.thread += step_screen;
        const double r2 = k::radius2(w[i].s);
        double f0 = 0;
        free[i] =
            k::clear_of_ring<3>(w[i].s, w[i].p, w[i].lin, table + k::screen_offset(m, N, blades), blades);
        if (free[i]) {
          c.thread += matrix_step;
          any_free = true;
          k::linear_update(w[i].s, w[i].lin);
        } else {
          c.thread += stages;
          any_stage = true;
          const double* t0 = table + 2 * static_cast<long long>(stride) * m;
          k::rk4_stages<k::contact_law::linear, 3>(w[i].s, w[i].p, t0, t0 + stride, t0 + 2 * stride, blades,
                                                   f0);
        }
        k::observe(w[i].ob, f0, r2);
      }
      c.warp += (any_free ? matrix_step : 0) + (any_stage ? stages : 0);
    }
    n += steps;
  }
  c.steps += double(w.size()) * N;
}

// A warp's or pool's lanes as the emulations take them: one array per part.
struct lane_arrays {
  std::vector<k::state4<double>> s;
  std::vector<k::step_observers<double>> ob;
  std::vector<k::lane_coeffs<double>> p;
  std::vector<k::linear_rk4<double>> lin;
  explicit lane_arrays(const std::vector<lane>& w) {
    for (const auto& l : w) s.push_back(l.s), ob.push_back(l.ob), p.push_back(l.p), lin.push_back(l.lin);
  }
  // The states and observers back into the lanes.
  void back(std::vector<lane>& w) const {
    for (std::size_t i = 0; i < w.size(); ++i) w[i].s = s[i], w[i].ob = ob[i];
  }
};

// A batched warp's turn: the votes, and the stages or every path of the moves.
void cost_turn(const k::batch_turn& t, cost& c) {
  c.warp += turn_votes;
  if (t.stages > 0) {
    c.warp += stages;
    c.thread += t.stages * stages;
    return;
  }
  c.warp += t.windows * (window_screen + k::window_steps * matrix_step) +
            (t.window_failed ? window_screen : 0) + (t.screened ? step_screen : 0) +
            (t.matrix ? matrix_step : 0);
}

// One batched revolution of a warp through the emulation of warp_revolution.
void batched_revolution(std::vector<lane>& w, const double* table, int N, const k::batch_schedule& b,
                        cost& c) {
  lane_arrays a(w);
  k::emulate_warp_revolution<k::contact_law::linear, 3, k::window_steps>(
      a.s.data(), a.ob.data(), a.p.data(), a.lin.data(), int(w.size()), table, 3, N, b,
      [&](const k::batch_turn& t) { cost_turn(t, c); });
  a.back(w);
  c.steps += double(w.size()) * N;
}

// `revs` batched revolutions of a warp back to back (warp_revolutions: each lane closes its
// own revolution and goes on, as in the GPU's plain kernels); with `queued`, w holds more
// lanes than the warp's 32 threads and a thread whose lane has done its revolutions takes the
// next one instead of idling until the warp's slowest thread is done.
void batched_revolutions(std::vector<lane>& w, const double* table, int N, int revs,
                         const k::batch_schedule& b, cost& c, bool queued = false) {
  lane_arrays a(w);
  k::emulate_warp_revolutions<k::contact_law::linear, 3, k::window_steps>(
      a.s.data(), a.ob.data(), a.p.data(), a.lin.data(), int(w.size()), table, 3, N, revs, b,
      [&](int i, int) { k::close_revolution(a.s[std::size_t(i)], a.p[std::size_t(i)]); },
      queued ? 32 : int(w.size()), [&](const k::batch_turn& t) { cost_turn(t, c); });
  a.back(w);
  c.steps += double(w.size()) * N * revs;
}

// How often each path of a warp in turns runs (per turn).
struct {
  double turns = 0, live = 0, mixed = 0, window = 0, step = 0, stage = 0, touched = 0, second = 0, ended = 0;
} turn_stats;

// `revs` revolutions of a warp in turns (emulate_warp_turns), each lane on its own; with
// `queued`, w holds more lanes than the warp's 32 threads and a thread whose lane has done
// its revolutions takes the next one.
void turns_revolutions(std::vector<lane>& w, const double* table, int N, int revs, cost& c,
                       bool queued = false) {
  lane_arrays a(w);
  k::emulate_warp_turns<k::contact_law::linear, 3, k::window_steps>(
      a.s.data(), a.ob.data(), a.p.data(), a.lin.data(), int(w.size()), table, 3, N, revs,
      [&](int i, int) { k::close_revolution(a.s[std::size_t(i)], a.p[std::size_t(i)]); },
      queued ? 32 : int(w.size()),
      [&](const k::warp_turn& t) {
        c.warp += turn_probe + (t.movers > 0 ? turn_mover : 0) + (t.window_cleared ? turn_window : 0) +
                  (t.step_cleared ? turn_step : 0) + (t.stagers > 0 ? turn_stager : 0) +
                  (t.next ? turn_next : 0) + (t.touched ? turn_contact : 0) + (t.second ? turn_second : 0) +
                  (t.ended ? turn_end : 0) + (t.section ? turn_section : 0);
        ++turn_stats.turns;
        turn_stats.live += t.live;
        turn_stats.mixed += t.movers > 0 && t.stagers > 0;
        turn_stats.window += t.window_cleared;
        turn_stats.step += t.step_cleared;
        turn_stats.stage += t.stagers > 0;
        turn_stats.touched += t.touched;
        turn_stats.second += t.second;
        turn_stats.ended += t.ended;
        c.thread += t.live * turn_probe;
      });
  a.back(w);
  c.steps += double(w.size()) * N * revs;
}

// A warp's cost for the moves [first, last) taken together: the longest run of windows, and
// every path some thread took.
double moves_cost(const k::pool_moved* first, const k::pool_moved* last) {
  int windows = 0;
  bool failed = false, screened = false, matrix = false;
  for (const k::pool_moved* it = first; it != last; ++it) {
    const k::pool_moved& m = *it;
    windows = std::max(windows, m.move.windows);
    failed |= m.move.window_failed;
    screened |= m.move.screened;
    matrix |= m.move.matrix;
  }
  return windows * (window_screen + k::window_steps * matrix_step) + (failed ? window_screen : 0) +
         (screened ? step_screen : 0) + (matrix ? matrix_step : 0);
}

// `revs` revolutions of a pool of lanes (one CUDA block: lanes + 32 threads), through the
// emulation of the pool kernel; each round's items go to whole warps, stage items first.
void pooled_revolutions(std::vector<lane>& w, const double* table, int N, int revs, const k::pool_schedule& b,
                        cost& c) {
  lane_arrays a(w);
  const double warps = double(w.size() + 32 + 31) / 32;
  k::emulate_pool<k::contact_law::linear, 3, k::window_steps>(
      a.s.data(), a.ob.data(), a.p.data(), a.lin.data(), int(w.size()), table, 3, N, revs, b,
      [](int, int, const k::state4<double>&, const k::step_observers<double>&, bool) {},
      [&](const std::vector<k::pool_moved>& staged, const std::vector<k::pool_moved>& moving) {
        c.warp += warps * pool_round;
        for (const auto* items : {&staged, &moving})
          for (std::size_t w0 = 0; w0 < items->size(); w0 += 32) {
            const k::pool_moved* first = items->data() + w0;
            const k::pool_moved* last = items->data() + std::min(items->size(), w0 + 32);
            c.warp += pool_item + (items == &staged ? stages : 0) + moves_cost(first, last);
            for (const k::pool_moved* m = first; m != last; ++m)
              c.thread += (m->stages ? stages : 0) + moves_cost(m, m + 1);
          }
      });
  a.back(w);
  c.steps += double(w.size()) * N * revs;
}

// K lanes a thread, a schedule not built for the GPU: each thread holds one lane in registers
// and K - 1 parked in shared-memory slots of its own (no barrier, no other thread's slots).
// Every turn the warp takes the stages when `go_at` threads hold a waiting lane (or none holds
// a moving one, or one has waited 4 turns), else moves; a thread whose active lane does not
// fit swaps it for a parked one that does. A lane that took its stages screens its next step
// in the same turn; every lane runs its own `revs` revolutions. Lane j of thread t is lane
// t + 32 j of the group, so that a thread's lanes are far apart in the sweep.
void parked_lanes(std::vector<lane>& w, const double* table, int N, int revs, int K, int go_at, cost& c) {
  struct held {
    lane l;
    k::batch_place q;
    int rev = 0;
  };
  const int threads = int(w.size()) / K;
  std::vector<held> L;
  for (const auto& l : w) L.push_back({l, {}, 0});
  std::vector<int> active(threads, 0);
  const auto tb = k::make_batch_tables<3>(table, 3, N);
  int waited = 0;
  for (;;) {
    int waiting = 0, moving = 0;
    for (int t = 0; t < threads; ++t) {
      bool wt = false, mv = false;
      for (int j = 0; j < K; ++j) {
        const held& h = L[t + j * threads];
        if (h.rev >= revs) continue;
        (h.q.wants ? wt : mv) = true;
      }
      waiting += wt, moving += mv;
    }
    if (waiting + moving == 0) break;
    const bool go = waiting > 0 && (waiting >= go_at || moving == 0 || waited >= 4);
    bool swapped = false, sectioned = false;
    std::vector<k::pool_moved> moves;  // the turn's, costed together
    for (int t = 0; t < threads; ++t) {
      auto fits = [&](int j) { return L[t + j * threads].rev < revs && L[t + j * threads].q.wants == go; };
      int a = fits(active[t]) ? active[t] : -1;
      for (int j = 0; j < K && a < 0; ++j)
        if (fits(j)) a = j;
      if (a < 0) continue;
      if (a != active[t]) swapped = true, c.thread += lane_swap, active[t] = a;
      held& h = L[t + a * threads];
      auto move = [&](int run) {
        const k::pool_moved m{
            false, k::batch_move<3, k::window_steps>(h.q, h.l.s, h.l.ob, h.l.p, h.l.lin, tb, 3, N, run,
                                                     [&] { k::linear_update(h.l.s, h.l.lin); })};
        c.thread += moves_cost(&m, &m + 1);
        moves.push_back(m);
      };
      if (go) {
        k::batch_stages<3>(h.q, h.l.s, h.l.ob, tb,
                           [&](const double* t0, const double* th, const double* t1, double& f0) {
                             k::rk4_stages<k::contact_law::linear, 3>(h.l.s, h.l.p, t0, th, t1, 3, f0);
                           });
        c.thread += stages;
        if (h.q.n < N) move(1);
      } else {
        move(2);
      }
      if (h.q.n >= N) {
        k::close_revolution(h.l.s, h.l.p);
        h.q = {}, h.l.ob.contact = 0, ++h.rev;
        sectioned = true, c.thread += lane_section;
      }
    }
    waited = go ? 0 : waited + (waiting > 0);
    c.warp += turn_votes + (go ? stages : 0) + moves_cost(moves.data(), moves.data() + moves.size()) +
              (swapped ? lane_swap : 0) + (sectioned ? lane_section : 0);
  }
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = L[i].l;
  c.steps += double(w.size()) * N * revs;
}

std::vector<lane> reference_lanes(std::size_t lanes, int N, bool twins, bool quiet) {
  auto e = rotorsweep::reference_ensemble<double>(lanes, N);
  if (twins) e.seed_twins(1e-9);
  const auto d = rotorsweep::detail::lanes_of(e);
  std::vector<lane> out;
  for (std::size_t i = 0; i < lanes; ++i) {
    lane l;
    l.p = k::load_lane_coeffs(d, static_cast<long long>(i));
    l.lin = k::make_linear_rk4(l.p);
    l.s = {e.x[i], e.y[i], e.vx[i], e.vy[i]};
    if (quiet) l.s = {0, 0, 0, 0}, l.p.e = 0;  // the ring centred: no blade ever touches
    out.push_back(l);
    if (twins) {
      l.s = {e.tx[i], e.ty[i], e.tvx[i], e.tvy[i]};
      out.push_back(l);
    }
  }
  return out;
}

// Warp instructions per lane-step of every warp of `lanes` over `revs` revolutions.
// f(group) for copies of consecutive groups of `size` lanes: the last one partial, or left
// out where `whole`.
template <class F>
void in_groups(const std::vector<lane>& lanes, std::size_t size, bool whole, F&& f) {
  for (std::size_t g0 = 0; whole ? g0 + size <= lanes.size() : g0 < lanes.size(); g0 += size) {
    std::vector<lane> g(lanes.begin() + long(g0), lanes.begin() + long(std::min(lanes.size(), g0 + size)));
    f(g);
  }
}

template <class Revolution>
cost run(const std::vector<lane>& lanes, int revs, Revolution&& revolution) {
  cost c;
  in_groups(lanes, 32, false, [&](std::vector<lane>& w) {
    for (int r = 0; r < revs; ++r) {
      revolution(w, c);
      for (auto& l : w) k::close_revolution(l.s, l.p);
    }
  });
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t lanes = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1024;
  const int revs = argc > 2 ? std::atoi(argv[2]) : 8;
  const int N = argc > 3 ? std::atoi(argv[3]) : 4096;
  const bool warp_costs = argc > 4 && std::string(argv[4]) == "--warp-costs";
  if (lanes == 0 || lanes % 32 != 0 || revs < 1 || N < 8 || (argc > 4 && !warp_costs)) {
    std::fprintf(stderr,
                 "usage: rotorsweep_warp_schedule [lanes, a multiple of 32] [revs] [steps_per_rev] "
                 "[--warp-costs]\n");
    return 2;
  }
  auto table = rotorsweep::trig_table<double>::make(N, 3);
  k::append_phase_entries(table.data, N, 3);  // for the warps in turns
  const double* t = table.data.data();
  if (warp_costs) {
    // Every warp's cost in launches of 1 to 5 and of all `revs` revolutions (batched, tuned,
    // a launch's revolutions back to back as in the plain kernels: a thread that ends a
    // revolution goes on with its next one; a launch ends when its slowest thread does), as
    // CSV: what bench/drain_model.py schedules onto the SMs. A lane's bits do not depend on
    // how its revolutions are launched, so each launch starts where the last one ended.
    std::printf("warp,first_rev,revs,warp_instructions\n");
    int w = 0;
    in_groups(reference_lanes(lanes, N, false, false), 32, false, [&](std::vector<lane>& g) {
      std::vector<int> lengths{revs};
      for (const int per : {5, 4, 3, 2, 1})
        if (per < revs) lengths.push_back(per);
      for (const int per : lengths) {
        std::vector<lane> l = g;
        for (int r0 = 0; r0 < revs; r0 += per) {
          const int n = std::min(per, revs - r0);
          cost c;
          batched_revolutions(l, t, N, n, k::tuned_batch_schedule, c);
          std::printf("%d,%d,%d,%.0f\n", w, r0, n, c.warp);
        }
      }
      ++w;
    });
    return 0;
  }
  std::printf(
      "reference case, %zu lanes, N = %d, %d revolutions after 20; warp instructions per lane-step\n\n",
      lanes, N, revs);
  std::printf(
      "| warp | schedule (batch, wait, run; or pool) | per lane-step | lockstep / this "
      "|\n|---|---|---|---|\n");
  const k::batch_schedule schedules[] = {k::tuned_batch_schedule,
                                         {8, 4, 1},
                                         {12, 4, 2},
                                         {16, 4, 2},
                                         {12, 16, 1},
                                         {8, 4, 4},
                                         {6, 4, 4},
                                         {4, 8, 4},
                                         {2, 4, 4},
                                         {4, 4, 8}};
  for (int kind = 0; kind < 3; ++kind) {
    const bool twins = kind == 1, quiet = kind == 2;
    const char* name = twins ? "16 pixels + twins" : quiet ? "32 lanes, no contact" : "32 lanes";
    const auto start = reference_lanes(twins ? lanes / 2 : lanes, N, twins, quiet);
    const cost lock =
        run(start, revs, [&](std::vector<lane>& w, cost& c) { lockstep_revolution(w, t, N, c); });
    const double base = lock.warp / lock.steps * 32;
    std::printf("| %s | no divergence (the floor) | %.1f | %.2f |\n", name, lock.thread / lock.steps,
                base / (lock.thread / lock.steps));
    std::printf("| %s | lockstep | %.1f | 1 |\n", name, base);
    for (const auto& b : schedules) {
      if (quiet && (b.batch != k::tuned_batch_schedule.batch || b.wait != k::tuned_batch_schedule.wait))
        continue;
      const cost c =
          run(start, revs, [&](std::vector<lane>& w, cost& cc) { batched_revolution(w, t, N, b, cc); });
      const double per = c.warp / c.steps * 32;
      std::printf("| %s | %d, %d, %d%s | %.1f | %.2f |\n", name, b.batch, b.wait, b.run,
                  b.batch == k::tuned_batch_schedule.batch && b.wait == k::tuned_batch_schedule.wait &&
                          b.run == k::tuned_batch_schedule.run
                      ? " (tuned)"
                      : "",
                  per, base / per);
    }
    // The same warps over all revolutions back to back (the GPU's plain kernels; the twin
    // pairs meet at every section).
    if (!twins)
      for (const auto& b : {k::tuned_batch_schedule, k::batch_schedule{2, 4, 4}}) {
        cost c;
        in_groups(start, 32, false, [&](std::vector<lane>& w) { batched_revolutions(w, t, N, revs, b, c); });
        const double per = c.warp / c.steps * 32;
        std::printf("| %s | %d, %d, %d%s, %d revolutions back to back (CUDA plain) | %.1f | %.2f |\n", name,
                    b.batch, b.wait, b.run, b.batch == k::tuned_batch_schedule.batch ? " (tuned)" : "", revs,
                    per, base / per);
      }
    // Batched warps taking new lanes from a queue of 4 or 10 a thread.
    if (!twins && !quiet)
      for (int per : {4, 10}) {
        cost c;
        in_groups(start, std::size_t(32 * per), false, [&](std::vector<lane>& w) {
          batched_revolutions(w, t, N, revs, k::tuned_batch_schedule, c, true);
        });
        const double per_step = c.warp / c.steps * 32;
        std::printf("| %s | tuned, a queue of %d lanes a thread, %d revolutions each | %.1f | %.2f |\n", name,
                    per, revs, per_step, base / per_step);
      }
    // The warp in turns of one probe (ROTORSWEEP_CUDA_TURNS, plain kernels).
    if (!twins) {
      cost c;
      turn_stats = {};
      in_groups(start, 32, false, [&](std::vector<lane>& w) { turns_revolutions(w, t, N, revs, c); });
      const double per = c.warp / c.steps * 32;
      std::printf("| %s | in turns of one probe, %d revolutions (CUDA plain, A/B) | %.1f | %.2f |\n", name,
                  revs, per, base / per);
      const auto& z = turn_stats;
      // How often each path runs (stderr, beside the table): per turn, and warp turns per 32 lane-steps.
      std::fprintf(stderr,
                   "%s in turns: %.3f warp turns per 32 lane-steps; per turn: %.1f threads live, with "
                   "screens and stages %.2f, a window cleared %.2f, a step cleared %.2f, a stage %.2f, a "
                   "contact %.2f, the other blades %.3f, a step's end %.2f\n",
                   name, z.turns * 32 / c.steps, z.live / z.turns, z.mixed / z.turns, z.window / z.turns,
                   z.step / z.turns, z.stage / z.turns, z.touched / z.turns, z.second / z.turns,
                   z.ended / z.turns);
      for (int per_thread : {4, 10}) {
        cost cq;
        in_groups(start, std::size_t(32 * per_thread), false,
                  [&](std::vector<lane>& w) { turns_revolutions(w, t, N, revs, cq, true); });
        const double pq = cq.warp / cq.steps * 32;
        std::printf("| %s | in turns, a queue of %d lanes a thread | %.1f | %.2f |\n", name, per_thread, pq,
                    base / pq);
      }
    }
    // K lanes a thread, the others parked (a model only).
    if (!twins && !quiet)
      for (int K = 1; K <= 4; ++K) {
        cost c;
        in_groups(start, std::size_t(32 * K), true,
                  [&](std::vector<lane>& w) { parked_lanes(w, t, N, revs, K, 24, c); });
        const double per = c.warp / c.steps * 32;
        std::printf("| %s | %d lane%s a thread (%d parked), go at 24, run 2 (model only) | %.1f | %.2f |\n",
                    name, K, K > 1 ? "s" : "", K - 1, per, base / per);
      }
    // Pools of 128 lanes (ROTORSWEEP_ENABLE_CUDA_POOL, plain kernels only).
    if (!twins)
      for (const k::pool_schedule b :
           {k::cuda_pool_schedule, k::pool_schedule{4, 0}, k::pool_schedule{8, 1}, k::pool_schedule{2, 1}}) {
        if (quiet && (b.run != k::cuda_pool_schedule.run || b.chain != k::cuda_pool_schedule.chain)) continue;
        cost c;
        in_groups(start, 128, false, [&](std::vector<lane>& w) { pooled_revolutions(w, t, N, revs, b, c); });
        const double per = c.warp / c.steps * 32;
        std::printf(
            "| %s | pool of 128, run %d, chain %d%s | %.1f | %.2f |\n", name, b.run, b.chain,
            b.run == k::cuda_pool_schedule.run && b.chain == k::cuda_pool_schedule.chain ? " (CUDA)" : "",
            per, base / per);
      }
    std::fflush(stdout);
  }
}
