// The contact-free RK4 step as one matrix, and the screen that tells a lane it may take it:
// a bound on every blade's reach over a step's (or a window's) stages from its start state.
#pragma once

#include <cstdint>
#include <type_traits>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/core/schedule.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"

namespace rotorsweep::kernels {

/// The RK4 step of the contact-free part, which is linear with constant coefficients: per
/// coordinate pair (x, v), with the half-step increment K = [[0, hw], [-k_h, -c_h]], the
/// stage states are (I + K) s, (I + K + K^2) s, (I + 2K + 2K^2 + 2K^3) s and the step is
/// s + D s, D = 2K + 2K^2 + 4/3 K^3 + 2/3 K^4. Only the offset D is stored (never I + D), so
/// its rounding does not bias every step of a float lane alike.
template <class T>
struct linear_rk4 {
  T dxx, dxv, dvx, dvv;  // D
  // For clear_of_ring: every stage position lies within sx |x| + sv |v| of the start one
  // (per coordinate, rounding included); sm eps-scales the rounding allowance of the key.
  T sx, sv, sm;
  // The same over a window of window_steps matrix steps from its first step's start.
  T wx, wv;
};

template <class T>
struct scalar_of {
  using type = typename T::value_type;  // an xsimd batch
};
template <>
struct scalar_of<double> {
  using type = double;
};
template <>
struct scalar_of<float> {
  using type = float;
};

template <class T>
struct mat2 {
  T a, b, c, d;  // [[a, b], [c, d]]
};

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE mat2<T> product(const mat2<T>& l, const mat2<T>& r) {
  return {l.a * r.a + l.b * r.c, l.a * r.b + l.b * r.d, l.c * r.a + l.d * r.c, l.c * r.b + l.d * r.d};
}

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE linear_rk4<T> make_linear_rk4(const lane_coeffs<T>& p) {
  const T zero(0), two(2), c3(4.0 / 3.0), c4(2.0 / 3.0);
  const mat2<T> K{zero, p.hw, zero - p.k_h, zero - p.c_h};
  const mat2<T> K2 = product(K, K), K3 = product(K2, K), K4 = product(K3, K);
  linear_rk4<T> l;
  l.dxx = two * K2.a + c3 * K3.a + c4 * K4.a;
  l.dxv = two * (K.b + K2.b) + c3 * K3.b + c4 * K4.b;
  l.dvx = two * (K.c + K2.c) + c3 * K3.c + c4 * K4.c;
  l.dvv = two * (K.d + K2.d) + c3 * K3.d + c4 * K4.d;
  // Stage position offsets: x2 = x + hw v, x3 = x + K2.a x + (K.b + K2.b) v,
  // x4 = x + 2 (K2.a + K3.a) x + 2 (K.b + K2.b + K3.b) v (K.a = 0).
  using std::abs;
  using E = typename scalar_of<T>::type;
  const T eps(E(sizeof(E) == 4 ? 0x1p-23 : 0x1p-52));
  const T x3x = K2.a, x3v = K.b + K2.b;
  const T x4x = two * (K2.a + K3.a), x4v = two * (K.b + K2.b + K3.b);
  l.sx = max(abs(x3x), abs(x4x)) + T(4) * eps;
  l.sv = max(max(abs(p.hw), abs(x3v)), abs(x4v)) * (T(1) + T(4) * eps);
  l.sm = T(64) * eps;
  // Step k of a window starts at (x_k, v_k) = M^k (x_0, v_0), M = I + D, and its stages lie
  // within sx |x_k| + sv |v_k| of it: so within wx |x_0| + wv |v_0| of x_0, with the k
  // steps' rounding (4 eps per step, relative) on top.
  const T one(1), Mxx = one + l.dxx, Mvv = one + l.dvv;
  T a = one, b = zero, c = zero, d = one;  // M^k = [[a, b], [c, d]]
  T wx = zero, wv = zero;
  for (int k = 0; k < window_steps; ++k) {
    wx = max(wx, abs(a - one) + l.sx * abs(a) + l.sv * abs(c));
    wv = max(wv, abs(b) + l.sx * abs(b) + l.sv * abs(d));
    const T na = Mxx * a + l.dxv * c, nb = Mxx * b + l.dxv * d;
    const T nc = l.dvx * a + Mvv * c, nd = l.dvx * b + Mvv * d;
    a = na, b = nb, c = nc, d = nd;
  }
  const T kw = T(4 * window_steps) * eps;
  l.wx = wx + kw * (one + wx);
  l.wv = wv * (one + T(2) * kw);
  return l;
}

/// The bound of clear_of_ring for one screen entry sc: every stage has |x| <= X = |x0| + dx
/// and u = y + y0 - delta within dy of u0; c, s within the step's spreads of their midpoint
/// values. So
///   D_j = q + 2L w_j <= X^2 + max u (u + 2 delta)
///         + 2L (x0 c_mid + u0 s_mid - delta min(1 - s) + dx + dy + X c_spread + |u| s_spread)
/// plus the rounding allowance of the key (64 eps of the largest magnitude in sight): where
/// the key is negative, no stage of the step touches (rhs finds no blade in contact).
template <int Blades, class T, class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE T screen_key(const state4<T>& s, const lane_coeffs<T>& p, const T& kx,
                                             const T& kv, const T& sm, const E& sc, int blades) {
  using std::abs;
  const int nb = Blades > 0 ? Blades : blades;
  const T ax = abs(s.x);
  const T dx = kx * ax + kv * abs(s.vx);
  const T dy = kx * abs(s.y) + kv * abs(s.vy);
  const T X = ax + dx;
  const T u = s.y + p.e;
  const T uh = u + dy, ul = u - dy;
  const T q = X * X + max(uh * (uh + p.two_delta), ul * (ul + p.two_delta));
  T w = s.x * T(sc[0]) + u * T(sc[1]) - p.delta * T(sc[2]);
  for (int j = 1; j < nb; ++j) {
    const int b = screen_per_blade * j;
    w = max(s.x * T(sc[b]) + u * T(sc[b + 1]) - p.delta * T(sc[b + 2]), w);
  }
  const T au = abs(u) + dy;
  w += (dx + dy) + X * T(sc[screen_per_blade * nb]) + au * T(sc[screen_per_blade * nb + 1]);
  const T m = X + au + p.R + p.L;
  return q + p.two_L * w + sm * (m * m);
}

/// True where no blade can touch at any stage of the step, from a bound that needs none of
/// the stage states (screen_key's). entry: the step's screen entry, read through Reads.
template <int Blades, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring_within(const state4<T>& s, const lane_coeffs<T>& p,
                                                          const T& kx, const T& kv, const T& sm,
                                                          const S* entry, int blades) {
  const auto sc = Reads::template screen<Blades>(entry);
  return screen_key<Blades>(s, p, kx, kv, sm, sc, blades) < T(0);
}

template <int Blades, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring(const state4<T>& s, const lane_coeffs<T>& p,
                                                   const linear_rk4<T>& l, const S* sc, int blades) {
  return clear_of_ring_within<Blades, Reads>(s, p, l.sx, l.sv, l.sm, sc, blades);
}

/// The same for a whole window of window_steps steps taken as matrix steps from s (sc: the
/// window's screen entry): where it holds, no stage of any of those steps touches.
template <int Blades, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring_for_window(const state4<T>& s, const lane_coeffs<T>& p,
                                                              const linear_rk4<T>& l, const S* sc,
                                                              int blades) {
  return clear_of_ring_within<Blades, Reads>(s, p, l.wx, l.wv, l.sm, sc, blades);
}

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void linear_update(state4<T>& s, const linear_rk4<T>& l) {
#if defined(__CUDA_ARCH__)
  if constexpr (std::is_same_v<T, float>) {
    // x + D x as two multiply-adds a coordinate, 8 instructions a step instead of 12, one
    // rounding at the state's scale instead of one at the offset's; float GPU threads only
    // (double, past its target, keeps its bits).
    const T x = s.x, vx = s.vx, y = s.y, vy = s.vy;
    s.x = fmaf(l.dxx, x, fmaf(l.dxv, vx, x));
    s.vx = fmaf(l.dvx, x, fmaf(l.dvv, vx, vx));
    s.y = fmaf(l.dxx, y, fmaf(l.dxv, vy, y));
    s.vy = fmaf(l.dvx, y, fmaf(l.dvv, vy, vy));
    return;
  }
#endif
  const T dx = mul_add(l.dxx, s.x, l.dxv * s.vx), dvx = mul_add(l.dvx, s.x, l.dvv * s.vx);
  const T dy = mul_add(l.dxx, s.y, l.dxv * s.vy), dvy = mul_add(l.dvx, s.y, l.dvv * s.vy);
  s.x += dx;
  s.vx += dvx;
  s.y += dy;
  s.vy += dvy;
}

}  // namespace rotorsweep::kernels
