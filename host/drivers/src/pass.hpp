// One integration pass of an ensemble (transient, then recorded revolutions) and the
// observables of one lane after it: what the sweeps and the maps share. Internal to host/.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/observables.hpp"

namespace rotorsweep::detail {

// What rides along in the recorded revolutions.
inline kernels::lyapunov_mode recorded_mode(const lyapunov_settings& ly) {
  if (!ly.enabled) return kernels::lyapunov_mode::none;
  switch (ly.method) {
    case lyapunov_method::variational:
      return kernels::lyapunov_mode::variational;
    case lyapunov_method::tangent:
      return kernels::lyapunov_mode::tangent;
    default:
      return kernels::lyapunov_mode::twin;
  }
}

// Trajectories a lane integrates in a mode: a twin is a trajectory of its own, tangent
// vectors are not counted. Lane-step counts and rates use it.
inline double trajectories_of(kernels::lyapunov_mode m) {
  return m == kernels::lyapunov_mode::twin ? 2.0 : 1.0;
}

// The twins or tangents of mode m at the start of the recorded revolutions.
template <class T>
void seed_lyapunov(ensemble<T>& e, kernels::lyapunov_mode m, double eps) {
  if (m == kernels::lyapunov_mode::twin)
    e.seed_twins(eps);
  else if (kernels::tangents_of(m) > 0)
    e.seed_tangents();
}

template <class T>
void seed_lyapunov(ensemble<T>& e, const lyapunov_settings& ly) {
  seed_lyapunov(e, recorded_mode(ly), ly.eps);
}

// Transient revolutions, then observers reset and the twins seeded, then the recorded ones;
// sections are kept for revolutions >= record_from. Tangent vectors are seeded before the
// transient and carried through it, so that the recorded revolutions start from vectors
// aligned with the orbit's most expanding directions (seeded at its end, a vector takes
// hundreds of revolutions to turn on a grazing orbit); only their sums are cleared then. Calls go in chunks
// of about be.lane_steps_per_call() lane-steps; after each, after_call(lane_steps) (a twin counts as a lane).
// stop() is asked before every call; true ends the pass, which then returns false.
template <class T, class Stop, class After>
bool run_pass(ensemble<T>& e, const trig_table<T>& table, backend& be, const integrator_settings& in,
              const lyapunov_settings& ly, int record_from, Stop&& stop, After&& after_call) {
  const double lane_rev = double(e.lanes) * in.steps_per_rev;
  const int chunk = static_cast<int>(
      std::clamp(std::floor(be.lane_steps_per_call() / (double(e.padded) * in.steps_per_rev)), 1.0, 1e6));
  const auto recorded = recorded_mode(ly);
  const bool tangents = kernels::tangents_of(recorded) > 0;
  auto run = [&](int from, int to) {
    for (int r = from; r < to;) {
      if (stop()) return false;
      const int n = std::min(chunk, to - r);
      const auto mode = r < in.transient && !tangents ? kernels::lyapunov_mode::none : recorded;
      be.advance(e, table, advance_request{r, n, record_from, mode, ly.eps});
      r += n;
      after_call(lane_rev * n * trajectories_of(mode));
    }
    return true;
  };
  if (tangents) seed_lyapunov(e, ly);
  if (!run(0, in.transient)) return false;
  e.reset_observers();
  if (tangents)
    e.clear_tangent_sums();
  else
    seed_lyapunov(e, ly);
  return run(in.transient, in.transient + in.sections);
}

// Every observable of a lane after a pass of `sections` recorded revolutions at model p, in
// double, but its period (which needs the kept sections); NaN where the lane was stopped.
// spectrum, when given, receives the variational spectrum, descending.
template <class T>
lane_values observables_of(const ensemble<T>& e, std::size_t lane, const lyapunov_settings& ly, int sections,
                           const model_params& p, std::array<double, 4>* spectrum = nullptr) {
  lane_values v{};
  const bool bad = e.flag[lane] != 0;
  const double nan = std::nan("");
  v[int(observable::flag)] = e.flag[lane];
  v[int(observable::max_force)] = bad ? nan : double(e.max_force_h[lane]) * e.force_scale[lane];
  v[int(observable::amplitude)] = bad ? nan : std::sqrt(double(e.max_r2[lane]));
  v[int(observable::contact_fraction)] =
      bad ? nan : (e.observed_steps[lane] > 0 ? e.contact_steps[lane] / e.observed_steps[lane] : 0.0);
  if (ly.enabled) {
    const double t = recorded_time(p, sections);
    double& mle = v[int(observable::mle)];
    if (ly.method == lyapunov_method::variational) {
      // A model of dimension D has D exponents; the rest of the row stays NaN.
      std::array<double, 4> sp{nan, nan, nan, nan};
      for (int k = 0; k < e.dim; ++k) sp[k] = bad ? nan : e.log_r[k][lane] / t;
      std::sort(sp.begin(), sp.begin() + e.dim, [](double a, double b) { return a > b; });
      mle = sp[0];
      if (spectrum) *spectrum = sp;
    } else if (ly.method == lyapunov_method::tangent) {
      mle = bad ? nan : e.log_r[0][lane] / t;
    } else {
      mle = bad ? nan : e.log_sum[lane] / t;
    }
  }
  return v;
}

}  // namespace rotorsweep::detail
