// Classic RK4 with the phase as independent variable; storage-agnostic (odeint's split:
// the stepper sees values, the backend owns the layout).
#pragma once

#include "rotorsweep/kernels/config.hpp"
#include "rotorsweep/kernels/rhs.hpp"

namespace rotorsweep::kernels {

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE state4<T> plus(const state4<T>& s, const state4<T>& k) {
  return {s.x + k.x, s.y + k.y, s.vx + k.vx, s.vy + k.vy};
}

/// One classic RK4 step of size h in phase. The right-hand side returns half-step
/// increments k = (h/2) f, so the stages are s + k1, s + k2, s + 2 k3 and the update is
/// (k1 + 2 k2 + 2 k3 + k4) / 3. t0, th, t1: trig at phi, phi + h/2, phi + h.
/// force0_h receives the force sum (times g / m) at the step's start state.
template <contact_law Law, int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step(state4<T>& s, const lane_coeffs<T>& p, const S* t0,
                                              const S* th, const S* t1, int blades, T& force0_h) {
  const T third(1.0 / 3.0);
  state4<T> k1, k2, k3, k4;
  T f;
  rhs<Law, Blades>(s, p, t0, blades, k1, force0_h);
  rhs<Law, Blades>(plus(s, k1), p, th, blades, k2, f);
  rhs<Law, Blades>(plus(s, k2), p, th, blades, k3, f);
  rhs<Law, Blades>(plus(s, plus(k3, k3)), p, t1, blades, k4, f);
  s.x += third * (k1.x + k4.x + T(2) * (k2.x + k3.x));
  s.y += third * (k1.y + k4.y + T(2) * (k2.y + k3.y));
  s.vx += third * (k1.vx + k4.vx + T(2) * (k2.vx + k3.vx));
  s.vy += third * (k1.vy + k4.vy + T(2) * (k2.vy + k3.vy));
}

/// Jacobian-vector product of the half-step increment.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE state4<T> jac_times(const jac2<T>& A, const lane_coeffs<T>& p, const state4<T>& y) {
  return {p.hw * y.vx, p.hw * y.vy, A.xx * y.x + A.xy * y.y - p.c_h * y.vx, A.yx * y.x + A.yy * y.y - p.c_h * y.vy};
}

/// One RK4 step of the state and of `V` tangent vectors: the exact linearisation of the RK4
/// map, the Jacobian taken at each stage state.
template <contact_law Law, int Blades, int V, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_step_tangent(state4<T>& s, state4<T>* y, const lane_coeffs<T>& p,
                                                      const S* t0, const S* th, const S* t1, int blades,
                                                      T& force0_h) {
  const T third(1.0 / 3.0);
  state4<T> k1, k2, k3, k4;
  jac2<T> A1, A2, A3, A4;
  T f;
  rhs<Law, Blades, T, S, true>(s, p, t0, blades, k1, force0_h, &A1);
  const state4<T> s2 = plus(s, k1);
  rhs<Law, Blades, T, S, true>(s2, p, th, blades, k2, f, &A2);
  const state4<T> s3 = plus(s, k2);
  rhs<Law, Blades, T, S, true>(s3, p, th, blades, k3, f, &A3);
  const state4<T> s4 = plus(s, plus(k3, k3));
  rhs<Law, Blades, T, S, true>(s4, p, t1, blades, k4, f, &A4);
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

}  // namespace rotorsweep::kernels
