// Map jobs: the observables' names, the spec's derived settings and its checks.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "map_parts.hpp"
#include "pass.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep {

bool map_spec::observes(observable o) const {
  return std::find(observables.begin(), observables.end(), o) != observables.end();
}

int map_spec::window() const {
  const int m = period_window > 0 ? period_window : 4 * period.max_period;
  return std::max(1, std::min(integ.sections, m));
}

bool map_spec::keeps_sections() const { return observes(observable::period) || start.starts > 1 || basin(); }

bool map_spec::basin() const { return x.name.rfind("state.", 0) == 0 || y.name.rfind("state.", 0) == 0; }

int map_spec::rows_per_tile() const {
  if (tile_rows > 0) return static_cast<int>(std::min<std::int64_t>(tile_rows, y.count));
  // About 4096 pixel-starts per tile, and at least 16 tiles where there are rows enough:
  // small enough to lose little to a kill, large enough that the tile files stay few.
  const double per_row = double(x.count) * start.starts;
  const double rows = std::min(std::ceil(4096.0 / per_row), std::ceil(double(y.count) / 16.0));
  return static_cast<int>(std::clamp<double>(rows, 1.0, double(y.count)));
}

int map_spec::tile_count() const {
  const int r = rows_per_tile();
  return static_cast<int>((y.count + r - 1) / r);
}

namespace detail {
lyapunov_settings map_lyapunov(const map_spec& s) {
  lyapunov_settings ly = s.lyapunov;
  ly.enabled = s.observes(observable::mle);
  return ly;
}

double recorded_lanes(const map_spec& s) {
  return detail::trajectories_of(detail::recorded_mode(map_lyapunov(s)));
}
}  // namespace detail

using detail::map_lyapunov;
using detail::recorded_lanes;
using detail::row_params;

double map_lane_steps(const map_spec& s) {
  const double twin = recorded_lanes(s);
  return double(s.x.count) * double(s.y.count) * s.start.starts * s.integ.steps_per_rev *
         (double(s.integ.transient) + twin * s.integ.sections);
}

namespace detail {
std::vector<model_params> row_params(const map_spec& s, std::int64_t r) {
  param_set ps = s.params;
  const double y = s.y.value(r);
  set_param(ps, s.y.name, y);
  try {
    return sample_params(ps, s.x);
  } catch (const input_error& e) {
    throw input_error(e.message() + ", " + s.y.name + " = " + format_number(y));
  }
}

}  // namespace detail

void check_map_spec(const map_spec& s) {
  const auto& in = s.integ;
  if (s.x.name == s.y.name)
    throw input_error(field("x") + " and " + field("y") + " sweep the same parameter '" + s.x.name + "'");
  if (s.x.count > (1 << 20) || s.y.count > (1 << 20))
    throw input_error(field("x") + "/" + field("y") + ": at most 1048576 values per axis");
  check_run_settings(in, s.start, map_lyapunov(s), s.prec);
  if (s.start.starts > 4096)
    throw input_error(field("starts") + " must be in 1..4096, got " + std::to_string(s.start.starts));
  if (s.observables.empty()) throw input_error(field("observables") + ": name at least one");
  if (s.basin() && s.start.starts > 1)
    throw input_error(field("starts") +
                      ": a basin map (an axis of state.NAME) starts each pixel from its axes' state; "
                      "give one start");
  if (s.basin() && s.continuation_x)
    throw input_error(field("continuation") + ": a basin map starts each pixel from its own state");
  if (const auto& m = model_of(s.params.base); !m.has_force)
    for (auto o : s.observables)
      if (needs_contact_force(o))
        throw input_error(field("observables") + ": " + to_string(o) +
                          " needs a contact force, which model " + m.name + " has not");
  if (!(s.period.tol > 0) || !std::isfinite(s.period.tol))
    throw input_error(field("period_tol") + " must be a positive number");
  if (s.period.max_period < 1) throw input_error(field("period_max") + " must be >= 1");
  if (s.period_window < 0) throw input_error(field("period_window") + " must be >= 0 (0 = automatic)");
  if (!(s.attractor_tol > 0) || !std::isfinite(s.attractor_tol))
    throw input_error(field("attractor_tol") + " must be a positive number");
  if (s.adaptive.enabled) {
    if (s.continuation_x)
      throw input_error(field("adaptive") +
                        ": a continuation chain carries each state to the next pixel, so its lanes cannot "
                        "stop early; use adaptive off with continuation");
    if (!(s.adaptive.tol > 0) || !std::isfinite(s.adaptive.tol))
      throw input_error(field("settle_tol") + " must be a positive number");
    if (s.adaptive.max_period < 1 || s.adaptive.max_period > 64)
      throw input_error(field("settle_max_period") + " must be 1..64");
    if (s.adaptive.repeats < 2) throw input_error(field("settle_repeats") + " must be >= 2");
  }
  if (s.tile_rows < 0) throw input_error(field("tile_rows") + " must be >= 0 (0 = automatic)");
  // Memory: the assembled outputs (double) and the largest batch a tile alone makes.
  const double pixels = double(s.x.count) * double(s.y.count) * s.start.starts;
  const double out_bytes =
      pixels * (6 * 8.0 + 1 + 4 + (s.lyapunov.method == lyapunov_method::variational ? 32 : 0) +
                (s.start.starts > 1 ? 32 + 4.0 / s.start.starts : 0));
  const double tile_lanes =
      double(s.rows_per_tile()) * (s.continuation_x ? 1 : double(s.x.count)) * s.start.starts;
  const double bytes = out_bytes * 2 +
                       tile_lanes * (ensemble_lane_bytes(s.prec, s.keeps_sections() ? s.window() : 0) + 80) +
                       table_bytes(s.prec, in.steps_per_rev, s.params.base.blades);
  check_memory(bytes, "map", "use a smaller grid or fewer starts");
  // Every pixel valid: every row resolves with every x value (the first failure is named).
  for (std::int64_t r = 0; r < s.y.count; ++r) row_params(s, r);
}

double map_eta_seconds(double lane_steps_left, double run_steps, double elapsed, double calibration_rate) {
  const double observed = elapsed > 0 && run_steps > 0 ? run_steps / elapsed : 0;
  if (observed <= 0 && calibration_rate <= 0) return -1;
  if (lane_steps_left <= 0) return 0;
  if (observed <= 0) return lane_steps_left / calibration_rate;
  if (calibration_rate <= 0) return lane_steps_left / observed;
  const double f = run_steps / (run_steps + lane_steps_left);
  return lane_steps_left * (f / observed + (1 - f) / calibration_rate);
}

}  // namespace rotorsweep
