// Classic RK4 with the phase as independent variable; storage-agnostic (odeint's split:
// the stepper sees values, the backend owns the layout).
#pragma once

#include <type_traits>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/core/schedule.hpp"
#include "rotorsweep/kernels/rotor/rhs.hpp"
#include "rotorsweep/kernels/rotor/screen.hpp"
#include "rotorsweep/kernels/rotor/split_step.hpp"

namespace rotorsweep::kernels {

/// The lanes whose step from s0 (table entry t0) to s1 (t1) crossed: a stage in contact and
/// another not (f: the force sums at the four stages), or, where a stage touched, a blade's
/// contact or friction sign different at the two ends.
template <int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto crossed_step(const state4<T>& s0, const state4<T>& s1,
                                                  const lane_coeffs<T>& p, const S* t0, const S* t1,
                                                  int blades, const T (&f)[4]) {
  const T zero(0);
  const auto touched = (f[0] > zero) | (f[1] > zero) | (f[2] > zero) | (f[3] > zero);
  auto crossed = touched ^ ((f[0] > zero) & (f[1] > zero) & (f[2] > zero) & (f[3] > zero));
  if (!any(touched)) return crossed;
  const int nb = Blades > 0 ? Blades : blades;
  // The blades share each end's u and q (penetration_shared).
  const T u0 = s0.y + p.e, u1 = s1.y + p.e;
  const T q0 = penetration_shared(s0.x, u0, p), q1 = penetration_shared(s1.x, u1, p);
  auto ends = [&](const state4<T>& s, const T& u, const T& q, const S* t, int j, T& D, T& cross) {
    const T c(t[trig_per_blade * j]), sn(t[trig_per_blade * j + 1]), oms(t[trig_per_blade * j + 2]);
    D = penetration_key(q, blade_reach(s.x, u, c, sn, oms, p), p);
    cross = (s.x + p.L * c) * (s.vy + p.L_omega * c) - (u + p.delta + p.L * sn) * (s.vx - p.L_omega * sn);
  };
  for (int j = 0; j < nb; ++j) {
    T D0, D1, c0, c1;
    ends(s0, u0, q0, t0, j, D0, c0);
    ends(s1, u1, q1, t1, j, D1, c1);
    const auto in0 = D0 > zero, in1 = D1 > zero;
    const auto turned = ((c0 > zero) ^ (c1 > zero)) | ((c0 < zero) ^ (c1 < zero));
    crossed = crossed | (in0 ^ in1) | (in0 & in1 & turned);
  }
  // A lane none of whose stages touched counts as not crossed, whatever its neighbours did
  // (its step's end may lie a rounding past the ring, but alone it would not have looked).
  return crossed & touched;
}

/// Whether steps read through Reads may be split (a GPU has kernels of each kind; the CPU
/// decides by p.split_h alone).
template <class Reads, class = void>
struct splits_steps : std::true_type {};
template <class Reads>
struct splits_steps<Reads, std::void_t<decltype(Reads::split_steps)>>
    : std::bool_constant<Reads::split_steps> {};

/// Where p.split_h is set: the lanes whose step crossed are redone from (s0, y0) by
/// split_step, one lane at a time (a SIMD batch hands its crossing lanes to the scalar code,
/// so a lane's bits do not depend on its neighbours).
template <contact_law Law, int Blades, int V, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void split_crossings(const state4<T>& s0, state4<T>& s, const state4<T>& k1,
                                                     const state4<T>* y0, state4<T>* y,
                                                     const lane_coeffs<T>& p, const S* t0, const S* t1,
                                                     int blades, const T (&f)[4]) {
  if (!any(p.split_h > T(0))) return;
  const auto crossed = crossed_step<Blades>(s0, s, p, t0, t1, blades, f);
  if (!any(crossed)) return;
  const int nb = Blades > 0 ? Blades : blades;
  if constexpr (std::is_arithmetic_v<T>) {
    const fixed_step<T> fx{s, k1};
    s = s0;
    for (int v = 0; v < V; ++v) y[v] = y0[v];
    split_step<Law, V>(s, y, p, t0, nb, fx);
  } else {
    split_lanes<Law, V>(crossed, s0, s, k1, y0, y, p, t0, nb);
  }
}

/// One classic RK4 step of size h in phase. The right-hand side returns half-step
/// increments k = (h/2) f, so the stages are s + k1, s + k2, s + 2 k3 and the update is
/// (k1 + 2 k2 + 2 k3 + k4) / 3. t0, th, t1: trig at phi, phi + h/2, phi + h.
/// force0_h receives the force sum (times g / m) at the step's start state.
template <contact_law Law, int Blades, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_COLD void rk4_stages(state4<T>& s, const lane_coeffs<T>& p, const S* t0, const S* th,
                                              const S* t1, int blades, T& force0_h) {
  const T third(1.0 / 3.0);
  state4<T> k1, k2, k3, k4;
  T f[4];
  rhs_at<Law, Blades, false>(s, p, Reads::template stage<Blades, 0>(t0), blades, k1, force0_h);
  f[0] = force0_h;
  const auto h = Reads::template stage<Blades, 1>(th);
  rhs_at<Law, Blades, false>(plus(s, k1), p, h, blades, k2, f[1]);
  rhs_at<Law, Blades, false>(plus(s, k2), p, h, blades, k3, f[2]);
  rhs_at<Law, Blades, false>(plus(s, plus(k3, k3)), p, Reads::template stage<Blades, 2>(t1), blades, k4,
                             f[3]);
  const state4<T> s0 = s;
  s.x += third * (k1.x + k4.x + T(2) * (k2.x + k3.x));
  s.y += third * (k1.y + k4.y + T(2) * (k2.y + k3.y));
  s.vx += third * (k1.vx + k4.vx + T(2) * (k2.vx + k3.vx));
  s.vy += third * (k1.vy + k4.vy + T(2) * (k2.vy + k3.vy));
  if constexpr (splits_steps<Reads>::value)
    split_crossings<Law, Blades, 0>(s0, s, k1, static_cast<const state4<T>*>(nullptr),
                                    static_cast<state4<T>*>(nullptr), p, t0, t1, blades, f);
}

/// The same step, taken as the contact-free matrix step by every lane that clear_of_ring
/// clears: about a third of the work of the stages, and the same RK4 step up to rounding.
/// Each lane's choice is its own (a SIMD batch with one lane not cleared takes both and
/// selects), so a lane's bits never depend on its neighbours.
template <contact_law Law, int Blades, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step(state4<T>& s, const lane_coeffs<T>& p, const linear_rk4<T>& l,
                                              const S* t0, const S* th, const S* t1, const S* sc, int blades,
                                              T& force0_h) {
  rk4_step<Law, Blades, Reads>(s, p, l, t0, th, t1, sc, blades, force0_h, T(0) != T(0));
}

/// The same where `cleared` lanes are already known clear (by their window's screen).
template <contact_law Law, int Blades, class Reads = direct_reads, class T, class S, class Mask>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step(state4<T>& s, const lane_coeffs<T>& p, const linear_rk4<T>& l,
                                              const S* t0, const S* th, const S* t1, const S* sc, int blades,
                                              T& force0_h, const Mask& cleared) {
  const auto clear = cleared | clear_of_ring<Blades, Reads>(s, p, l, sc, blades);
  if (all(clear)) {
    linear_update(s, l);
    force0_h = T(0);  // the start state is a stage: it touches nowhere
    return;
  }
  if constexpr (std::is_arithmetic_v<T>) {
    // One lane (the scalar backend, a CUDA thread): one path, nothing kept alive across it.
    rk4_stages<Law, Blades, Reads>(s, p, t0, th, t1, blades, force0_h);
  } else {
    state4<T> free = s;
    linear_update(free, l);
    // A cleared lane has no force at its start state here either (rhs finds no contact).
    rk4_stages<Law, Blades, Reads>(s, p, t0, th, t1, blades, force0_h);
    s = {select(clear, free.x, s.x), select(clear, free.y, s.y), select(clear, free.vx, s.vx),
         select(clear, free.vy, s.vy)};
  }
}

/// One RK4 step of the state and of `V` tangent vectors: the exact linearisation of the RK4
/// map, the Jacobian taken at each stage state.
template <contact_law Law, int Blades, int V, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_COLD void rk4_tangent_stages(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const S* t0, const S* th, const S* t1, int blades,
                                                      T& force0_h) {
  const T third(1.0 / 3.0);
  state4<T> k1, k2, k3, k4;
  jac2<T> A1, A2, A3, A4;
  T f[4];
  rhs_at<Law, Blades, true>(s, p, Reads::template stage<Blades, 0>(t0), blades, k1, force0_h, &A1);
  f[0] = force0_h;
  const state4<T> s2 = plus(s, k1);
  const auto h = Reads::template stage<Blades, 1>(th);
  rhs_at<Law, Blades, true>(s2, p, h, blades, k2, f[1], &A2);
  const state4<T> s3 = plus(s, k2);
  rhs_at<Law, Blades, true>(s3, p, h, blades, k3, f[2], &A3);
  const state4<T> s4 = plus(s, plus(k3, k3));
  rhs_at<Law, Blades, true>(s4, p, Reads::template stage<Blades, 2>(t1), blades, k4, f[3], &A4);
  const state4<T> s0 = s;
  state4<T> y0[V];
  for (int v = 0; v < V; ++v) y0[v] = y[v];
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
  if constexpr (splits_steps<Reads>::value)
    split_crossings<Law, Blades, V>(s0, s, k1, y0, y, p, t0, t1, blades, f);
}

/// The same with the contact-free step where clear_of_ring clears the lane: there the
/// Jacobian is the constant K at every stage, so the tangents' step is the state's matrix
/// step too. Each lane's choice is its own, as in rk4_step.
template <contact_law Law, int Blades, int V, class Reads = direct_reads, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step_tangent(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const linear_rk4<T>& l, const S* t0, const S* th,
                                                      const S* t1, const S* sc, int blades, T& force0_h) {
  rk4_step_tangent<Law, Blades, V, Reads>(s, y, p, l, t0, th, t1, sc, blades, force0_h, T(0) != T(0));
}

/// The same where `cleared` lanes are already known clear (by their window's screen).
template <contact_law Law, int Blades, int V, class Reads = direct_reads, class T, class S, class Mask>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step_tangent(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const linear_rk4<T>& l, const S* t0, const S* th,
                                                      const S* t1, const S* sc, int blades, T& force0_h,
                                                      const Mask& cleared) {
  const auto clear = cleared | clear_of_ring<Blades, Reads>(s, p, l, sc, blades);
  if (all(clear)) {
    linear_update(s, l);
    for (int v = 0; v < V; ++v) linear_update(y[v], l);
    force0_h = T(0);
    return;
  }
  if constexpr (std::is_arithmetic_v<T>) {
    rk4_tangent_stages<Law, Blades, V, Reads>(s, y, p, t0, th, t1, blades, force0_h);
  } else {
    state4<T> free[V + 1];
    free[0] = s;
    for (int v = 0; v < V; ++v) free[v + 1] = y[v];
    for (auto& f : free) linear_update(f, l);
    rk4_tangent_stages<Law, Blades, V, Reads>(s, y, p, t0, th, t1, blades, force0_h);
    auto pick = [&](state4<T>& a, const state4<T>& b) {
      a = {select(clear, b.x, a.x), select(clear, b.y, a.y), select(clear, b.vx, a.vx),
           select(clear, b.vy, a.vy)};
    };
    pick(s, free[0]);
    for (int v = 0; v < V; ++v) pick(y[v], free[v + 1]);
  }
}

}  // namespace rotorsweep::kernels
