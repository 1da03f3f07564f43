// The CPU SIMD backend's body, included once by each instruction-set translation unit:
// kernels/ instantiated on xsimd::batch<T, Arch>, lanes in SoA batches, threads over batches.
#pragma once

#include <xsimd/xsimd.hpp>

#include "lane_sink.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/kernels/models/model_list.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"
#include "simd_table.hpp"

namespace rotorsweep::simd {

/// The twin method with each pixel's base and twin side by side in one batch ([s_i, w_i,
/// s_i+1, w_i+1, ...]): they touch the ring at the same steps, so a batch takes the stages
/// about half as often as with bases and twins in batches of their own (1.2x on the maps).
/// The step is the kernels' rk4_step lane for lane; the twin's renormalisation at a section
/// is the kernels' renormalise_twin, per pixel.
template <class Arch, kernels::contact_law Law, int Blades, class T>
void advance_twin_pairs(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, std::size_t begin,
                        std::size_t end) {
  using P = xsimd::batch<T, Arch>;
  constexpr std::size_t W = P::size, H = W / 2;
  static_assert(W % 2 == 0, "a batch holds whole pixels");
  alignas(64) T b[W], sx[W], sy[W], svx[W], svy[W], sc[W], sok[W], odd[W];
  for (std::size_t j = 0; j < W; ++j) odd[j] = T(j % 2);
  const auto twin_lane = P::load_aligned(odd) != P(T(0));
  const auto out = detail::outputs_of(e, req);
  const T eps = static_cast<T>(req.eps);
  const T* inv_dl = e.coeffs[static_cast<int>(kernels::coeff::inv_dl)].data();
  const T* inv_dv = e.coeffs[static_cast<int>(kernels::coeff::inv_dv)].data();
  for (std::size_t i = begin; i < end; i += H) {
    auto pairs = [&](const T* base, const T* twin) {
      for (std::size_t j = 0; j < H; ++j) {
        b[2 * j] = base[i + j];
        b[2 * j + 1] = twin[i + j];
      }
      return P::load_aligned(b);
    };
    kernels::lane_coeffs<P> p;
    int f = 0;
#define ROTORSWEEP_LOAD_FIELD(name)    \
  {                                    \
    const T* c = e.coeffs[f++].data(); \
    p.name = pairs(c, c);              \
  }
    ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_LOAD_FIELD)
#undef ROTORSWEEP_LOAD_FIELD
    kernels::state4<P> s{pairs(e.x.data(), e.tx.data()), pairs(e.y.data(), e.ty.data()),
                         pairs(e.vx.data(), e.tvx.data()), pairs(e.vy.data(), e.tvy.data())};
    kernels::step_observers<P> ob{pairs(e.max_force_h.data(), e.max_force_h.data()),
                                  pairs(e.max_r2.data(), e.max_r2.data()), P(T(0))};
    double logs[H];
    for (std::size_t j = 0; j < H; ++j) logs[j] = e.log_sum[i + j];
    const auto lin = kernels::make_linear_rk4(p);
    auto store = [&] {
      s.x.store_aligned(sx);
      s.y.store_aligned(sy);
      s.vx.store_aligned(svx);
      s.vy.store_aligned(svy);
    };
    for (int r = 0; r < req.revs; ++r) {
      kernels::base_revolution<Law, Blades>(s, ob, p, lin, t.data.data(), e.blades, t.steps_per_rev);
      // close_revolution for the bases only: a twin is judged by its distance, as in the kernels.
      const auto ok = kernels::lane_ok(s, p);
      kernels::poison_lanes(s, ok | twin_lane);
      store();
      ob.contact.store_aligned(sc);
      xsimd::select(ok, P(T(1)), P(T(0))).store_aligned(sok);
      for (std::size_t j = 0; j < H; ++j) {
        const std::size_t a = 2 * j, w = a + 1;
        const kernels::state4<T> base{sx[a], sy[a], svx[a], svy[a]};
        kernels::state4<T> twin{sx[w], sy[w], svx[w], svy[w]};
        kernels::renormalise_twin(base, twin, logs[j], inv_dl[i + j], inv_dv[i + j], eps);
        sx[w] = twin.x;
        sy[w] = twin.y;
        svx[w] = twin.vx;
        svy[w] = twin.vy;
        out.record(static_cast<long long>(i + j), r, sx[a], sy[a], svx[a], svy[a], sc[a], sok[a] != T(0));
      }
      s = {P::load_aligned(sx), P::load_aligned(sy), P::load_aligned(svx), P::load_aligned(svy)};
    }
    store();
    alignas(64) T mf[W], mr[W];
    ob.max_force_h.store_aligned(mf);
    ob.max_r2.store_aligned(mr);
    for (std::size_t j = 0; j < H; ++j) {
      const std::size_t a = 2 * j, w = a + 1;
      e.x[i + j] = sx[a];
      e.y[i + j] = sy[a];
      e.vx[i + j] = svx[a];
      e.vy[i + j] = svy[a];
      e.tx[i + j] = sx[w];
      e.ty[i + j] = sy[w];
      e.tvx[i + j] = svx[w];
      e.tvy[i + j] = svy[w];
      e.max_force_h[i + j] = mf[a];
      e.max_r2[i + j] = mr[a];
      e.log_sum[i + j] = logs[j];
    }
  }
}

