// Adaptive integration of independent lanes (docs/numerics.md "Adaptive maps"): a pool of
// slots that each carry one lane from its start to its end. A lane whose sections repeat
// settles and leaves; its exponents come from the Floquet multipliers of one period, its
// observers and sections from that period; the next pending lane takes its slot. A lane's
// values depend only on its own job: never on the pool's size, the order lanes come and go,
// threads or backend calls. Internal to host/.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <numeric>
#include <thread>
#include <vector>

#include "pass.hpp"
#include "rotorsweep/analysis.hpp"
#include "rotorsweep/map.hpp"

namespace rotorsweep::detail {

/// One lane to integrate: its model and its start.
struct lane_job {
  model_params p;
  std::array<double, 4> start{};
};

/// What a lane gave: every observable (its period excepted), the spectrum (variational), what
/// its last `window` sections tell (period, basin signature; the sections themselves only
/// where a pixel's starts are compared), and whether (and where, in revolutions from its
/// start) it settled.
struct lane_outcome {
  lane_values v{};
  std::array<double, 4> spectrum{};
  int period = 0;
  std::array<double, basin_signature_values> signature{};
  std::vector<double> window;  // [window][4], kept only when asked for
  int settled_period = 0;      // 0: ran its whole length
  int settled_rev = 0;
};

/// Fills a lane's period and signature from its last sections ([window][4]).
using lane_summary = std::function<void(lane_outcome&, const double* window, const model_params&)>;

/// Revolutions between settling checks: a divisor of the transient and of the recorded
/// revolutions in 8..32 where one exists, so that lanes that start together stay together
/// through their transient's end; else 16.
inline int check_interval(const integrator_settings& in) {
  const int g = std::gcd(in.transient, in.sections);
  for (int c = 32; c >= 8; --c)
    if (g % c == 0) return c;
  return 16;
}

// The pool has one phase, or two when the recorded revolutions carry a twin: lanes in their
// transient then run without it (as run_pass runs them) and move to the recorded phase at its
// end, so that a lane's twin costs nothing before it counts.
template <class T>
class adaptive_pool {
 public:
  // summary: what a lane's last `window` sections give; keep_window: also keep them.
  adaptive_pool(backend& be, const trig_table<T>& table, const integrator_settings& in,
                const lyapunov_settings& ly, const adaptive_settings& a, int window, lane_summary summary,
                bool keep_window)
      : be_(be),
        table_(table),
        in_(in),
        ly_(ly),
        a_(a),
        window_(window),
        summary_(std::move(summary)),
        keep_window_(keep_window),
        mode_(recorded_mode(ly)),
        check_(check_interval(in)),
        history_(std::max(window, a.history())),
        phases_(mode_ == kernels::lyapunov_mode::twin && in.transient > 0 ? 2 : 1) {}

  /// Runs every job into out (same order), at most `pool` lanes at a time. stop() is asked
  /// before every backend call (true: returns false); after_call(lane_steps) reports the
  /// progress, in lane-steps of the full-length lanes (a settled lane counts all it skipped).
  template <class Stop, class After>
  bool run(const std::vector<lane_job>& jobs, std::size_t pool, std::vector<lane_outcome>& out, Stop&& stop,
           After&& after_call) {
    out.assign(jobs.size(), {});
    if (jobs.empty()) return true;
    jobs_ = &jobs;
    out_ = &out;
    next_ = 0;
    pool_ = std::max<std::size_t>(1, pool);
    settled_.clear();
    for (int k = 0; k < 2; ++k) {
      auto& ph = ph_[k];
      ph = phase{};
      ph.mode = k == 0 && phases_ == 2 ? kernels::lyapunov_mode::none : mode_;
      ph.e.configure(jobs.front().p);
      ph.e.resize(0, check_, in_.steps_per_rev);
      ph.e.stepping = in_.contact_steps;
    }
    refill();
    while (ph_[0].e.lanes + ph_[1].e.lanes > 0) {
      double credit = 0;
      for (auto& ph : ph_) {
        if (ph.e.lanes == 0) continue;
        if (stop()) return false;
        int revs = check_;
        for (const auto& sl : ph.slots) revs = std::min(revs, next_event(sl.rev) - sl.rev);
        be_.advance(ph.e, table_, advance_request{0, revs, 0, ph.mode, ly_.eps});
        credit += after_call_of(ph, revs);
      }
      if (settled_.size() >= std::max<std::size_t>(1, pool_ / 4)) floquet();
      refill();
      after_call(credit);
    }
    floquet();
    return true;
  }

