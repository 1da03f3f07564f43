// The CPU SIMD backend's body, included once by each instruction-set translation unit:
// kernels/ instantiated on xsimd::batch<T, Arch>, lanes in SoA batches, threads over batches.
#pragma once

#include <xsimd/xsimd.hpp>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/kernels/integrate.hpp"
#include "rotorsweep/lane_sink.hpp"
#include "simd_table.hpp"

namespace rotorsweep::simd {

template <class Arch, kernels::contact_law Law, int Blades, kernels::lyapunov_mode Mode, class T>
void advance_batches(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, std::size_t begin,
                     std::size_t end) {
  // One batch per lane group: interleaving two batches measured 8% slower on Zen 1 (the FP
  // pipes are already full), see bench/RESULTS.md.
  using P = xsimd::batch<T, Arch>;
  constexpr std::size_t W = P::size;
  alignas(64) T sx[W], sy[W], svx[W], svy[W], sc[W], sok[W];
  const auto out = detail::outputs_of(e, req);
  for (std::size_t i = begin; i < end; i += W) {
    kernels::lane_coeffs<P> p;
    int f = 0;
#define ROTORSWEEP_LOAD_FIELD(name) p.name = P::load_unaligned(e.coeffs[f++].data() + i);
    ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_LOAD_FIELD)
#undef ROTORSWEEP_LOAD_FIELD
    kernels::state4<P> s{P::load_unaligned(e.x.data() + i), P::load_unaligned(e.y.data() + i), P::load_unaligned(e.vx.data() + i),
                         P::load_unaligned(e.vy.data() + i)};
    kernels::step_observers<P> ob{P::load_unaligned(e.max_force_h.data() + i), P::load_unaligned(e.max_r2.data() + i), P(T(0))};
    auto sink = [&](int r, const kernels::state4<P>& st, const kernels::step_observers<P>& o, const auto& ok) {
          st.x.store_unaligned(sx);
          st.y.store_unaligned(sy);
          st.vx.store_unaligned(svx);
          st.vy.store_unaligned(svy);
          o.contact.store_unaligned(sc);
          xsimd::select(ok, P(T(1)), P(T(0))).store_unaligned(sok);
          for (std::size_t j = 0; j < W; ++j)
            out.record(static_cast<long long>(i + j), r, sx[j], sy[j], svx[j], svy[j], sc[j], sok[j] != T(0));
        };
    if constexpr (Mode == kernels::lyapunov_mode::twin) {
      kernels::state4<P> w{P::load_unaligned(e.tx.data() + i), P::load_unaligned(e.ty.data() + i),
                           P::load_unaligned(e.tvx.data() + i), P::load_unaligned(e.tvy.data() + i)};
      P logs(T(0));
      kernels::integrate_twin_revolutions<Law, Blades>(s, w, logs, ob, p, t.data.data(), e.blades, t.steps_per_rev,
                                                       req.revs, P(static_cast<T>(req.eps)), sink);
      w.x.store_unaligned(e.tx.data() + i);
      w.y.store_unaligned(e.ty.data() + i);
      w.vx.store_unaligned(e.tvx.data() + i);
      w.vy.store_unaligned(e.tvy.data() + i);
      logs.store_aligned(sc);
      for (std::size_t j = 0; j < W; ++j) e.log_sum[i + j] += static_cast<double>(sc[j]);
    } else if constexpr (kernels::tangents_of(Mode) > 0) {
      constexpr int V = kernels::tangents_of(Mode);
      kernels::state4<P> y[V];
      for (int v = 0; v < V; ++v)
        y[v] = {P::load_unaligned(e.tangent[4 * v].data() + i), P::load_unaligned(e.tangent[4 * v + 1].data() + i),
                P::load_unaligned(e.tangent[4 * v + 2].data() + i), P::load_unaligned(e.tangent[4 * v + 3].data() + i)};
      P lr[V];
      for (int v = 0; v < V; ++v) lr[v] = P(T(0));
      kernels::integrate_variational_revolutions<Law, Blades, V>(s, y, lr, ob, p, t.data.data(), e.blades,
                                                                 t.steps_per_rev, req.revs, sink);
      for (int v = 0; v < V; ++v) {
        y[v].x.store_unaligned(e.tangent[4 * v].data() + i);
        y[v].y.store_unaligned(e.tangent[4 * v + 1].data() + i);
        y[v].vx.store_unaligned(e.tangent[4 * v + 2].data() + i);
        y[v].vy.store_unaligned(e.tangent[4 * v + 3].data() + i);
        lr[v].store_aligned(sc);
        for (std::size_t j = 0; j < W; ++j) e.log_r[v][i + j] += static_cast<double>(sc[j]);
      }
    } else {
      kernels::integrate_revolutions<Law, Blades>(s, ob, p, t.data.data(), e.blades, t.steps_per_rev, req.revs, sink);
    }
    s.x.store_unaligned(e.x.data() + i);
    s.y.store_unaligned(e.y.data() + i);
    s.vx.store_unaligned(e.vx.data() + i);
    s.vy.store_unaligned(e.vy.data() + i);
    ob.max_force_h.store_unaligned(e.max_force_h.data() + i);
    ob.max_r2.store_unaligned(e.max_r2.data() + i);
  }
}

template <class Arch, class T>
void advance(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, int threads) {
  constexpr std::size_t W = xsimd::batch<T, Arch>::size;
  static_assert(lane_padding % W == 0, "lanes are padded to whole lane groups");
  // Whole batches up to the last real lane; the rest of the padding is never computed.
  detail::parallel_ranges((e.lanes + W - 1) / W * W, W, threads, [&](std::size_t b, std::size_t en) {
    kernels::dispatch_model(e.law, e.blades, [&](auto law, auto blades) {
      kernels::dispatch_lyapunov(req.lyapunov, [&](auto mode) {
        advance_batches<Arch, decltype(law)::value, decltype(blades)::value, decltype(mode)::value>(e, t, req, b, en);
      });
    });
  });
}

template <class Arch>
constexpr kernel_table make_table(const char* name, const char* description) {
  return {name, description, xsimd::batch<double, Arch>::size, xsimd::batch<float, Arch>::size,
          &advance<Arch, double>, &advance<Arch, float>};
}

}  // namespace rotorsweep::simd