// A lane group's running Lyapunov sums, kept per lane in double: each section's logarithms
// are added lane by lane, as the scalar lanes and the GPU add them.
template <class P>
struct lane_log_sum {
  double* sum;
  lane_log_sum& operator+=(const P& v) {
    alignas(64) typename P::value_type lanes[P::size];
    v.store_aligned(lanes);
    for (std::size_t j = 0; j < P::size; ++j) sum[j] += static_cast<double>(lanes[j]);
    return *this;
  }
};

template <class Arch, kernels::contact_law Law, int Blades, kernels::lyapunov_mode Mode, class T>
void advance_batches(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, std::size_t begin,
                     std::size_t end) {
  // One batch per lane group: two interleaved batches ran slower on Zen 1, whose FP pipes
  // one batch already fills.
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
    kernels::state4<P> s{P::load_unaligned(e.x.data() + i), P::load_unaligned(e.y.data() + i),
                         P::load_unaligned(e.vx.data() + i), P::load_unaligned(e.vy.data() + i)};
    kernels::step_observers<P> ob{P::load_unaligned(e.max_force_h.data() + i),
                                  P::load_unaligned(e.max_r2.data() + i), P(T(0))};
    auto sink = [&](int r, const kernels::state4<P>& st, const kernels::step_observers<P>& o,
                    const auto& ok) {
      st.x.store_unaligned(sx);
      st.y.store_unaligned(sy);
      st.vx.store_unaligned(svx);
      st.vy.store_unaligned(svy);
      o.contact.store_unaligned(sc);
      xsimd::select(ok, P(T(1)), P(T(0))).store_unaligned(sok);
      for (std::size_t j = 0; j < W; ++j)
        out.record(static_cast<long long>(i + j), r, sx[j], sy[j], svx[j], svy[j], sc[j], sok[j] != T(0));
    };
    if constexpr (kernels::tangents_of(Mode) > 0) {
      constexpr int V = kernels::tangents_of(Mode);
      kernels::state4<P> y[V];
      for (int v = 0; v < V; ++v)
        y[v] = {P::load_unaligned(e.tangent[4 * v].data() + i),
                P::load_unaligned(e.tangent[4 * v + 1].data() + i),
                P::load_unaligned(e.tangent[4 * v + 2].data() + i),
                P::load_unaligned(e.tangent[4 * v + 3].data() + i)};
      lane_log_sum<P> lr[V];
      for (int v = 0; v < V; ++v) lr[v].sum = e.log_r[v].data() + i;
      kernels::integrate_variational_revolutions<Law, Blades, V>(s, y, lr, ob, p, t.data.data(), e.blades,
                                                                 t.steps_per_rev, req.revs, sink);
      for (int v = 0; v < V; ++v) {
        y[v].x.store_unaligned(e.tangent[4 * v].data() + i);
        y[v].y.store_unaligned(e.tangent[4 * v + 1].data() + i);
        y[v].vx.store_unaligned(e.tangent[4 * v + 2].data() + i);
        y[v].vy.store_unaligned(e.tangent[4 * v + 3].data() + i);
      }
    } else {
      kernels::integrate_revolutions<Law, Blades>(s, ob, p, t.data.data(), e.blades, t.steps_per_rev,
                                                  req.revs, sink);
    }
    s.x.store_unaligned(e.x.data() + i);
    s.y.store_unaligned(e.y.data() + i);
    s.vx.store_unaligned(e.vx.data() + i);
    s.vy.store_unaligned(e.vy.data() + i);
    ob.max_force_h.store_unaligned(e.max_force_h.data() + i);
    ob.max_r2.store_unaligned(e.max_r2.data() + i);
  }
}

