// Lane-steps per second of every backend on the reference case (N = 4096), sections and
// observers on. Compare ratios within one run: these machines are shared and noisy.
#include <benchmark/benchmark.h>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/params.hpp"

namespace rs = rotorsweep;

namespace {

constexpr int steps_per_rev = 4096;

// Reference case, Omega spread over the paper's range so lanes mix contact and free flight.
template <class T>
rs::ensemble<T> reference_ensemble(std::size_t lanes) {
  rs::ensemble<T> e;
  e.resize(lanes, 1, steps_per_rev);
  rs::param_set ps = rs::preset("paper");
  for (std::size_t i = 0; i < lanes; ++i) {
    rs::set_param(ps, "omega", 0.3 + 0.6 * double(i) / double(lanes));
    e.set_params(i, rs::resolve(ps));
    e.set_state(i, {0, 0, 0, 0});
  }
  e.fill_padding();
  return e;
}

template <class T>
void bm_backend(benchmark::State& state, const std::string& name, int threads) {
  const auto lanes = static_cast<std::size_t>(state.range(0));
  auto be = rs::make_backend({name, threads, ""});
  auto e = reference_ensemble<T>(lanes);
  const auto table = rs::trig_table<T>::make(steps_per_rev, 3);
  // Settle onto the attractor first so contact happens as in a real sweep.
  be->advance(e, table, {0, 20, 1000});
  int rev = 20;
  for (auto _ : state) {
    be->advance(e, table, {rev, 1, 0});
    ++rev;
    benchmark::DoNotOptimize(e.x.data());
  }
  state.counters["lane_steps_per_s"] = benchmark::Counter(
      double(lanes) * steps_per_rev * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(be->name() + "/" + be->instruction_set() + "/" + std::to_string(be->threads()) + "t");
}

void register_all() {
  for (const auto& name : rs::available_backends())
    for (int threads : {1, 0}) {
      const std::string t = threads == 1 ? "1t" : "allt";
      benchmark::RegisterBenchmark(("double/" + name + "/" + t).c_str(), bm_backend<double>, name, threads)
          ->RangeMultiplier(16)->Range(64, 4096)->UseRealTime()->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("float/" + name + "/" + t).c_str(), bm_backend<float>, name, threads)
          ->RangeMultiplier(16)->Range(64, 4096)->UseRealTime()->Unit(benchmark::kMillisecond);
    }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
