#include "rotorsweep/meta.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>

#include "rotorsweep/models.hpp"
#include "rotorsweep/observables.hpp"
#include "rotorsweep/version.hpp"

namespace rotorsweep {

std::string version() { return ROTORSWEEP_VERSION; }

namespace {

nlohmann::ordered_json params_json(const model_params& p) {
  nlohmann::ordered_json j;
  const auto& m = model_of(p);
  for (int c = 0; c < m.dim; ++c)
    if (std::isfinite(p.initial[c])) j[std::string("state.") + m.state[c].name] = p.initial[c];
  if (m.plain()) {
    for (const auto& info : param_table(p.model))
      if (!info.derived) j[info.name] = get_param(p, info.name);
    j["section_time"] = section_time(p);
    return j;
  }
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

std::string integrator_method(const model_params& p) {
  return model_of(p).plain() ? "rk4 in the model's time, steps_per_rev steps a section"
                             : "rk4, phase as independent variable";
}

// The model's name and its state's components (the last axis of poincare.npy and starts.npy).
nlohmann::ordered_json model_json(const model_params& p) {
  const auto& m = model_of(p);
  nlohmann::ordered_json state = nlohmann::ordered_json::array();
  for (const auto& c : m.state) state.push_back({{"name", c.name}, {"unit", c.unit}});
  return {{"name", m.name}, {"title", m.title}, {"state", state}};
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

// Every observable the run wrote: its file, unit and meaning (observables.hpp).
nlohmann::ordered_json observables_json(const observable_columns& values, const model_params& p) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  const auto& m = model_of(p);
  for (const auto& o : observable_table()) {
    if (!values.has(o.id)) continue;
    // A plain model's amplitude is its own (kernels/core/plain_model.hpp: amplitude2).
    const bool own = m.plain() && o.id == observable::amplitude;
    out.push_back({{"name", o.name},
                   {"file", std::string(o.name) + ".npy"},
                   {"unit", own ? m.state[0].unit : o.unit},
                   {"meaning", own ? "maximum amplitude of model " + m.name +
                                         " over the recorded sections (default: |" + m.state[0].name + "|)"
                                   : std::string(o.meaning)}});
  }
  return out;
}

std::size_t flagged_lanes(const observable_columns& values) {
  std::size_t n = 0;
  for (double f : values[observable::flag]) n += f != 0;
  return n;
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
  j["model"] = model_json(r.samples.front());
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
    if (model_of(r.samples.front()).plain()) break;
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
  j["integrator"] = {{"method", integrator_method(r.samples.front())},
                     {"steps_per_rev", spec.integ.steps_per_rev},
                     {"contact_steps", to_string(spec.integ.contact_steps)},
                     {"transient_revolutions", spec.integ.transient},
                     {"sections", spec.integ.sections},
                     {"section_phase", model_of(r.samples.front()).plain() ? "every section_time" : "2 pi"},
                     {"mode", spec.continuation ? "continuation" : "independent"}};
  if (ctx.convergence_max_diff >= 0)
    j["integrator"]["convergence_check"] = {{"compared_with_steps_per_rev", 2 * spec.integ.steps_per_rev},
                                            {"max_section_difference_scaled", ctx.convergence_max_diff},
                                            {"scale", "x, y by delta; vx, vy by delta * omega_n"}};
  j["starts"] = starts_json(spec.start, "");
  j["starts"]["file"] = "starts.npy";
  j["backend"] = backend_json(be, spec.prec);
  const std::size_t flagged = flagged_lanes(r.values);
  if (spec.lyapunov.enabled)
    j["lyapunov"] = {{"method", to_string(spec.lyapunov.method)},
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
        {"tolerance_scaled", spec.period.tol},
        {"max_period", spec.period.max_period},
        {"meaning", "smallest p with |s[i+p] - s[i]| < tol over the recorded sections; 0 = not periodic"}};
  j["outputs"] = {{"poincare", spec.keep_sections ? "poincare.npy" : "not stored"},
                  {"plot", ctx.plot},
                  {"flagged_lanes", flagged},
                  {"observables", observables_json(r.values, r.samples.front())}};
  j["timing"] = {{"wall_seconds", r.wall_seconds},
                 {"lane_steps", r.lane_steps},
                 {"lane_steps_this_process", r.lane_steps_run},
                 {"lane_steps_per_second", r.wall_seconds > 0 ? r.lane_steps_run / r.wall_seconds : 0.0}};
  return j.dump(2) + "\n";
}

std::string map_meta_json(const map_spec& spec, const map_outcome& o, const backend& be,
                          const map_context& ctx) {
  nlohmann::ordered_json j;
  j["rotorsweep_version"] = version();
  j["command"] = "map";
  j["command_line"] = ctx.command_line;
  j["created_utc"] = utc_now();
  j["model"] = model_json(spec.params.base);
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
  j["integrator"] = {{"method", integrator_method(spec.params.base)},
                     {"steps_per_rev", spec.integ.steps_per_rev},
                     {"contact_steps", to_string(spec.integ.contact_steps)},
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
  if (spec.basin()) {
    const auto& m = model_of(spec.params.base);
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < o.result.basins.size(); ++k) {
      const auto& a = o.result.basins[k];
      nlohmann::ordered_json point;
      for (int c = 0; c < m.dim; ++c) point[m.state[c].name] = a.point[c];
      list.push_back({{"id", k + 1},
                      {"period", a.period},
                      {"point", point},
                      {"pixels", a.pixels},
                      {"first_pixel",
                       {{"row", a.first_pixel / spec.x.count}, {"column", a.first_pixel % spec.x.count}}}});
    }
    j["basins"] = {
        {"file", "attractors.npy"},
        {"image", "basins.png"},
        {"tolerance_scaled", spec.attractor_tol},
        {"meaning",
         "attractor id per pixel, matched across the map (0: flagged): periodic pixels by period and "
         "section, others by the centre and spread of their section clouds"},
        {"attractors", list}};
  }
  j["backend"] = backend_json(be, spec.prec);
  j["backend"]["result_identity"] = be.result_identity();
  observable_columns written;
  for (auto v : spec.observables) written.allocate(v, 0);
  j["observables"] = observables_json(written, spec.params.base);
  if (spec.observes(observable::mle))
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
  if (spec.adaptive.enabled)
    j["adaptive"] = {
        {"settle_tol", spec.adaptive.tol},
        {"max_period", spec.adaptive.max_period},
        {"repeats", spec.adaptive.repeats},
        {"lanes_settled_this_process", o.lanes_settled},
        {"meaning",
         "a lane whose last `repeats` section pairs p <= max_period apart agree within settle_tol (relative "
         "to "
         "the orbit's size) stops: mle and spectrum from the Floquet multipliers of its p-revolution "
         "monodromy matrix, observers and the kept sections from that period"}};
  const std::size_t flagged = flagged_lanes(o.result.values);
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

}  // namespace rotorsweep
