// Lane-steps per second of every backend variant (scalar, each SIMD instruction set), 1 and
// all threads, double and float, on the reference case (N = 4096) with sections and
// observers on; beside them, the same model as a plain Boost.Odeint ensemble. Compare ratios
// within one run: these machines are shared and noisy.
//
// Lane counts 64 .. 65536 by default; set ROTORSWEEP_BENCH_LARGE=1 to add 1M lanes.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdlib>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/builtin_backends.hpp"
#include "rotorsweep/params.hpp"
#include "rotorsweep/throughput.hpp"

namespace rs = rotorsweep;

namespace {

constexpr int steps_per_rev = 4096;

template <class T>
void bm_backend(benchmark::State& state, rs::backend_options opts, rs::kernels::lyapunov_mode mode) {
  const auto lanes = static_cast<std::size_t>(state.range(0));
  auto be = rs::make_backend(opts);
  auto e = rs::reference_ensemble<T>(lanes, steps_per_rev);
  e.seed_twins(1e-9);
  e.seed_tangents();
  const auto table = rs::trig_table<T>::make(steps_per_rev, 3);
  for (auto _ : state) {
    be->advance(e, table, {0, 1, 0, mode, 1e-9});
    benchmark::DoNotOptimize(e.x.data());
  }
  state.counters["lane_steps_per_s"] = benchmark::Counter(
      double(lanes) * steps_per_rev * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(be->name() + "/" + be->instruction_set() + "/" + std::to_string(be->threads()) + "t");
}

// What a C++ user would otherwise write: the paper's equations in physical time, sin/cos per
// blade per stage, odeint's classic runge_kutta4 on one system at a time, OpenMP over systems.
struct odeint_rotor {
  rs::model_params p;
  void operator()(const std::array<double, 4>& s, std::array<double, 4>& ds, double t) const {
    const double w = p.spin();
    double fx = 0, fy = 0;
    for (int j = 0; j < 3; ++j) {
      const double ph = w * t + 2 * M_PI * j / 3;
      const double c = std::cos(ph), sn = std::sin(ph);
      const double rx = s[0] + p.L * c, ry = s[1] + p.y0 + p.L * sn;
      const double rho = std::sqrt(rx * rx + ry * ry);
      if (rho <= p.R) continue;
      const double P = p.k1 * (rho - p.R);
      const double vx = s[2] - p.L * w * sn, vy = s[3] + p.L * w * c;
      const double vt = -ry * vx + rx * vy;
      const double sg = (vt > 0) - (vt < 0);
      fx -= P / rho * (rx - p.mu * sg * ry);
      fy -= P / rho * (p.mu * sg * rx + ry);
    }
    ds = {s[2], s[3], (fx - p.c * s[2] - p.k * s[0]) / p.m, (fy - p.c * s[3] - p.k * s[1]) / p.m};
  }
};

void bm_odeint(benchmark::State& state, int threads) {
  const auto lanes = static_cast<std::size_t>(state.range(0));
  const auto settled = rs::reference_ensemble<double>(lanes, steps_per_rev);
  std::vector<odeint_rotor> sys(lanes);
  std::vector<std::array<double, 4>> x(lanes);
  rs::param_set ps = rs::preset("paper");
  for (std::size_t i = 0; i < lanes; ++i) {
    rs::set_param(ps, "omega", 0.3 + 0.6 * double(i % 1024) / double(std::min<std::size_t>(lanes, 1024)));
    sys[i].p = rs::resolve(ps);
    x[i] = settled.state(i);
  }
  const int nt = threads > 0 ? threads : rs::resolve_threads(0);
  for (auto _ : state) {
#pragma omp parallel for num_threads(nt) schedule(static)
    for (std::size_t i = 0; i < lanes; ++i) {
      boost::numeric::odeint::runge_kutta4<std::array<double, 4>> stepper;
      const double dt = 2 * M_PI / (steps_per_rev * sys[i].p.spin());
      for (int n = 0; n < steps_per_rev; ++n) stepper.do_step(sys[i], x[i], n * dt, dt);
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["lane_steps_per_s"] = benchmark::Counter(
      double(lanes) * steps_per_rev * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel("boost.odeint/rk4/" + std::to_string(nt) + "t");
}

void register_all() {
  const bool large = std::getenv("ROTORSWEEP_BENCH_LARGE") != nullptr;
  auto lanes = [&](benchmark::internal::Benchmark* b) {
    b->Arg(64)->Arg(4096)->Arg(65536);
    if (large) b->Arg(1 << 20);
    b->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(0.3);
  };
  for (int threads : {1, 0}) {
    const std::string t = threads == 1 ? "1t" : "allt";
    for (const auto& v : rs::backend_variants(threads)) {
      if (v.test_only) continue;
      lanes(benchmark::RegisterBenchmark(("double/" + v.label + "/" + t).c_str(), bm_backend<double>,
                                         v.options, rs::kernels::lyapunov_mode::none));
      lanes(benchmark::RegisterBenchmark(("float/" + v.label + "/" + t).c_str(), bm_backend<float>, v.options,
                                         rs::kernels::lyapunov_mode::none));
    }
    // Lyapunov costs beside the plain run of the same lanes (counter: base lane-steps/s).
    for (const auto& v : rs::backend_variants(threads)) {
      if (v.test_only) continue;
      for (auto [name, mode] : {std::pair{"twin", rs::kernels::lyapunov_mode::twin},
                                std::pair{"variational", rs::kernels::lyapunov_mode::variational},
                                std::pair{"tangent", rs::kernels::lyapunov_mode::tangent}}) {
        benchmark::RegisterBenchmark(("double/" + v.label + "/" + t + "/" + name).c_str(), bm_backend<double>,
                                     v.options, mode)
            ->Arg(4096)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond)
            ->MinTime(0.3);
        benchmark::RegisterBenchmark(("float/" + v.label + "/" + t + "/" + name).c_str(), bm_backend<float>,
                                     v.options, mode)
            ->Arg(4096)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond)
            ->MinTime(0.3);
      }
    }
    // The baseline's rate does not depend on the lane count; 4096 lanes keep it short.
    benchmark::RegisterBenchmark(("double/odeint/" + t).c_str(), bm_odeint, threads)
        ->Arg(4096)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond)
        ->MinTime(0.3);
  }
}

}  // namespace

int main(int argc, char** argv) {
  rs::register_builtin_backends();
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
