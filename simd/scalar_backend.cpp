// The scalar reference backend: one lane at a time, T = double or float, threads over lanes.
#include <memory>
#include <string>
#include <vector>

#include "lane_sink.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/cpu_backends.hpp"
#include "rotorsweep/kernels/models/model_list.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"

namespace rotorsweep {

namespace {

template <kernels::contact_law Law, int Blades, kernels::lyapunov_mode Mode, class T>
void advance_lanes(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, std::size_t begin,
                   std::size_t end) {
  const auto lanes = detail::lanes_of(e);
  const auto out = detail::outputs_of(e, req);
  for (std::size_t i = begin; i < end; ++i)
    kernels::advance_lane<Law, Blades, Mode>(lanes, static_cast<long long>(i), t.data.data(), e.blades,
                                             t.steps_per_rev, req.revs, out, static_cast<T>(req.eps));
}

template <class M, kernels::lyapunov_mode Mode, class T>
void advance_plain_lanes(ensemble<T>& e, const advance_request& req, std::size_t begin, std::size_t end) {
  const auto lanes = detail::lanes_of(e);
  const auto out = detail::outputs_of(e, req);
  for (std::size_t i = begin; i < end; ++i)
    kernels::advance_plain_lane<M, Mode>(lanes, static_cast<long long>(i), e.steps_per_rev, req.revs, out,
                                         static_cast<T>(req.eps));
}

template <class T>
void advance_any(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, int threads) {
  // Padding lanes are for whole SIMD batches; one lane at a time needs none of them.
  detail::parallel_ranges(e.lanes, 1, threads, [&](std::size_t b, std::size_t en) {
    if (e.model != kernels::rotor_model) {
      kernels::dispatch_plain_model(e.model, [&](auto m) {
        kernels::dispatch_lyapunov(req.lyapunov, [&](auto mode) {
          advance_plain_lanes<decltype(m), decltype(mode)::value>(e, req, b, en);
        });
      });
      return;
    }
    kernels::dispatch_model(e.law, e.blades, [&](auto law, auto blades) {
      kernels::dispatch_lyapunov(req.lyapunov, [&](auto mode) {
        advance_lanes<decltype(law)::value, decltype(blades)::value, decltype(mode)::value>(e, t, req, b, en);
      });
    });
  });
}

class scalar_backend final : public backend {
 public:
  explicit scalar_backend(int threads) : threads_(resolve_threads(threads)) {}
  std::string name() const override { return "scalar"; }
  std::string instruction_set() const override { return "none"; }
  int threads() const override { return threads_; }
  std::size_t preferred_lanes() const override { return 256 * static_cast<std::size_t>(threads_); }
  void advance(ensemble<double>& e, const trig_table<double>& t, const advance_request& req) override {
    advance_any(e, t, req, threads_);
  }
  void advance(ensemble<float>& e, const trig_table<float>& t, const advance_request& req) override {
    advance_any(e, t, req, threads_);
  }

 private:
  int threads_;
};

}  // namespace

void register_scalar_backend() {
  register_backend({.name = "scalar",
                    .rank = 10,
                    .usable = [] { return true; },
                    .make = [](const backend_options& o) -> std::unique_ptr<backend> {
                      return std::make_unique<scalar_backend>(o.threads);
                    },
                    .variants =
                        [](int threads) {
                          return std::vector<backend_variant>{{"scalar", backend_named("scalar", threads)}};
                        },
                    .describe = [] { return std::vector<std::string>{}; }});
}

}  // namespace rotorsweep