/// A plain model's lanes in batches of W: kernels::integrate_plain_sections on xsimd batches.
template <class Arch, class M, kernels::lyapunov_mode Mode, class T>
void advance_plain_batches(ensemble<T>& e, const advance_request& req, std::size_t begin, std::size_t end) {
  using P = xsimd::batch<T, Arch>;
  constexpr std::size_t W = P::size;
  constexpr int D = M::dim, V = kernels::plain_tangents<M>(Mode);
  constexpr int Q = kernels::plain_first_param + kernels::max_plain_params;
  std::vector<T>* const rows[4] = {&e.x, &e.y, &e.vx, &e.vy};
  std::vector<T>* const twin_rows[4] = {&e.tx, &e.ty, &e.tvx, &e.tvy};
  alignas(64) T sc[W], sok[W], comp[4][W];
  for (auto& c : comp)
    for (auto& v : c) v = T(0);
  const auto out = detail::outputs_of(e, req);
  const P eps(static_cast<T>(req.eps));
  for (std::size_t i = begin; i < end; i += W) {
    P q[Q];
    for (int c = 0; c < Q; ++c) q[c] = P::load_unaligned(e.coeffs[c].data() + i);
    P x[D], w[D], y[V > 0 ? V : 1][D];
    for (int c = 0; c < D; ++c) x[c] = P::load_unaligned(rows[c]->data() + i);
    if constexpr (Mode == kernels::lyapunov_mode::twin)
      for (int c = 0; c < D; ++c) w[c] = P::load_unaligned(twin_rows[c]->data() + i);
    for (int v = 0; v < V; ++v)
      for (int c = 0; c < D; ++c) y[v][c] = P::load_unaligned(e.tangent[4 * v + c].data() + i);
    lane_log_sum<P> logs[V > 0 ? V : 1];
    if constexpr (Mode == kernels::lyapunov_mode::twin) logs[0].sum = e.log_sum.data() + i;
    for (int v = 0; v < V; ++v) logs[v].sum = e.log_r[v].data() + i;
    kernels::plain_observers<P> ob{P::load_unaligned(e.max_force_h.data() + i),
                                   P::load_unaligned(e.max_r2.data() + i), P(T(0))};
    auto sink = [&](int r, const P* s, const kernels::plain_observers<P>& o, const auto& ok) {
      for (int c = 0; c < D; ++c) s[c].store_aligned(comp[c]);
      o.contact.store_aligned(sc);
      xsimd::select(ok, P(T(1)), P(T(0))).store_aligned(sok);
      for (std::size_t j = 0; j < W; ++j)
        out.record(static_cast<long long>(i + j), r, comp[0][j], comp[1][j], comp[2][j], comp[3][j], sc[j],
                   sok[j] != T(0));
    };
    kernels::integrate_plain_sections<M, Mode>(q, e.steps_per_rev, req.revs, x, w, y, logs, ob, eps, sink);
    for (int c = 0; c < D; ++c) x[c].store_unaligned(rows[c]->data() + i);
    if constexpr (Mode == kernels::lyapunov_mode::twin)
      for (int c = 0; c < D; ++c) w[c].store_unaligned(twin_rows[c]->data() + i);
    for (int v = 0; v < V; ++v)
      for (int c = 0; c < D; ++c) y[v][c].store_unaligned(e.tangent[4 * v + c].data() + i);
    ob.max_force.store_unaligned(e.max_force_h.data() + i);
    ob.max_amplitude2.store_unaligned(e.max_r2.data() + i);
  }
}

template <class Arch, class T>
void advance(ensemble<T>& e, const trig_table<T>& t, const advance_request& req, int threads) {
  constexpr std::size_t W = xsimd::batch<T, Arch>::size;
  static_assert(lane_padding % W == 0, "lanes are padded to whole lane groups");
  // Whole batches up to the last real lane; the rest of the padding is never computed.
  detail::parallel_ranges((e.lanes + W - 1) / W * W, W, threads, [&](std::size_t b, std::size_t en) {
    if (e.model != kernels::rotor_model) {
      kernels::dispatch_plain_model(e.model, [&](auto m) {
        kernels::dispatch_lyapunov(req.lyapunov, [&](auto mode) {
          advance_plain_batches<Arch, decltype(m), std::decay_t<decltype(mode)>::value>(e, req, b, en);
        });
      });
      return;
    }
    kernels::dispatch_model(e.law, e.blades, [&](auto law, auto blades) {
      kernels::dispatch_lyapunov(req.lyapunov, [&](auto mode) {
        constexpr auto L = std::decay_t<decltype(law)>::value;
        constexpr int B = std::decay_t<decltype(blades)>::value;
        constexpr auto M = std::decay_t<decltype(mode)>::value;
        if constexpr (M == kernels::lyapunov_mode::twin)
          advance_twin_pairs<Arch, L, B>(e, t, req, b, en);
        else
          advance_batches<Arch, L, B, M>(e, t, req, b, en);
      });
    });
  });
}

template <class Arch>
constexpr kernel_table make_table(const char* name, const char* description) {
  return {name,
          description,
          xsimd::batch<double, Arch>::size,
          xsimd::batch<float, Arch>::size,
          &advance<Arch, double>,
          &advance<Arch, float>};
}

}  // namespace rotorsweep::simd