 private:
  struct slot {
    std::size_t job = 0;
    int rev = 0;
    int kept = 0;  // sections in the slot's ring (at most history_), the newest at rev - 1
    bool done = false, moves = false;
  };
  struct phase {
    kernels::lyapunov_mode mode = kernels::lyapunov_mode::none;
    ensemble<T> e;
    std::vector<slot> slots;
    std::vector<T> ring;  // [slot][history_][4]: the section of revolution n at n % history_
  };
  struct settled_lane {
    std::size_t job;
    int rev, period;
    std::array<double, 4> state;
  };

  backend& be_;
  const trig_table<T>& table_;
  integrator_settings in_;
  lyapunov_settings ly_;
  adaptive_settings a_;
  int window_;
  lane_summary summary_;
  bool keep_window_;
  kernels::lyapunov_mode mode_;
  int check_, history_, phases_;
  const std::vector<lane_job>* jobs_ = nullptr;
  std::vector<lane_outcome>* out_ = nullptr;
  std::size_t next_ = 0, pool_ = 1;
  phase ph_[2];
  std::vector<settled_lane> settled_;
  // What one share of a call's slots found (the host's work after a call goes in shares).
  struct share {
    std::vector<double> scratch, window;
    std::vector<settled_lane> settled;
    double credit = 0;
  };

  T* ring(phase& ph, std::size_t i) { return ph.ring.data() + i * std::size_t(history_) * 4; }
  // Slot i's last n sections, oldest first, into scratch.
  const double* last_sections(phase& ph, std::size_t i, int n, std::vector<double>& scratch) {
    scratch.resize(std::size_t(n) * 4);
    const T* r = ring(ph, i);
    for (int k = 0; k < n; ++k) {
      const std::size_t at = std::size_t((ph.slots[i].rev - n + k) % history_) * 4;
      std::copy(r + at, r + at + 4, scratch.begin() + std::size_t(k) * 4);
    }
    return scratch.data();
  }

