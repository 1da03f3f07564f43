// Classic RK4 with the phase as independent variable; storage-agnostic (odeint's split:
// the stepper sees values, the backend owns the layout).
#pragma once

#include <cassert>
#include <cstdint>
#include <type_traits>

#include "rotorsweep/kernels/config.hpp"
#include "rotorsweep/kernels/rhs.hpp"

namespace rotorsweep::kernels {

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE state4<T> plus(const state4<T>& s, const state4<T>& k) {
  return {s.x + k.x, s.y + k.y, s.vx + k.vx, s.vy + k.vy};
}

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

/// A probe's key (probe_key) and what a stage's contact code goes on from.
template <class T>
struct probe_result {
  T key;                // a screen's bound (< 0: clear) or a stage's penetration key (> 0: touches)
  T u, q;               // y + y0 - delta; the screen's q, which is penetration_shared where kx = kv = 0
  farthest_blade<T> f;  // with Track: the farthest-reaching blade of the entry
};

/// The bound of clear_of_ring for one screen entry sc: every stage has |x| <= X = |x0| + dx
/// and u = y + y0 - delta within dy of u0; c, s within the step's spreads of their midpoint
/// values. So
///   D_j = q + 2L w_j <= X^2 + max u (u + 2 delta)
///         + 2L (x0 c_mid + u0 s_mid - delta min(1 - s) + dx + dy + X c_spread + |u| s_spread)
/// plus the rounding allowance of the key (64 eps of the largest magnitude in sight): where
/// the key is negative, no stage of the step touches (rhs finds no blade in contact). With
/// kx = kv = sm = 0 and an entry of zero spreads (a stage phase's, phase_offset) the key is
/// the stage's penetration key of its farthest blade, to the bit (the same operations on the
/// same values): one probe then serves a screen and a stage (warp_turns.hpp). Track: also
/// the farthest blade by selects (one lane only).
template <int Blades, bool Track, class T, class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE probe_result<T> probe_key(const state4<T>& s, const lane_coeffs<T>& p,
                                                          const T& kx, const T& kv, const T& sm, const E& sc,
                                                          int blades) {
  using std::abs;
  const int nb = Blades > 0 ? Blades : blades;
  probe_result<T> r;
  const T ax = abs(s.x);
  const T dx = kx * ax + kv * abs(s.vx);
  const T dy = kx * abs(s.y) + kv * abs(s.vy);
  const T X = ax + dx;
  const T u = s.y + p.e;
  r.u = u;
#if defined(__CUDA_ARCH__) && defined(ROTORSWEEP_CUDA_SCREEN_SQUARE)
  static_assert(!Track,
                "ROTORSWEEP_CUDA_SCREEN_SQUARE does not combine with ROTORSWEEP_CUDA_TURNS: a stage's "
                "probe needs the key's u (u + 2 delta) form");
  // An A/B build's (bench/RESULTS.md): max over |u' - u| <= dy of u' (u' + 2 delta) is
  // (|u + delta| + dy)^2 - delta^2, one square instead of two products and a max (the same
  // bound up to rounding, which sm covers).
  const T v = abs(u + p.delta) + dy;
  const T q = X * X + (v * v - p.delta * p.delta);
#else
  const T uh = u + dy, ul = u - dy;
  const T q = X * X + max(uh * (uh + p.two_delta), ul * (ul + p.two_delta));
#endif
  r.q = q;
  T w;
  if constexpr (Track) {
    r.f = farthest_by_selects<Blades>(s.x, u, p, sc, blades);
    w = r.f.w;
  } else {
    w = s.x * T(sc[0]) + u * T(sc[1]) - p.delta * T(sc[2]);
    for (int j = 1; j < nb; ++j) {
      const int b = screen_per_blade * j;
      w = max(s.x * T(sc[b]) + u * T(sc[b + 1]) - p.delta * T(sc[b + 2]), w);
    }
  }
  const T au = abs(u) + dy;
  w += (dx + dy) + X * T(sc[screen_per_blade * nb]) + au * T(sc[screen_per_blade * nb + 1]);
  const T m = X + au + p.R + p.L;
  r.key = q + p.two_L * w + sm * (m * m);
  return r;
}

/// True where no blade can touch at any stage of the step, from a bound that needs none of
/// the stage states (probe_key's). sc: the step's screen entry.
template <int Blades, class T, class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring_from(const state4<T>& s, const lane_coeffs<T>& p,
                                                        const T& kx, const T& kv, const T& sm, const E& sc,
                                                        int blades) {
  return probe_key<Blades, false>(s, p, kx, kv, sm, sc, blades).key < T(0);
}

#if defined(__CUDA_ARCH__)
/// A screen entry copied into a GPU thread's registers in 16-byte loads (the entries are
/// aligned to them: screen_align), 3 instead of 11 for three float blades; Stride scalars.
template <int Stride, class S>
struct screen_entry {
  static_assert(Stride % screen_align == 0, "screen entries are padded to screen_align");
  S v[Stride];
  __device__ __forceinline__ explicit screen_entry(const S* sc) {
    if constexpr (std::is_same_v<S, float>) {
      const float4* q = reinterpret_cast<const float4*>(sc);
      for (int i = 0; i < Stride / 4; ++i) {
        const float4 a = __ldg(q + i);
        v[4 * i] = a.x, v[4 * i + 1] = a.y, v[4 * i + 2] = a.z, v[4 * i + 3] = a.w;
      }
    } else {
      static_assert(std::is_same_v<S, double>, "a GPU table holds float or double");
      const double2* q = reinterpret_cast<const double2*>(sc);
      for (int i = 0; i < Stride / 2; ++i) {
        const double2 a = __ldg(q + i);
        v[2 * i] = a.x, v[2 * i + 1] = a.y;
      }
    }
  }
  __device__ __forceinline__ const S& operator[](int i) const { return v[i]; }
};

/// A stage's trig ([blade][cos, sin, 1 - sin]) copied into a GPU thread's registers in 8-byte
/// (float) or 16-byte (double) loads: 5 instead of 9 for three blades. Step n's stages start
/// at table + 6 Blades n (t0 and t1: even offsets) and table + 6 Blades n + 3 Blades (th: odd
/// where Blades is), and the table starts 256-byte aligned (cudaMalloc): Odd says which, and
/// an odd entry's first value is read alone.
template <int Blades, bool Odd, class S>
struct stage_entry {
  static constexpr int n = trig_per_blade * Blades;
  S v[n];
  __device__ __forceinline__ explicit stage_entry(const S* t) {
    using pair = std::conditional_t<std::is_same_v<S, float>, float2, double2>;
    constexpr int first = Odd ? 1 : 0;
    assert(reinterpret_cast<std::uintptr_t>(t + first) % sizeof(pair) == 0);
    if constexpr (Odd) v[0] = __ldg(t);
    const pair* q = reinterpret_cast<const pair*>(t + first);
    for (int k = 0; k < (n - first) / 2; ++k) {
      const pair a = __ldg(q + k);
      v[first + 2 * k] = a.x, v[first + 2 * k + 1] = a.y;
    }
    if constexpr ((n - first) % 2 == 1) v[n - 1] = __ldg(t + n - 1);
  }
  __device__ __forceinline__ const S& operator[](int i) const { return v[i]; }
};
#else
template <int Stride, class S>
struct screen_entry;  // GPU code only (clear_of_ring_within)
#endif

/// Stage phase k of a step for rhs_at (0: t0, 1: th, 2: t1, at table + 6 Blades n + 3 Blades k):
/// in a float GPU thread with a fixed blade count its values in registers (stage_entry; odd
/// where 3 Blades k is), elsewhere the table pointer itself. (In double the exponential laws'
/// kernels then spilled more: bench/RESULTS.md.)
template <int Blades, int Phase, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto stage_trig(const S* t) {
#if defined(__CUDA_ARCH__)
  if constexpr (Blades > 0 && std::is_same_v<S, float>)
    return stage_entry<Blades, (trig_per_blade * Blades * Phase) % 2 == 1, S>(t);
  else
    return t;
#else
  return t;
#endif
}

template <int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring_within(const state4<T>& s, const lane_coeffs<T>& p,
                                                          const T& kx, const T& kv, const T& sm,
                                                          const S* entry, int blades) {
  // On a GPU a fixed blade count reads the entry in one go; elsewhere it is read where used.
#if defined(__CUDA_ARCH__)
  constexpr bool at_once = Blades > 0;
#else
  constexpr bool at_once = false;
#endif
  if constexpr (at_once) {
    const screen_entry<static_cast<int>(screen_stride(Blades)), S> sc(entry);
    return clear_of_ring_from<Blades>(s, p, kx, kv, sm, sc, blades);
  } else {
    return clear_of_ring_from<Blades>(s, p, kx, kv, sm, entry, blades);
  }
}

template <int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring(const state4<T>& s, const lane_coeffs<T>& p,
                                                   const linear_rk4<T>& l, const S* sc, int blades) {
  return clear_of_ring_within<Blades>(s, p, l.sx, l.sv, l.sm, sc, blades);
}

/// The same for a whole window of window_steps steps taken as matrix steps from s (sc: the
/// window's screen entry): where it holds, no stage of any of those steps touches.
template <int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto clear_of_ring_for_window(const state4<T>& s, const lane_coeffs<T>& p,
                                                              const linear_rk4<T>& l, const S* sc,
                                                              int blades) {
  return clear_of_ring_within<Blades>(s, p, l.wx, l.wv, l.sm, sc, blades);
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

/// One classic RK4 step of size h in phase. The right-hand side returns half-step
/// increments k = (h/2) f, so the stages are s + k1, s + k2, s + 2 k3 and the update is
/// (k1 + 2 k2 + 2 k3 + k4) / 3. t0, th, t1: trig at phi, phi + h/2, phi + h.
/// force0_h receives the force sum (times g / m) at the step's start state.
template <contact_law Law, int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_COLD void rk4_stages(state4<T>& s, const lane_coeffs<T>& p, const S* t0, const S* th,
                                              const S* t1, int blades, T& force0_h) {
  const T third(1.0 / 3.0);
  state4<T> k1, k2, k3, k4;
  T f;
  rhs_at<Law, Blades, false>(s, p, stage_trig<Blades, 0>(t0), blades, k1, force0_h);
  const auto h = stage_trig<Blades, 1>(th);
  rhs_at<Law, Blades, false>(plus(s, k1), p, h, blades, k2, f);
  rhs_at<Law, Blades, false>(plus(s, k2), p, h, blades, k3, f);
  rhs_at<Law, Blades, false>(plus(s, plus(k3, k3)), p, stage_trig<Blades, 2>(t1), blades, k4, f);
  s.x += third * (k1.x + k4.x + T(2) * (k2.x + k3.x));
  s.y += third * (k1.y + k4.y + T(2) * (k2.y + k3.y));
  s.vx += third * (k1.vx + k4.vx + T(2) * (k2.vx + k3.vx));
  s.vy += third * (k1.vy + k4.vy + T(2) * (k2.vy + k3.vy));
}

/// The same step, taken as the contact-free matrix step by every lane that clear_of_ring
/// clears: about a third of the work of the stages, and the same RK4 step up to rounding.
/// Each lane's choice is its own (a SIMD batch with one lane not cleared takes both and
/// selects), so a lane's bits never depend on its neighbours.
template <contact_law Law, int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step(state4<T>& s, const lane_coeffs<T>& p, const linear_rk4<T>& l,
                                              const S* t0, const S* th, const S* t1, const S* sc, int blades,
                                              T& force0_h) {
  rk4_step<Law, Blades>(s, p, l, t0, th, t1, sc, blades, force0_h, T(0) != T(0));
}

/// The same where `cleared` lanes are already known clear (by their window's screen).
template <contact_law Law, int Blades, class T, class S, class Mask>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step(state4<T>& s, const lane_coeffs<T>& p, const linear_rk4<T>& l,
                                              const S* t0, const S* th, const S* t1, const S* sc, int blades,
                                              T& force0_h, const Mask& cleared) {
  const auto clear = cleared | clear_of_ring<Blades>(s, p, l, sc, blades);
  if (all(clear)) {
    linear_update(s, l);
    force0_h = T(0);  // the start state is a stage: it touches nowhere
    return;
  }
  if constexpr (std::is_arithmetic_v<T>) {
    // One lane (the scalar backend, a CUDA thread): one path, nothing kept alive across it.
    rk4_stages<Law, Blades>(s, p, t0, th, t1, blades, force0_h);
  } else {
    state4<T> free = s;
    linear_update(free, l);
    // A cleared lane has no force at its start state here either (rhs finds no contact).
    rk4_stages<Law, Blades>(s, p, t0, th, t1, blades, force0_h);
    s = {select(clear, free.x, s.x), select(clear, free.y, s.y), select(clear, free.vx, s.vx),
         select(clear, free.vy, s.vy)};
  }
}

/// Jacobian-vector product of the half-step increment.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE state4<T> jac_times(const jac2<T>& A, const lane_coeffs<T>& p,
                                                    const state4<T>& y) {
  return {p.hw * y.vx, p.hw * y.vy, A.xx * y.x + A.xy * y.y - p.c_h * y.vx,
          A.yx * y.x + A.yy * y.y - p.c_h * y.vy};
}

/// One RK4 step of the state and of `V` tangent vectors: the exact linearisation of the RK4
/// map, the Jacobian taken at each stage state.
template <contact_law Law, int Blades, int V, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_COLD void rk4_tangent_stages(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const S* t0, const S* th, const S* t1, int blades,
                                                      T& force0_h) {
  const T third(1.0 / 3.0);
  state4<T> k1, k2, k3, k4;
  jac2<T> A1, A2, A3, A4;
  T f;
  rhs_at<Law, Blades, true>(s, p, stage_trig<Blades, 0>(t0), blades, k1, force0_h, &A1);
  const state4<T> s2 = plus(s, k1);
  const auto h = stage_trig<Blades, 1>(th);
  rhs_at<Law, Blades, true>(s2, p, h, blades, k2, f, &A2);
  const state4<T> s3 = plus(s, k2);
  rhs_at<Law, Blades, true>(s3, p, h, blades, k3, f, &A3);
  const state4<T> s4 = plus(s, plus(k3, k3));
  rhs_at<Law, Blades, true>(s4, p, stage_trig<Blades, 2>(t1), blades, k4, f, &A4);
  for (int v = 0; v < V; ++v) {
    const state4<T> l1 = jac_times(A1, p, y[v]);
    const state4<T> l2 = jac_times(A2, p, plus(y[v], l1));
    const state4<T> l3 = jac_times(A3, p, plus(y[v], l2));
    const state4<T> l4 = jac_times(A4, p, plus(y[v], plus(l3, l3)));
    y[v].x += third * (l1.x + l4.x + T(2) * (l2.x + l3.x));
    y[v].y += third * (l1.y + l4.y + T(2) * (l2.y + l3.y));
    y[v].vx += third * (l1.vx + l4.vx + T(2) * (l2.vx + l3.vx));
    y[v].vy += third * (l1.vy + l4.vy + T(2) * (l2.vy + l3.vy));
  }
  s.x += third * (k1.x + k4.x + T(2) * (k2.x + k3.x));
  s.y += third * (k1.y + k4.y + T(2) * (k2.y + k3.y));
  s.vx += third * (k1.vx + k4.vx + T(2) * (k2.vx + k3.vx));
  s.vy += third * (k1.vy + k4.vy + T(2) * (k2.vy + k3.vy));
}

/// The same with the contact-free step where clear_of_ring clears the lane: there the
/// Jacobian is the constant K at every stage, so the tangents' step is the state's matrix
/// step too. Each lane's choice is its own, as in rk4_step.
template <contact_law Law, int Blades, int V, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step_tangent(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const linear_rk4<T>& l, const S* t0, const S* th,
                                                      const S* t1, const S* sc, int blades, T& force0_h) {
  rk4_step_tangent<Law, Blades, V>(s, y, p, l, t0, th, t1, sc, blades, force0_h, T(0) != T(0));
}

/// The same where `cleared` lanes are already known clear (by their window's screen).
template <contact_law Law, int Blades, int V, class T, class S, class Mask>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step_tangent(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const linear_rk4<T>& l, const S* t0, const S* th,
                                                      const S* t1, const S* sc, int blades, T& force0_h,
                                                      const Mask& cleared) {
  const auto clear = cleared | clear_of_ring<Blades>(s, p, l, sc, blades);
  if (all(clear)) {
    linear_update(s, l);
    for (int v = 0; v < V; ++v) linear_update(y[v], l);
    force0_h = T(0);
    return;
  }
  if constexpr (std::is_arithmetic_v<T>) {
    rk4_tangent_stages<Law, Blades, V>(s, y, p, t0, th, t1, blades, force0_h);
  } else {
    state4<T> free[V + 1];
    free[0] = s;
    for (int v = 0; v < V; ++v) free[v + 1] = y[v];
    for (auto& f : free) linear_update(f, l);
    rk4_tangent_stages<Law, Blades, V>(s, y, p, t0, th, t1, blades, force0_h);
    auto pick = [&](state4<T>& a, const state4<T>& b) {
      a = {select(clear, b.x, a.x), select(clear, b.y, a.y), select(clear, b.vx, a.vx),
           select(clear, b.vy, a.vy)};
    };
    pick(s, free[0]);
    for (int v = 0; v < V; ++v) pick(y[v], free[v + 1]);
  }
}

}  // namespace rotorsweep::kernels
