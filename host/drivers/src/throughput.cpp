#include "rotorsweep/throughput.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "pass.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/params.hpp"

namespace rotorsweep {

template <class T>
ensemble<T> plain_ensemble(const model_info& m, std::size_t lanes, int steps_per_rev) {
  ensemble<T> e;
  auto p = default_params(m);
  e.configure(p);
  e.resize(lanes, 1, steps_per_rev);
  const auto b = m.bench.value_or(kernels::plain_bench{0, 0.9 * p.values[0], 1.1 * p.values[0], -1, 0, {}});
  if (b.time >= 0) p.values[b.time] = b.step * steps_per_rev;
  std::array<double, 4> start = m.initial;
  if (m.bench) std::copy(std::begin(b.initial), std::end(b.initial), start.begin());
  for (std::size_t i = 0; i < lanes; ++i) {
    p.values[b.swept] = b.from + (b.to - b.from) * (lanes > 1 ? double(i) / double(lanes - 1) : 0.0);
    e.set_params(i, p);
    e.set_state(i, start);
  }
  e.fill_padding();
  return e;
}

template <class T>
ensemble<T> reference_ensemble(std::size_t lanes, int steps_per_rev, int settle_revs, int model) {
  if (model != kernels::rotor_model) return plain_ensemble<T>(model_of(model), lanes, steps_per_rev);
  const std::size_t base = std::min<std::size_t>(lanes, 1024);
  auto fill = [&](ensemble<T>& e, std::size_t n) {
    e.resize(n, 1, steps_per_rev);
    param_set ps = preset("paper");
    for (std::size_t i = 0; i < n; ++i) {
      set_param(ps, "omega", 0.3 + 0.6 * double(i % base) / double(base));
      e.set_params(i, resolve(ps));
    }
  };
  ensemble<T> seed;
  fill(seed, base);
  seed.fill_padding();
  if (settle_revs > 0) {
    auto be = make_backend({});
    const auto t = trig_table<T>::make(steps_per_rev, 3);
    be->advance(seed, t, {0, settle_revs, settle_revs + 1});
  }
  ensemble<T> e;
  fill(e, lanes);
  for (std::size_t i = 0; i < lanes; ++i) e.set_state(i, seed.state(i % base));
  e.fill_padding();
  return e;
}

template <class T>
double time_revolutions(backend& be, ensemble<T>& e, const trig_table<T>& t, int revs, double* kernel_rate,
                        kernels::lyapunov_mode mode) {
  constexpr double eps = 1e-9;
  detail::seed_lyapunov(e, mode, eps);
  be.advance(e, t, {0, 1, 1 << 30, mode, eps});  // warm-up: allocations, module load, caches
  const auto t0 = std::chrono::steady_clock::now();
  be.advance(e, t, {1, revs, 1 << 30, mode, eps});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double work = double(e.lanes) * t.steps_per_rev * revs;
  if (kernel_rate) *kernel_rate = be.last_kernel_seconds() > 0 ? work / be.last_kernel_seconds() : 0;
  return work / s;
}

template ensemble<double> reference_ensemble<double>(std::size_t, int, int, int);
template ensemble<float> reference_ensemble<float>(std::size_t, int, int, int);
template double time_revolutions<double>(backend&, ensemble<double>&, const trig_table<double>&, int, double*,
                                         kernels::lyapunov_mode);
template double time_revolutions<float>(backend&, ensemble<float>&, const trig_table<float>&, int, double*,
                                        kernels::lyapunov_mode);

std::string bench_case(int model, int N) {
  const auto& m = model_of(model);
  if (!m.bench)
    return m.name + " at its defaults, " + m.params.front().name + " spread by +-10 % across lanes";
  const auto& b = *m.bench;
  std::string start;
  for (int c = 0; c < m.dim; ++c) start += (c ? ", " : "") + format_number(b.initial[c]);
  return m.name + ", " + m.params[b.swept].name + " " + format_number(b.from) + ".." + format_number(b.to) +
         " across lanes, RK4 steps of " + format_number(b.step) + " (" + std::to_string(N) +
         " a section) from (" + start + ")";
}

std::string bench_mode_name(kernels::lyapunov_mode m) {
  switch (m) {
    case kernels::lyapunov_mode::none:
      return "plain";
    case kernels::lyapunov_mode::twin:
      return "twin";
    case kernels::lyapunov_mode::variational:
      return "variational";
    case kernels::lyapunov_mode::tangent:
      return "tangent";
  }
  return "plain";
}

kernels::lyapunov_mode parse_bench_mode(const std::string& name) {
  for (auto m : {kernels::lyapunov_mode::none, kernels::lyapunov_mode::twin,
                 kernels::lyapunov_mode::variational, kernels::lyapunov_mode::tangent})
    if (bench_mode_name(m) == name) return m;
  throw input_error(field("modes") + ": unknown mode '" + name +
                    "' (known: plain, twin, variational, tangent)");
}

std::vector<throughput_row> throughput_table(const std::vector<std::size_t>& lane_counts, int N, int revs,
                                             const std::vector<precision>& precisions, bool verbose,
                                             const std::vector<std::string>& only,
                                             const std::vector<kernels::lyapunov_mode>& modes, int model) {
  auto wanted = [&](const backend_variant& v) {
    if (v.test_only) return false;
    return only.empty() || std::find(only.begin(), only.end(), v.options.name) != only.end();
  };
  std::vector<throughput_row> rows;
  const auto kinds = registered_backends();
  const int all = resolve_threads(0);
  std::vector<int> thread_counts{1};
  if (all > 1) thread_counts.push_back(all);
  for (std::size_t lanes : lane_counts)
    for (precision pr : precisions) {
      // Settled once per lane count and precision; every row starts from a copy.
      const auto ed =
          pr == precision::float64 ? reference_ensemble<double>(lanes, N, 20, model) : ensemble<double>{};
      const auto ef =
          pr == precision::float32 ? reference_ensemble<float>(lanes, N, 20, model) : ensemble<float>{};
      const auto td = trig_table<double>::make(N, 3);
      const auto tf = trig_table<float>::make(N, 3);
      for (auto mode : modes)
        for (int th : thread_counts) {
          double scalar_rate = 0;
          for (const auto& v : backend_variants(th)) {
            const auto kind = std::find_if(kinds.begin(), kinds.end(),
                                           [&](const backend_kind& k) { return k.name == v.options.name; });
            // A GPU backend's rows once per precision and mode, not per CPU thread count.
            if (!wanted(v) || (!kind->cpu_threads && th != thread_counts.front())) continue;
            auto be = make_backend(v.options);
            throughput_row r;
            r.backend = be->name();
            r.instruction_set = be->instruction_set();
            r.precision = to_string(pr);
            r.mode = bench_mode_name(mode);
            r.threads = be->threads();
            r.lanes = lanes;
            if (pr == precision::float64) {
              auto e = ed;
              r.lane_steps_per_s = time_revolutions(*be, e, td, revs, &r.kernel_lane_steps_per_s, mode);
            } else {
              auto e = ef;
              r.lane_steps_per_s = time_revolutions(*be, e, tf, revs, &r.kernel_lane_steps_per_s, mode);
            }
            if (v.label == "scalar") scalar_rate = r.lane_steps_per_s;
            r.speedup_vs_scalar = scalar_rate > 0 ? r.lane_steps_per_s / scalar_rate : 0;
            if (verbose)
              std::fprintf(stderr, "rotorsweep bench: %s/%s %s %s %d threads %zu lanes: %.3g lane-steps/s\n",
                           r.backend.c_str(), r.instruction_set.c_str(), r.precision.c_str(), r.mode.c_str(),
                           r.threads, lanes, r.lane_steps_per_s);
            rows.push_back(r);
            if (kind->comparison_rate && mode == kernels::lyapunov_mode::none &&
                model == kernels::rotor_model) {
              // The straightforward kernel beside it, kernel-only, same lanes and precision.
              throughput_row nb = r;
              nb.instruction_set = "baseline kernel (sincos)";
              nb.threads = 1;
              nb.kernel_lane_steps_per_s = kind->comparison_rate(lanes, N, revs, pr == precision::float32);
              nb.lane_steps_per_s = nb.kernel_lane_steps_per_s;
              nb.speedup_vs_scalar = scalar_rate > 0 ? nb.lane_steps_per_s / scalar_rate : 0;
              rows.push_back(nb);
            }
          }
        }
    }
  return rows;
}

std::string format_table(const std::vector<throughput_row>& rows) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-8s %-24s %-9s %-11s %7s %9s %16s %16s %12s\n", "backend", "isa or gpu",
                "precision", "mode", "threads", "lanes", "lane-steps/s", "kernel only", "vs scalar");
  out += buf;
  for (const auto& r : rows) {
    char ratio[32] = "           -";
    if (r.speedup_vs_scalar > 0) std::snprintf(ratio, sizeof ratio, "%11.2fx", r.speedup_vs_scalar);
    const std::string isa = r.instruction_set.substr(0, 24);
    char kern[32] = "               -";
    if (r.kernel_lane_steps_per_s > 0) std::snprintf(kern, sizeof kern, "%16.3e", r.kernel_lane_steps_per_s);
    std::snprintf(buf, sizeof buf, "%-8s %-24s %-9s %-11s %7d %9zu %16.3e %s %s\n", r.backend.c_str(),
                  isa.c_str(), r.precision.c_str(), r.mode.c_str(), r.threads, r.lanes, r.lane_steps_per_s,
                  kern, ratio);
    out += buf;
  }
  return out;
}

std::string table_json(const std::vector<throughput_row>& rows, int N, int revs, int model) {
  nlohmann::ordered_json j;
  j["rotorsweep_version"] = version();
  if (model == kernels::rotor_model)
    j["case"] = {
        {"preset", "paper"}, {"omega", "0.3..0.9 across lanes"}, {"steps_per_rev", N}, {"revolutions", revs}};
  else
    j["case"] = {{"model", model_of(model).name},
                 {"case", bench_case(model, N)},
                 {"steps_per_section", N},
                 {"sections", revs}};
  j["rows"] = nlohmann::ordered_json::array();
  for (const auto& r : rows)
    j["rows"].push_back({{"backend", r.backend},
                         {"instruction_set", r.instruction_set},
                         {"precision", r.precision},
                         {"mode", r.mode},
                         {"threads", r.threads},
                         {"lanes", r.lanes},
                         {"lane_steps_per_s", r.lane_steps_per_s},
                         {"kernel_lane_steps_per_s", r.kernel_lane_steps_per_s},
                         {"speedup_vs_scalar", r.speedup_vs_scalar}});
  return j.dump(2) + "\n";
}

}  // namespace rotorsweep
