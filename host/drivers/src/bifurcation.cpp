#include "rotorsweep/bifurcation.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <string>

#include "pass.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep {

std::string to_string(precision p) { return p == precision::float64 ? "double" : "float"; }

std::string to_string(lyapunov_method m) {
  return m == lyapunov_method::twin ? "twin" : m == lyapunov_method::variational ? "variational" : "tangent";
}

lyapunov_method parse_lyapunov_method(std::string_view t) {
  for (auto m : {lyapunov_method::twin, lyapunov_method::variational, lyapunov_method::tangent})
    if (t == to_string(m)) return m;
  throw input_error("unknown " + field("method") + " '" + std::string(t) +
                    "' (known: twin, variational, tangent)");
}

std::string to_string(kernels::contact_steps c) {
  return c == kernels::contact_steps::split ? "split" : "fixed";
}

kernels::contact_steps parse_contact_steps(std::string_view t) {
  if (t == "split") return kernels::contact_steps::split;
  if (t == "fixed") return kernels::contact_steps::fixed;
  throw input_error("unknown " + field("contact_steps") + " '" + std::string(t) + "' (known: split, fixed)");
}

precision parse_precision(std::string_view t) {
  if (t == "double" || t == "float64") return precision::float64;
  if (t == "float" || t == "float32") return precision::float32;
  throw input_error("unknown precision '" + std::string(t) + "' (known: double, float)");
}

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 1e18;
}

void check_memory(double bytes, const std::string& what, const std::string& advice) {
  const double avail = available_memory_bytes();
  if (bytes > 0.8 * avail)
    throw input_error("the " + what + " needs about " + format_number(bytes / 1073741824.0) +
                      " GiB of memory, more than the " + format_number(avail / 1073741824.0) +
                      " GiB available: " + advice);
}

namespace {

std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

double start_draw(std::uint64_t seed, std::uint64_t sample, std::uint64_t start, int comp) {
  std::uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ sample);
  h = splitmix64(h ^ start);
  h = splitmix64(h ^ static_cast<std::uint64_t>(comp));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

std::array<double, 4> default_start_box(const model_params& p) {
  if (p.model != kernels::rotor_model) {
    // A plain model's state has no natural scale: unit half widths in its own units.
    std::array<double, 4> box{0, 0, 0, 0};
    for (int c = 0; c < model_of(p).dim; ++c) box[c] = 1.0;
    return box;
  }
  const double d = p.R - p.L;
  return {d, d, d * p.omega_n(), d * p.omega_n()};
}

std::array<double, 4> start_state(const start_settings& s, const std::array<double, 4>& box,
                                  std::uint64_t sample, int k, const model_params* p) {
  std::array<double, 4> out{};
  for (int c = 0; c < 4; ++c) {
    const double u = k == 0 ? 0.5 : start_draw(s.seed, sample, static_cast<std::uint64_t>(k), c);
    const double centre = p && std::isfinite(p->initial[c]) ? p->initial[c] : s.initial[c];
    out[c] = centre + box[c] * (2.0 * u - 1.0);
  }
  return out;
}

namespace {

std::size_t lanes_of(const bifurcation_spec& s) {
  return s.continuation ? static_cast<std::size_t>(s.start.starts)
                        : static_cast<std::size_t>(s.axis.count) * s.start.starts;
}

}  // namespace

double planned_lane_steps(const bifurcation_spec& s) {
  const double twin = detail::trajectories_of(detail::recorded_mode(s.lyapunov));
  return double(s.axis.count) * s.start.starts * s.integ.steps_per_rev *
         (double(s.integ.transient) + twin * s.integ.sections);
}

double ensemble_lane_bytes(precision p, int kept_sections) {
  const double elem = p == precision::float64 ? 8.0 : 4.0;
  return elem * (26 + kernels::coeff_count + 4.0 * kept_sections) + 88;
}

double table_bytes(precision p, int steps_per_rev, int blades) {
  return (p == precision::float64 ? 8.0 : 4.0) * double(kernels::table_values(steps_per_rev, blades));
}

void check_run_settings(const integrator_settings& in, const start_settings& st, const lyapunov_settings& ly,
                        precision prec) {
  if (in.steps_per_rev < 4 || in.steps_per_rev > (1 << 24))
    throw input_error(field("steps_per_rev") + " must be in 4..16777216, got " +
                      std::to_string(in.steps_per_rev));
  if (in.transient < 0)
    throw input_error(field("transient") + " must be >= 0, got " + std::to_string(in.transient));
  if (in.sections < 1)
    throw input_error(field("sections") + " must be >= 1, got " + std::to_string(in.sections));
  if (double(in.transient) + in.sections > 2e9)
    throw input_error(field("transient") + " + " + field("sections") + " is too large");
  if (st.starts < 1) throw input_error(field("starts") + " must be >= 1, got " + std::to_string(st.starts));
  for (double v : st.initial)
    if (!std::isfinite(v)) throw input_error(field("initial") + " must be four finite numbers");
  if (st.box)
    for (double v : *st.box)
      if (!std::isfinite(v) || v < 0)
        throw input_error(field("start_box") + " must be four finite numbers >= 0");
  if (ly.enabled && !(ly.eps > 0 && ly.eps < 1))
    throw input_error(field("eps") + " must be in (0, 1), got " + format_number(ly.eps));
  if (ly.twin() && prec == precision::float32)
    throw input_error(field("method") + " twin needs " + field("precision") +
                      " double: in float the twin collapses onto its base (eps below the rounding) or, "
                      "with an eps float resolves, leaves the linear range; use " +
                      field("method") + " tangent or variational, which are as exact in float as in double");
}

void check_spec(const bifurcation_spec& spec) {
  const auto& in = spec.integ;
  check_run_settings(in, spec.start, spec.lyapunov, spec.prec);
  if (spec.axis.count < 1) throw input_error("sweep COUNT must be >= 1");
  if (!(spec.period.tol > 0) || !std::isfinite(spec.period.tol))
    throw input_error(field("period_tol") + " must be a positive number");
  if (spec.period.max_period < 1) throw input_error(field("period_max") + " must be >= 1");
  // Memory: outputs in double plus the ensemble (state, coefficients, observers, sections).
  const double lanes_out = double(spec.axis.count) * spec.start.starts;
  const int kept = spec.keep_sections ? in.sections : 0;
  const double bytes = lanes_out * (double(kept) * 4 * 8.0 + 9 * 8.0 + 4 * 8.0 + sizeof(model_params)) +
                       double(lanes_of(spec)) * ensemble_lane_bytes(spec.prec, kept) +
                       table_bytes(spec.prec, in.steps_per_rev, spec.params.base.blades);
  check_memory(bytes, "sweep", "use fewer samples, starts or sections");
  sample_params(spec.params, spec.axis);  // every sample valid
}

std::vector<double> start_states(const bifurcation_spec& spec, const std::vector<model_params>& samples) {
  const int K = spec.start.starts;
  const auto count = static_cast<std::size_t>(spec.axis.count);
  const auto box = spec.start.box.value_or(default_start_box(samples[0]));
  std::vector<double> out(count * K * 4);
  for (std::size_t i = 0; i < count; ++i)
    for (int k = 0; k < K; ++k) {
      const auto st =
          start_state(spec.start, box, spec.continuation ? 0 : i, k, &samples[spec.continuation ? 0 : i]);
      std::copy(st.begin(), st.end(), out.begin() + (i * K + k) * 4);
    }
  return out;
}

}  // namespace rotorsweep
