#include "rotorsweep/meta.hpp"

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

#include "rotorsweep/version.hpp"

namespace rotorsweep {

std::string version() { return ROTORSWEEP_VERSION; }

namespace {

nlohmann::ordered_json params_json(const model_params& p) {
  nlohmann::ordered_json j;
  for (const auto& info : param_table())
    if (!info.derived) j[info.name] = get_param(p, info.name);
  j["contact"] = to_string(p.contact);
  j["blades"] = p.blades;
  j["derived"] = {{"xi", get_param(p, "xi")},
                  {"k1_over_k", get_param(p, "k1_over_k")},
                  {"delta", get_param(p, "delta")},
                  {"omega_n", p.omega_n()}};
  return j;
}

std::string utc_now() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::string bifurcation_meta_json(const bifurcation_spec& spec, const bifurcation_result& r, const backend& be,
                                  const run_context& ctx) {
  nlohmann::ordered_json j;
  j["rotorsweep_version"] = version();
  j["command"] = ctx.command;
  j["command_line"] = ctx.command_line;
  j["created_utc"] = utc_now();
  j["preset"] = ctx.preset;
  // Base parameters with the swept one at its first value; per-sample values in "grid".
  j["parameters"] = params_json(r.samples.front());
  nlohmann::ordered_json axis;
  axis["name"] = spec.axis.name;
  axis["from"] = spec.axis.from;
  axis["to"] = spec.axis.to;
  axis["count"] = spec.axis.count;
  axis["file"] = "axis.npy";
  // A derived name is recorded as the base parameters it resolves to, per sample.
  for (const char* base : {"c", "k1", "R"}) {
    bool varies = false;
    for (const auto& p : r.samples)
      if (get_param(p, base) != get_param(r.samples.front(), base)) varies = true;
    if (varies && spec.axis.name != base) {
      std::vector<double> v;
      for (const auto& p : r.samples) v.push_back(get_param(p, base));
      axis["resolved"][base] = v;
    }
  }
  j["grid"] = {{"axes", nlohmann::ordered_json::array({axis})}};
  j["integrator"] = {{"method", "rk4, phase as independent variable"},
                     {"steps_per_rev", spec.integ.steps_per_rev},
                     {"transient_revolutions", spec.integ.transient},
                     {"sections", spec.integ.sections},
                     {"section_phase", "2 pi"},
                     {"mode", spec.continuation ? "continuation" : "independent"}};
  if (ctx.convergence_max_diff >= 0)
    j["integrator"]["convergence_check"] = {
        {"compared_with_steps_per_rev", 2 * spec.integ.steps_per_rev},
        {"max_section_difference_scaled", ctx.convergence_max_diff},
        {"scale", "x, y by delta; vx, vy by delta * omega_n"}};
  const auto& box = spec.start.box;
  j["starts"] = {{"count", spec.start.starts},
                 {"initial", spec.start.initial},
                 {"box", box ? nlohmann::ordered_json(*box) : nlohmann::ordered_json("default: delta, delta, delta*w_n, delta*w_n")},
                 {"seed", spec.start.seed},
                 {"file", "starts.npy"}};
  j["backend"] = {{"name", be.name()},
                  {"instruction_set", be.instruction_set()},
                  {"threads", be.threads()},
                  {"precision", to_string(spec.prec)}};
  std::size_t flagged = 0;
  for (auto f : r.flag) flagged += f;
  if (spec.lyapunov.enabled)
    j["lyapunov"] = {{"method", spec.lyapunov.variational ? "variational" : "twin"},
                     {"eps_scaled", spec.lyapunov.eps},
                     {"renormalised", spec.lyapunov.variational ? "QR (Gram-Schmidt) every revolution, scaled state"
                                                                : "at every section (phase 2 pi)"},
                     {"averaged_revolutions", spec.integ.sections},
                     {"unit", "1/s"},
                     {"file", "mle.npy"}};
  else
    j["periods"] = {{"file", "period.npy"},
                  {"tolerance_scaled", ctx.period_tol},
                  {"max_period", ctx.period_max},
                  {"meaning", "smallest p with |s[i+p] - s[i]| < tol over the recorded sections; 0 = not periodic"}};
  j["outputs"] = {{"poincare", spec.keep_sections ? "poincare.npy" : "not stored"},
                  {"plot", ctx.plot},
                  {"flagged_lanes", flagged}};
  j["timing"] = {{"wall_seconds", r.wall_seconds},
                 {"lane_steps", r.lane_steps},
                 {"lane_steps_per_second", r.wall_seconds > 0 ? r.lane_steps / r.wall_seconds : 0.0}};
  return j.dump(2) + "\n";
}

}  // namespace rotorsweep

#include <filesystem>

#include "rotorsweep/analysis.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/plot.hpp"

namespace rotorsweep {

namespace {
std::vector<std::int64_t> lane_shape_of(const bifurcation_result& r) {
  return r.starts == 1 ? std::vector<std::int64_t>{r.count} : std::vector<std::int64_t>{r.count, r.starts};
}
std::vector<std::int64_t> with_tail(std::vector<std::int64_t> s, std::initializer_list<std::int64_t> tail) {
  s.insert(s.end(), tail);
  return s;
}
// axis, starts and the per-lane observables: what every sweep writes.
void write_lane_files(const std::filesystem::path& d, const bifurcation_spec& spec, const bifurcation_result& r) {
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  const auto lane_shape = lane_shape_of(r);
  write_npy(d / "axis.npy", r.axis_values, {r.count});
  write_npy(d / "starts.npy", r.initial_states, with_tail(lane_shape, {4}));
  write_npy(d / "max_force.npy", r.max_force, lane_shape, dt);
  write_npy(d / "amplitude.npy", r.amplitude, lane_shape, dt);
  write_npy(d / "contact_fraction.npy", r.contact_fraction, lane_shape);
  write_npy(d / "flag.npy", r.flag, lane_shape);
}
}  // namespace

void write_bifurcation_outputs(const std::string& dir, const bifurcation_spec& spec, const bifurcation_result& r,
                               const backend& be, const run_context& ctx, plot_coord coord) {
  const std::filesystem::path d(dir);
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  const auto lane_shape = lane_shape_of(r);
  write_npy(d / "poincare.npy", r.sections_data, with_tail(lane_shape, {r.sections, 4}), dt);
  write_lane_files(d, spec, r);
  const auto periods = detect_periods(r.sections_data, r.sections, r.samples, r.starts, {ctx.period_tol, ctx.period_max});
  write_npy(d / "period.npy", periods, lane_shape);
  const std::string title = "bifurcation: " + to_string(coord) + " vs " + spec.axis.name + "  (" +
                            to_string(r.samples.front().contact) + " contact, N = " +
                            std::to_string(spec.integ.steps_per_rev) + ", " +
                            (spec.continuation ? "continuation" : "independent") + ")";
  write_png(d / "bifurcation.png", bifurcation_image(r, spec.axis.name, coord, title));
  write_png(d / "max_force.png", curve_image(r.axis_values, r.max_force, r.starts, spec.axis.name,
                                             "max contact force [N]", "maximum contact force vs " + spec.axis.name,
                                             false));
  write_file_atomic(d / "meta.json", bifurcation_meta_json(spec, r, be, ctx));
}

void write_lyapunov_outputs(const std::string& dir, const bifurcation_spec& spec, const bifurcation_result& r,
                            const backend& be, const run_context& ctx) {
  const std::filesystem::path d(dir);
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  write_npy(d / "mle.npy", r.mle, lane_shape_of(r), dt);
  if (spec.lyapunov.variational) write_npy(d / "spectrum.npy", r.spectrum, with_tail(lane_shape_of(r), {4}), dt);
  write_lane_files(d, spec, r);
  const std::string title = "largest Lyapunov exponent vs " + spec.axis.name + "  (" +
                            (spec.lyapunov.variational ? std::string("variational")
                                                       : "twin, eps = " + format_number(spec.lyapunov.eps)) +
                            ", " + std::to_string(spec.integ.sections) +
                            " revolutions, N = " + std::to_string(spec.integ.steps_per_rev) + ")";
  write_png(d / "lyapunov.png", curve_image(r.axis_values, r.mle, r.starts, spec.axis.name, "lambda_max [1/s]", title, true));
  write_file_atomic(d / "meta.json", bifurcation_meta_json(spec, r, be, ctx));
}

}  // namespace rotorsweep
