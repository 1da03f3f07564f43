// The files of a sweep: the arrays of every observable it computed, the sections, axis and
// starts, the images, and meta.json last.
#include <filesystem>

#include "rotorsweep/meta.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/observables.hpp"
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

// axis, starts and every observable the sweep computed: what every sweep writes.
void write_lane_files(const std::filesystem::path& d, const bifurcation_spec& spec,
                      const bifurcation_result& r) {
  const auto lane_shape = lane_shape_of(r);
  const int dim = model_of(r.samples.front()).dim;
  write_array(d, "axis", r.axis_values, {r.count});
  write_array(d, "starts", state_columns(r.initial_states, dim), with_tail(lane_shape, {dim}));
  for (const auto& o : observable_table())
    if (r.values.has(o.id))
      write_array(d, o.name, r.values[o.id], lane_shape, npy_type_of(o.id, spec.prec == precision::float32));
  if (spec.lyapunov.spectrum())
    write_array(d, "spectrum", state_columns(r.spectrum, dim), with_tail(lane_shape, {dim}),
                spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4);
}

}  // namespace

void write_bifurcation_outputs(const std::string& dir, const bifurcation_spec& spec,
                               const bifurcation_result& r, const backend& be, const run_context& ctx,
                               plot_coord coord) {
  const std::filesystem::path d(dir);
  const auto dt = spec.prec == precision::float64 ? npy_dtype::f8 : npy_dtype::f4;
  const int dim = model_of(r.samples.front()).dim;
  write_array(d, "poincare", state_columns(r.sections_data, dim),
              with_tail(lane_shape_of(r), {r.sections, dim}), dt);
  write_lane_files(d, spec, r);
  const std::string title =
      "bifurcation: " + to_string(coord) + " vs " + spec.axis.name + "  (" +
      (model_of(r.samples.front()).plain() ? model_of(r.samples.front()).name
                                           : to_string(r.samples.front().contact) + " contact") +
      ", N = " + std::to_string(spec.integ.steps_per_rev) + ", " +
      (spec.continuation ? "continuation" : "independent") + ")";
  write_png(d / "bifurcation.png", bifurcation_image(r, spec.axis.name, coord, title));
  if (r.values.has(observable::max_force))
    write_png(d / "max_force.png",
              curve_image(r.axis_values, r.values[observable::max_force], r.starts, spec.axis.name,
                          "max contact force [N]", "maximum contact force vs " + spec.axis.name, false));
  write_file_atomic(d / "meta.json", bifurcation_meta_json(spec, r, be, ctx));
}

void write_lyapunov_outputs(const std::string& dir, const bifurcation_spec& spec, const bifurcation_result& r,
                            const backend& be, const run_context& ctx) {
  const std::filesystem::path d(dir);
  write_lane_files(d, spec, r);
  const std::string title = "largest Lyapunov exponent vs " + spec.axis.name + "  (" +
                            (spec.lyapunov.twin() ? "twin, eps = " + format_number(spec.lyapunov.eps)
                                                  : to_string(spec.lyapunov.method)) +
                            ", " + std::to_string(spec.integ.sections) +
                            " revolutions, N = " + std::to_string(spec.integ.steps_per_rev) + ")";
  write_png(d / "lyapunov.png", curve_image(r.axis_values, r.values[observable::mle], r.starts,
                                            spec.axis.name, "lambda_max [1/s]", title, true));
  write_file_atomic(d / "meta.json", bifurcation_meta_json(spec, r, be, ctx));
}

}  // namespace rotorsweep
