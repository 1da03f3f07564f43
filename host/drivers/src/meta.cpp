#include "rotorsweep/meta.hpp"

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

#include "rotorsweep/colormap.hpp"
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

// The start settings; `box_of` says whose delta the default box uses.
nlohmann::ordered_json starts_json(const start_settings& st, const std::string& box_of) {
  return {{"count", st.starts},
          {"initial", st.initial},
          {"box", st.box ? nlohmann::ordered_json(*st.box)
                         : nlohmann::ordered_json("default: delta, delta, delta*w_n, delta*w_n" + box_of)},
          {"seed", st.seed}};
}

nlohmann::ordered_json backend_json(const backend& be, precision p) {
  return {{"name", be.name()},
          {"instruction_set", be.instruction_set()},
          {"threads", be.threads()},
          {"precision", to_string(p)}};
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

std::string bifurcation_meta_json(const bifurcation_spec& spec, const bifurcation_result& r,
                                  const backend& be, const run_context& ctx) {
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
    j["integrator"]["convergence_check"] = {{"compared_with_steps_per_rev", 2 * spec.integ.steps_per_rev},
                                            {"max_section_difference_scaled", ctx.convergence_max_diff},
                                            {"scale", "x, y by delta; vx, vy by delta * omega_n"}};
  j["starts"] = starts_json(spec.start, "");
  j["starts"]["file"] = "starts.npy";
  j["backend"] = backend_json(be, spec.prec);
  std::size_t flagged = 0;
  for (auto f : r.flag) flagged += f;
  if (spec.lyapunov.enabled)
    j["lyapunov"] = {
        {"method", to_string(spec.lyapunov.method)},
        {"eps_scaled", spec.lyapunov.eps},
        {"renormalised", spec.lyapunov.method == lyapunov_method::variational
                             ? "QR (Gram-Schmidt) every revolution, scaled state"
                         : spec.lyapunov.method == lyapunov_method::tangent
                             ? "normalised every revolution, scaled state"
                             : "at every section (phase 2 pi)"},
        {"averaged_revolutions", spec.integ.sections},
        {"unit", "1/s"},
        {"file", "mle.npy"}};
  else
    j["periods"] = {
        {"file", "period.npy"},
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
void write_lane_files(const std::filesystem::path& d, const bifurcation_spec& spec,
                      const bifurcation_result& r) {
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

void write_bifurcation_outputs(const std::string& dir, const bifurcation_spec& spec,
                               const bifurcation_result& r, const backend& be, const run_context& ctx,
                               plot_coord coord) {
  const std::filesystem::path d(dir);
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  const auto lane_shape = lane_shape_of(r);
  write_npy(d / "poincare.npy", r.sections_data, with_tail(lane_shape, {r.sections, 4}), dt);
  write_lane_files(d, spec, r);
  const auto periods =
      detect_periods(r.sections_data, r.sections, r.samples, r.starts, {ctx.period_tol, ctx.period_max});
  write_npy(d / "period.npy", periods, lane_shape);
  const std::string title = "bifurcation: " + to_string(coord) + " vs " + spec.axis.name + "  (" +
                            to_string(r.samples.front().contact) +
                            " contact, N = " + std::to_string(spec.integ.steps_per_rev) + ", " +
                            (spec.continuation ? "continuation" : "independent") + ")";
  write_png(d / "bifurcation.png", bifurcation_image(r, spec.axis.name, coord, title));
  write_png(d / "max_force.png",
            curve_image(r.axis_values, r.max_force, r.starts, spec.axis.name, "max contact force [N]",
                        "maximum contact force vs " + spec.axis.name, false));
  write_file_atomic(d / "meta.json", bifurcation_meta_json(spec, r, be, ctx));
}

void write_lyapunov_outputs(const std::string& dir, const bifurcation_spec& spec, const bifurcation_result& r,
                            const backend& be, const run_context& ctx) {
  const std::filesystem::path d(dir);
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  write_npy(d / "mle.npy", r.mle, lane_shape_of(r), dt);
  if (spec.lyapunov.spectrum())
    write_npy(d / "spectrum.npy", r.spectrum, with_tail(lane_shape_of(r), {4}), dt);
  write_lane_files(d, spec, r);
  const std::string title = "largest Lyapunov exponent vs " + spec.axis.name + "  (" +
                            (spec.lyapunov.twin() ? "twin, eps = " + format_number(spec.lyapunov.eps)
                                                  : to_string(spec.lyapunov.method)) +
                            ", " + std::to_string(spec.integ.sections) +
                            " revolutions, N = " + std::to_string(spec.integ.steps_per_rev) + ")";
  write_png(d / "lyapunov.png",
            curve_image(r.axis_values, r.mle, r.starts, spec.axis.name, "lambda_max [1/s]", title, true));
  write_file_atomic(d / "meta.json", bifurcation_meta_json(spec, r, be, ctx));
}

}  // namespace rotorsweep

namespace rotorsweep {

std::string map_meta_json(const map_spec& spec, const map_outcome& o, const backend& be,
                          const map_context& ctx) {
  nlohmann::ordered_json j;
  j["rotorsweep_version"] = version();
  j["command"] = "map";
  j["command_line"] = ctx.command_line;
  j["created_utc"] = utc_now();
  j["preset"] = ctx.preset;
  // The parameters of pixel (0, 0): both swept ones at their first values.
  param_set first = spec.params;
  set_param(first, spec.y.name, spec.y.from);
  set_param(first, spec.x.name, spec.x.from);
  j["parameters"] = params_json(resolve(first));
  auto axis = [](const axis_spec& a, const char* file) {
    return nlohmann::ordered_json{
        {"name", a.name}, {"from", a.from}, {"to", a.to}, {"count", a.count}, {"file", file}};
  };
  j["grid"] = {{"x", axis(spec.x, "x.npy")},
               {"y", axis(spec.y, "y.npy")},
               {"layout", "[NY, NX] (row i = y[i], column j = x[j]); [NY, NX, K] with K starts"}};
  j["integrator"] = {{"method", "rk4, phase as independent variable"},
                     {"steps_per_rev", spec.integ.steps_per_rev},
                     {"transient_revolutions", spec.integ.transient},
                     {"recorded_revolutions", spec.integ.sections},
                     {"mode", spec.continuation_x ? "continuation along x" : "independent"}};
  j["starts"] = starts_json(spec.start, " of pixel (0, 0)");
  if (spec.start.starts > 1) {
    j["starts"]["file"] = "starts.npy";
    j["attractors"] = {{"file", "attractors.npy"},
                       {"tolerance_scaled", spec.attractor_tol},
                       {"meaning",
                        "distinct attractors among the unflagged starts of a pixel: periodic starts match "
                        "by period and section, others by the centre and spread of their section clouds"}};
  }
  j["backend"] = backend_json(be, spec.prec);
  j["backend"]["result_identity"] = be.result_identity();
  nlohmann::ordered_json obs = nlohmann::ordered_json::array();
  for (auto v : spec.observables) obs.push_back(to_string(v) + ".npy");
  j["observables"] = obs;
  if (spec.observes(map_observable::mle))
    j["lyapunov"] = {{"method", to_string(spec.lyapunov.method)},
                     {"eps_scaled", spec.lyapunov.eps},
                     {"averaged_revolutions", spec.integ.sections},
                     {"unit", "1/s"}};
  if (spec.keeps_sections())
    j["periods"] = {
        {"tolerance_scaled", spec.period.tol},
        {"max_period", spec.period.max_period},
        {"window_sections", spec.window()},
        {"meaning", "smallest p with |s[i+p] - s[i]| < tol over the last window sections; 0 = not periodic"}};
  std::size_t flagged = 0;
  for (auto f : o.result.flag) flagged += f;
  j["outputs"] = {{"flagged_lanes", flagged},
                  {"colour_scale", ctx.log_scale ? "log (magnitudes)" : "linear"}};
  j["tiles"] = {
      {"count", o.tiles_total}, {"rows_per_tile", spec.rows_per_tile()}, {"resumed", o.tiles_resumed}};
  j["timing"] = {{"wall_seconds", o.wall_seconds},
                 {"lane_steps", map_lane_steps(spec)},
                 {"lane_steps_this_process", o.lane_steps_run},
                 {"lane_steps_per_second", o.wall_seconds > 0 ? o.lane_steps_run / o.wall_seconds : 0.0},
                 {"estimated_seconds", o.estimate_seconds}};
  return j.dump(2) + "\n";
}

void write_map_outputs(const std::string& dir, const map_spec& spec, const map_outcome& o, const backend& be,
                       const map_context& ctx) {
  const std::filesystem::path d(dir);
  const auto& r = o.result;
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  const int K = r.starts;
  std::vector<std::int64_t> shape{r.ny, r.nx};
  if (K > 1) shape.push_back(K);
  auto with4 = [&] {
    auto s = shape;
    s.push_back(4);
    return s;
  };
  write_npy(d / "x.npy", r.x_values, {r.nx});
  write_npy(d / "y.npy", r.y_values, {r.ny});
  const std::size_t pixels = static_cast<std::size_t>(r.nx * r.ny);
  auto start0 = [&](const auto& v) {
    std::vector<double> out(pixels);
    for (std::size_t i = 0; i < pixels; ++i) out[i] = static_cast<double>(v[i * K]);
    return out;
  };
  std::vector<std::uint8_t> flag0(pixels);
  for (std::size_t i = 0; i < pixels; ++i) flag0[i] = r.flag[i * K];
  const std::string grid = spec.x.name + " x " + spec.y.name;
  const std::string of_k = K > 1 ? " (start 0 of " + std::to_string(K) + ")" : "";
  auto image = [&](std::vector<double> values, const std::string& value_label, const std::string& title,
                   map_scale scale) {
    map_image_spec m;
    m.values = std::move(values);
    m.flagged = flag0;
    m.x = spec.x;
    m.y = spec.y;
    m.x_label = spec.x.name;
    m.y_label = spec.y.name;
    m.value_label = value_label;
    m.title = title + of_k;
    m.scale = scale;
    return m;
  };
  const map_scale mag = ctx.log_scale ? map_scale::log : map_scale::linear;
  for (auto obs : spec.observables) {
    const std::string name = to_string(obs);
    map_image_spec m;
    switch (obs) {
      case map_observable::mle:
        write_npy(d / "mle.npy", r.mle, shape, dt);
        if (spec.lyapunov.method == lyapunov_method::variational)
          write_npy(d / "spectrum.npy", r.spectrum, with4(), dt);
        m = image(start0(r.mle), "lambda_max [1/s]",
                  "largest Lyapunov exponent over " + grid + " (" +
                      to_string(spec.lyapunov.method) + ", " +
                      std::to_string(spec.integ.sections) + " rev)",
                  map_scale::diverging);
        break;
      case map_observable::period:
        write_npy(d / "period.npy", r.period, shape);
        m = image(start0(r.period), "period [rev]", "period of the Poincare sections over " + grid,
                  map_scale::categorical);
        m.zero_label = "not periodic";
        m.always_zero_entry = true;
        break;
      case map_observable::amplitude:
        write_npy(d / "amplitude.npy", r.amplitude, shape, dt);
        m = image(start0(r.amplitude), "max amplitude [m]", "max amplitude sqrt(x^2+y^2) over " + grid, mag);
        break;
      case map_observable::max_force:
        write_npy(d / "max_force.npy", r.max_force, shape, dt);
        m = image(start0(r.max_force), "max contact force [N]", "max contact force over " + grid, mag);
        break;
      case map_observable::contact_fraction:
        write_npy(d / "contact_fraction.npy", r.contact_fraction, shape);
        m = image(start0(r.contact_fraction), "fraction of steps in contact", "contact fraction over " + grid,
                  mag);
        break;
      case map_observable::flag:
        write_npy(d / "flag.npy", r.flag, shape);
        m = image(start0(r.flag), "flag", "non-finite or runaway lanes over " + grid, map_scale::categorical);
        m.zero_colour = rgb{200, 200, 200};
        m.zero_label = "finite";
        m.always_zero_entry = true;
        break;
    }
    write_png(d / (name + ".png"), map_image(m));
  }
  if (K > 1) {
    write_npy(d / "starts.npy", r.initial_states, with4());
    std::vector<double> a(r.attractors.begin(), r.attractors.end());
    auto m = image(a, "attractors", "distinct attractors among " + std::to_string(K) + " starts over " + grid,
                   map_scale::categorical);
    m.title = "distinct attractors among " + std::to_string(K) + " starts over " + grid;
    m.flagged.clear();
    m.zero_colour = nan_colour;
    m.zero_label = "every start flagged";
    write_npy(d / "attractors.npy", r.attractors, {r.ny, r.nx});
    write_png(d / "attractors.png", map_image(m));
  }
  write_file_atomic(d / "meta.json", map_meta_json(spec, o, be, ctx));
}

}  // namespace rotorsweep
