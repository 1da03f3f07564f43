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
#include <numeric>
#include <vector>

#include "pass.hpp"
#include "rotorsweep/analysis.hpp"

namespace rotorsweep::detail {

/// One lane to integrate: its model and its start.
struct lane_job {
  model_params p;
  std::array<double, 4> start{};
};

/// What a lane gave: every observable (its period excepted), the spectrum (variational), its
/// last `window` sections, and whether (and where, in revolutions from its start) it settled.
struct lane_outcome {
  lane_values v{};
  std::array<double, 4> spectrum{};
  std::vector<double> window;  // [window][4]
  int settled_period = 0;      // 0: ran its whole length
  int settled_rev = 0;
};

/// Revolutions between settling checks: a divisor of the transient and of the recorded
/// revolutions in 8..32 where one exists, so that lanes that start together stay together
/// through their transient's end; else 16.
inline int check_interval(const integrator_settings& in) {
  const int g = std::gcd(in.transient, in.sections);
  for (int c = 32; c >= 8; --c)
    if (g % c == 0) return c;
  return 16;
}

template <class T>
class adaptive_pool {
 public:
  adaptive_pool(backend& be, const trig_table<T>& table, const integrator_settings& in,
                const lyapunov_settings& ly, const adaptive_settings& a, int window)
      : be_(be), table_(table), in_(in), ly_(ly), a_(a), window_(window), mode_(recorded_mode(ly)),
        check_(check_interval(in)), history_(std::max(window, a.history())) {}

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
    e_ = ensemble<T>{};
    e_.configure(jobs.front().p);
    e_.resize(std::min(pool, jobs.size()), check_, in_.steps_per_rev);
    e_.stepping = in_.contact_steps;
    slots_.assign(e_.lanes, {});
    ring_.assign(e_.lanes * std::size_t(history_) * 4, T(0));
    settled_.clear();
    for (std::size_t i = 0; i < slots_.size(); ++i) start(i);
    e_.fill_padding();
    while (e_.lanes > 0) {
      if (stop()) return false;
      int revs = check_;
      for (const auto& sl : slots_) revs = std::min(revs, next_event(sl.rev) - sl.rev);
      be_.advance(e_, table_, advance_request{0, revs, 0, mode_, ly_.eps});
      double credit = 0;
      for (std::size_t i = 0; i < slots_.size(); ++i) credit += after_revolutions(i, revs);
      if (settled_.size() >= std::max<std::size_t>(1, pool / 4)) floquet();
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
    bool done = false;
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
  kernels::lyapunov_mode mode_;
  int check_, history_;
  const std::vector<lane_job>* jobs_ = nullptr;
  std::vector<lane_outcome>* out_ = nullptr;
  std::size_t next_ = 0;
  ensemble<T> e_;
  std::vector<slot> slots_;
  std::vector<T> ring_;  // [slot][history_][4]: section of revolution n at n % history_
  std::vector<settled_lane> settled_;
  std::vector<double> scratch_;

  T* ring(std::size_t i) { return ring_.data() + i * std::size_t(history_) * 4; }
  // Slot i's last n sections, oldest first, into scratch_.
  const double* last_sections(std::size_t i, int n) {
    scratch_.resize(std::size_t(n) * 4);
    const T* r = ring(i);
    for (int k = 0; k < n; ++k) {
      const int rev = slots_[i].rev - n + k;
      std::copy(r + std::size_t(rev % history_) * 4, r + std::size_t(rev % history_) * 4 + 4,
                scratch_.begin() + std::size_t(k) * 4);
    }
    return scratch_.data();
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

  // Slot i takes the next job, as run_pass starts a lane: tangents seeded now and carried
  // through the transient; the twin seeded again at the transient's end.
  void start(std::size_t i) {
    auto& sl = slots_[i];
    sl = slot{next_++, 0, 0, false};
    const auto& j = (*jobs_)[sl.job];
    e_.set_params(i, j.p);
    e_.set_state(i, j.start);
    e_.flag[i] = 0;
    e_.reset_observers(i);
    begin_recorded(i);
    if (kernels::tangents_of(mode_) > 0) e_.seed_tangents(i);
  }
  void begin_recorded(std::size_t i) {
    e_.reset_observers(i);
    if (mode_ == kernels::lyapunov_mode::twin) e_.seed_twin(i, ly_.eps);
    for (auto& sums : e_.log_r) sums[i] = 0.0;
  }

  // Slot i after `revs` more revolutions: its sections kept, its transient ended, its end
  // or its settling found. Returns the progress credit.
  double after_revolutions(std::size_t i, int revs) {
    auto& sl = slots_[i];
    const double before = nominal(sl.rev);
    const T* src = e_.section_data.data() + i * std::size_t(check_) * 4;
    T* r = ring(i);
    for (int k = 0; k < revs; ++k)
      std::copy(src + k * 4, src + k * 4 + 4, r + std::size_t((sl.rev + k) % history_) * 4);
    sl.rev += revs;
    sl.kept = std::min(history_, sl.kept + revs);
    if (e_.flag[i] || sl.rev == end_rev()) {
      finish(i);
      return nominal(end_rev()) - before;
    }
    const auto& p = (*jobs_)[sl.job].p;
    const int n = std::min(sl.kept, a_.history());
    const int per = a_.enabled && sl.rev % check_ == 0 && n >= a_.repeats + 1
                        ? settled_period(last_sections(i, n), n, p, a_)
                        : 0;
    if (per > 0) {
      settled_.push_back({sl.job, sl.rev, per, e_.state(i)});
      sl.done = true;
      return nominal(end_rev()) - before;
    }
    if (sl.rev == in_.transient) begin_recorded(i);
    return nominal(sl.rev) - before;
  }

  // A lane that ran its whole length (or was stopped as non-finite or runaway).
  void finish(std::size_t i) {
    auto& sl = slots_[i];
    auto& o = (*out_)[sl.job];
    o.v = observables_of(e_, i, ly_, in_.sections, (*jobs_)[sl.job].p, &o.spectrum);
    o.window.assign(std::size_t(window_) * 4, std::nan(""));
    const int have = std::min(sl.kept, window_);
    const double* last = last_sections(i, have);
    std::copy(last, last + std::size_t(have) * 4, o.window.end() - std::ptrdiff_t(have) * 4);
    sl.done = true;
  }

  // Finished slots take pending jobs; the rest close up (the pool shrinks once none are left).
  void refill() {
    std::size_t n = 0;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].done && next_ < jobs_->size()) start(i);
      if (slots_[i].done) continue;
      if (n != i) {
        e_.copy_lane(i, n);
        std::swap(slots_[n], slots_[i]);
        std::copy(ring(i), ring(i) + std::size_t(history_) * 4, ring(n));
      }
      ++n;
    }
    slots_.resize(n);
    ring_.resize(n * std::size_t(history_) * 4);
    if (n < e_.lanes) e_.truncate(n);
    e_.fill_padding();
  }

  void floquet();
};

}  // namespace rotorsweep::detail

#include "adaptive_floquet.hpp"