  // after_revolutions for every slot of ph, in shares across the host's threads (a GPU's
  // pool has half a million slots); settled lanes are kept in slot order.
  double after_call_of(phase& ph, int revs) {
    const std::size_t n = ph.slots.size();
    const std::size_t threads =
        std::clamp<std::size_t>(n / 8192, 1, std::max(1u, std::thread::hardware_concurrency()));
    std::vector<share> shares(threads);
    auto work = [&](std::size_t t) {
      for (std::size_t i = n * t / threads; i < n * (t + 1) / threads; ++i)
        after_revolutions(ph, i, revs, shares[t]);
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    double credit = 0;
    for (auto& sh : shares) {
      settled_.insert(settled_.end(), sh.settled.begin(), sh.settled.end());
      credit += sh.credit;
    }
    return credit;
  }

  int end_rev() const { return in_.transient + in_.sections; }
  int next_event(int rev) const {
    int n = (rev / check_ + 1) * check_;
    if (rev < in_.transient) n = std::min(n, in_.transient);
    return std::min(n, end_rev());
  }
  // Lane-steps a full-length lane has done after `rev` revolutions (a twin counts as a lane
  // in the recorded ones, as map_lane_steps counts it).
  double nominal(int rev) const {
    const int tr = std::min(rev, in_.transient);
    return double(in_.steps_per_rev) * (tr + trajectories_of(mode_) * (rev - tr));
  }

  // Lane i of phase 0 takes the next job, as run_pass starts a lane: tangents seeded now and
  // carried through the transient; a twin seeded at the transient's end.
  void start(std::size_t i) {
    auto& ph = ph_[0];
    ph.slots[i] = slot{next_++, 0, 0, false, false};
    const auto& j = (*jobs_)[ph.slots[i].job];
    ph.e.set_params(i, j.p);
    ph.e.set_state(i, j.start);
    ph.e.flag[i] = 0;
    begin_recorded(ph.e, i);
    if (kernels::tangents_of(mode_) > 0) ph.e.seed_tangents(i);
  }
  void begin_recorded(ensemble<T>& e, std::size_t i) {
    e.reset_observers(i);
    if (mode_ == kernels::lyapunov_mode::twin) e.seed_twin(i, ly_.eps);
    for (auto& sums : e.log_r) sums[i] = 0.0;
  }

  // Slot i after `revs` more revolutions: its sections kept, its transient ended, its end
  // or its settling found; the progress credit into sh.
  void after_revolutions(phase& ph, std::size_t i, int revs, share& sh) {
    auto& sl = ph.slots[i];
    const double before = nominal(sl.rev);
    const T* src = ph.e.section_data.data() + i * std::size_t(check_) * 4;
    T* r = ring(ph, i);
    for (int k = 0; k < revs; ++k)
      std::copy(src + k * 4, src + k * 4 + 4, r + std::size_t((sl.rev + k) % history_) * 4);
    sl.rev += revs;
    sl.kept = std::min(history_, sl.kept + revs);
    if (ph.e.flag[i] || sl.rev == end_rev()) {
      finish(ph, i, sh);
      sh.credit += nominal(end_rev()) - before;
      return;
    }
    const auto& p = (*jobs_)[sl.job].p;
    const int n = std::min(sl.kept, a_.history());
    const int per = a_.enabled && sl.rev % check_ == 0 && n >= a_.repeats + 1
                        ? settled_period(last_sections(ph, i, n, sh.scratch), n, p, a_)
                        : 0;
    if (per > 0) {
      sh.settled.push_back({sl.job, sl.rev, per, ph.e.state(i)});
      sl.done = true;
      sh.credit += nominal(end_rev()) - before;
      return;
    }
    if (sl.rev == in_.transient) {
      if (&ph == &ph_[0] && phases_ == 2)
        sl.done = sl.moves = true;
      else
        begin_recorded(ph.e, i);
    }
    sh.credit += nominal(sl.rev) - before;
  }

  // A lane that ran its whole length (or was stopped as non-finite or runaway).
  void finish(phase& ph, std::size_t i, share& sh) {
    auto& sl = ph.slots[i];
    auto& o = (*out_)[sl.job];
    const auto& p = (*jobs_)[sl.job].p;
    o.v = observables_of(ph.e, i, ly_, in_.sections, p, &o.spectrum);
    sh.window.assign(std::size_t(window_) * 4, std::nan(""));
    const int have = std::min(sl.kept, window_);
    const double* last = last_sections(ph, i, have, sh.scratch);
    std::copy(last, last + std::size_t(have) * 4, sh.window.end() - std::ptrdiff_t(have) * 4);
    summary_(o, sh.window.data(), p);
    if (keep_window_) o.window = sh.window;
    sl.done = true;
  }

  // Lanes at their transient's end move to the recorded phase, finished slots of phase 0 take
  // pending jobs while the pool has room, and both phases close up.
  void refill() {
    auto& p0 = ph_[0];
    auto& p1 = ph_[1];
    std::size_t to = p1.e.lanes, moving = 0;
    for (const auto& sl : p0.slots) moving += sl.moves;
    if (moving > 0) p1.e.set_lanes(to + moving);
    for (std::size_t i = 0; i < p0.slots.size(); ++i) {
      if (!p0.slots[i].moves) continue;
      p1.e.copy_lane(p0.e, i, to);
      p1.slots.push_back(p0.slots[i]);
      p1.slots.back().done = p1.slots.back().moves = false;
      p1.ring.insert(p1.ring.end(), ring(p0, i), ring(p0, i) + std::size_t(history_) * 4);
      begin_recorded(p1.e, to++);
    }
    if (moving > 0) p1.e.fill_padding();
    compact(p1);
    std::size_t active = p1.slots.size();
    for (const auto& sl : p0.slots) active += !sl.done;
    for (std::size_t i = 0; i < p0.slots.size(); ++i)
      if (p0.slots[i].done && next_ < jobs_->size() && active < pool_) start(i), ++active;
    const std::size_t grow = std::min(jobs_->size() - next_, pool_ - std::min(pool_, active));
    if (grow > 0) {
      const std::size_t first = p0.e.lanes;
      p0.e.set_lanes(first + grow);
      p0.slots.resize(first + grow);
      p0.ring.resize(p0.slots.size() * std::size_t(history_) * 4);
      for (std::size_t i = first; i < first + grow; ++i) start(i);
    }
    compact(p0);
  }

  // Finished slots of ph filled from its end: as many moves as holes.
  void compact(phase& ph) {
    std::size_t n = ph.slots.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (!ph.slots[i].done) continue;
      while (n > i + 1 && ph.slots[n - 1].done) --n;
      if (n == i + 1) {
        n = i;
        break;
      }
      --n;
      ph.e.copy_lane(ph.e, n, i);
      ph.slots[i] = ph.slots[n];
      std::copy(ring(ph, n), ring(ph, n) + std::size_t(history_) * 4, ring(ph, i));
    }
    ph.slots.resize(n);
    ph.ring.resize(n * std::size_t(history_) * 4);
    ph.e.set_lanes(n);
  }

  void floquet();
};

}  // namespace rotorsweep::detail

#include "adaptive_floquet.hpp"
