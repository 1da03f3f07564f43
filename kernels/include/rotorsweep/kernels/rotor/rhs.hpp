// Right-hand side ds/dphi of the bladed rotor, written once for every T.
#pragma once

#include <cmath>
#include <type_traits>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/rotor/contact.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"

namespace rotorsweep::kernels {

/// rho^2 - R^2 of blade j, expanded so that no two nearly equal numbers are subtracted at
/// grazing. With u = y + y0 - delta:
///   D_j = q + 2L w_j,  q = x^2 + u (u + 2 delta),  w_j = x cos + u sin - delta (1 - sin),
/// where q is shared by the blades and 1 - sin comes exact from the table.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T penetration_shared(const T& x, const T& u, const lane_coeffs<T>& p) {
  return x * x + u * (u + p.two_delta);
}

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T blade_reach(const T& x, const T& u, const T& c, const T& s, const T& oms,
                                              const lane_coeffs<T>& p) {
  return x * c + u * s - p.delta * oms;
}

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T penetration_key(const T& q, const T& w, const lane_coeffs<T>& p) {
  return q + p.two_L * w;
}

/// The largest w_j over the blades at one stage (trig: [blade][cos, sin, 1 - sin]). D is
/// monotone in w, so the farthest-reaching blade tells whether any blade touches.
template <int Blades, class T, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE T farthest_reach(const T& x, const T& u, const lane_coeffs<T>& p,
                                                 const S* trig, int blades) {
  const int nb = Blades > 0 ? Blades : blades;
  T wmax = blade_reach(x, u, T(trig[0]), T(trig[1]), T(trig[2]), p);
  for (int j = 1; j < nb; ++j) {
    const S* t = trig + trig_per_blade * j;
    wmax = max(blade_reach(x, u, T(t[0]), T(t[1]), T(t[2]), p), wmax);
  }
  return wmax;
}

/// The position block of the Jacobian of the half-step increment: d(increment of v)/d(x, y).
/// The rest is constant: d(increment of x, y)/dv = hw I, d(increment of v)/dv = -c_h I (the
/// friction sign is piecewise constant), so the trace is -2 c_h everywhere.
template <class T>
struct jac2 {
  T xx, xy, yx, yy;
};

template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE state4<T> plus(const state4<T>& s, const state4<T>& k) {
  return {s.x + k.x, s.y + k.y, s.vx + k.vx, s.vy + k.vy};
}

/// Jacobian-vector product of the half-step increment.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE state4<T> jac_times(const jac2<T>& A, const lane_coeffs<T>& p,
                                                    const state4<T>& y) {
  return {p.hw * y.vx, p.hw * y.vy, A.xx * y.x + A.xy * y.y - p.c_h * y.vx,
          A.yx * y.x + A.yy * y.y - p.c_h * y.vy};
}

/// The farthest-reaching blade of one lane at one stage (D is monotone in w): its reach, cos
/// and sin, the largest reach of the other blades, and its index (ties keep the first blade).
template <class T>
struct farthest_blade {
  T w, c, s, w2;
  int j;
};

/// farthest_blade for one lane (a scalar or a GPU thread), picked by selects so that the
/// blade's trig stays in registers; trig indexed like a stage entry (trig[3 j + 0..2]).
template <int Blades, class T, class Trig>
ROTORSWEEP_HD ROTORSWEEP_INLINE farthest_blade<T> farthest_by_selects(const T& x, const T& u,
                                                                      const lane_coeffs<T>& p,
                                                                      const Trig& trig, int blades) {
  static_assert(std::is_arithmetic_v<T>, "one lane: a SIMD batch takes farthest_reach");
  const int nb = Blades > 0 ? Blades : blades;
  farthest_blade<T> f{T(0), T(trig[0]), T(trig[1]), -INFINITY, 0};
  f.w = blade_reach(x, u, f.c, f.s, T(trig[2]), p);
  for (int j = 1; j < nb; ++j) {
    const int b = trig_per_blade * j;
    const T c(trig[b]), sn(trig[b + 1]);
    const T w = blade_reach(x, u, c, sn, T(trig[b + 2]), p);
    const bool further = w > f.w;  // ties keep the first blade
    f.w2 = further ? f.w : max(w, f.w2);
    f.c = further ? c : f.c;
    f.s = further ? sn : f.s;
    f.j = further ? j : f.j;
    f.w = further ? w : f.w;
  }
  return f;
}

/// The friction coefficient signed by the tangential contact velocity's direction (cross:
/// the rotated radius crossed with the tip velocity).
struct sliding_friction {
  template <class T>
  ROTORSWEEP_HD ROTORSWEEP_INLINE T operator()(const T& cross, const T& mu, int) const {
    return select(cross > T(0), mu, select(cross < T(0), -mu, T(0)));
  }
};

/// Blade contact at penetration key D > 0 (where `in`) of a stage state s (u = y + y0 - delta;
/// cj, sj: the blade's cos and sin): its force into ax, ay and fsum, its Jacobian into A.
/// friction(cross, mu, j) gives blade j's signed friction coefficient (sliding_friction; a
/// split step holds the sign of its sub-step's start instead).
template <contact_law Law, bool Jac, class T, class In, class Friction = sliding_friction>
ROTORSWEEP_HD ROTORSWEEP_INLINE void add_blade_contact(const state4<T>& s, const lane_coeffs<T>& p,
                                                       const T& u, const T& cj, const T& sj, const T& D,
                                                       const In& in, T& ax, T& ay, T& fsum, jac2<T>* A,
                                                       const Friction& friction = {}, int j = 0) {
  using std::sqrt;
  const T rx = s.x + p.L * cj;
  const T ry = u + p.delta + p.L * sj;
  const T rho = sqrt(p.R2 + D);
  // One division gives both 1/(rho + R) and 1/rho (a double division is a dozen
  // instructions on a GPU, and the slowest operation of a SIMD batch).
  const T rR = rho + p.R;
  const T inv = T(1) / (rho * rR);
  const T dlt = D * (rho * inv);
  const T inv_rho = rR * inv;
  const T P = select(in, contact_force_h<Law>(dlt, p), T(0));
  const T g = select(in, P * inv_rho, T(0));
  // Sign of the tangential contact velocity (tip velocity, rotated radius).
  const T tvx = s.vx - p.L_omega * sj;
  const T tvy = s.vy + p.L_omega * cj;
  const T cross = rx * tvy - ry * tvx;
  const T ms = friction(cross, p.mu, j);
  const T mrx = rx - ms * ry, mry = ms * rx + ry;
  ax -= g * mrx;
  ay -= g * mry;
  fsum += P;
  if constexpr (Jac) {
    // G = (P/rho) M r: dG/dr = (M r) grad(P/rho)^T + (P/rho) M, grad(P/rho) = (P' rho - P)/rho^3 r.
    const T dg =
        select(in, (contact_stiffness_h<Law>(dlt, p) * rho - P) * (inv_rho * inv_rho * inv_rho), T(0));
    A->xx -= mrx * dg * rx + g;
    A->xy -= mrx * dg * ry - g * ms;
    A->yx -= mry * dg * rx + g * ms;
    A->yy -= mry * dg * ry + g;
  }
}

/// A stage's accelerations and contact-force sum as rhs builds them up.
template <class T>
struct stage_sums {
  T ax, ay, fsum;
};

/// The contact-free start of stage_sums, and of the Jacobian's position block (with Jac).
template <bool Jac, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE stage_sums<T> free_sums(const state4<T>& s, const lane_coeffs<T>& p,
                                                        jac2<T>* A) {
  // -(c v + k x) with the signs on the coefficients: the same bits (negation is exact), and a
  // GPU folds them into its multiply-adds instead of negating the sums (2 instructions a stage).
  const T mc = -p.c_h, mk = -p.k_h;
  if constexpr (Jac) *A = {mk, T(0), T(0), mk};
  return {mc * s.vx + mk * s.x, mc * s.vy + mk * s.y, T(0)};
}

/// The half-step increment and force sum from a stage's sums.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void finish_rhs(const state4<T>& s, const lane_coeffs<T>& p,
                                                const stage_sums<T>& a, state4<T>& ds, T& force_h) {
  ds.x = p.hw * s.vx;
  ds.y = p.hw * s.vy;
  ds.vx = a.ax;
  ds.vy = a.ay;
  force_h = a.fsum;
}

/// rhs of one lane once its stage's farthest blade f is known, with q (penetration_shared),
/// u and the farthest blade's key Dm: the farthest blade's contact, and the others only where
/// the runner-up touches too (0.15 % of the reference case's stages). A warp whose lanes touch
/// with different blades then runs the contact code once per stage instead of once per blade.
template <contact_law Law, int Blades, bool Jac, class T, class Trig>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rhs_reached(const state4<T>& s, const lane_coeffs<T>& p,
                                                 const Trig& trig, int blades, const T& u, const T& q,
                                                 const farthest_blade<T>& f, const T& Dm, state4<T>& ds,
                                                 T& force_h, jac2<T>* A = nullptr) {
  const int nb = Blades > 0 ? Blades : blades;
  stage_sums<T> a = free_sums<Jac>(s, p, A);
  if (Dm > T(0)) {
    add_blade_contact<Law, Jac>(s, p, u, f.c, f.s, Dm, true, a.ax, a.ay, a.fsum, A);
    if (penetration_key(q, f.w2, p) > T(0)) {
      for (int j = 0; j < nb; ++j) {
        if (j == f.j) continue;
        const int b = trig_per_blade * j;
        const T D = penetration_key(q, blade_reach(s.x, u, T(trig[b]), T(trig[b + 1]), T(trig[b + 2]), p), p);
        if (D > T(0))
          add_blade_contact<Law, Jac>(s, p, u, T(trig[b]), T(trig[b + 1]), D, true, a.ax, a.ay, a.fsum, A);
      }
    }
  }
  finish_rhs(s, p, a, ds, force_h);
}

/// rhs with this stage's trig from anything indexed like its pointer (trig[3 j + 0..2]): a GPU
/// thread passes the values it loaded into registers (stage_entry).
template <contact_law Law, int Blades, bool Jac, class T, class Trig>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rhs_at(const state4<T>& s, const lane_coeffs<T>& p, const Trig& trig,
                                            int blades, state4<T>& ds, T& force_h, jac2<T>* A = nullptr) {
  const T u = s.y + p.e;
  const T q = penetration_shared(s.x, u, p);
  if constexpr (std::is_arithmetic_v<T>) {
    // One lane (the scalar backend, a CUDA thread): the farthest-reaching blade first.
    const farthest_blade<T> f = farthest_by_selects<Blades>(s.x, u, p, trig, blades);
    rhs_reached<Law, Blades, Jac>(s, p, trig, blades, u, q, f, penetration_key(q, f.w, p), ds, force_h, A);
  } else {
    const int nb = Blades > 0 ? Blades : blades;
    stage_sums<T> a = free_sums<Jac>(s, p, A);
    if (any(penetration_key(q, farthest_reach<Blades>(s.x, u, p, trig, blades), p) > T(0))) {
      // One test on the farthest-reaching blade tells whether any blade of any lane touches;
      // the contact work is skipped otherwise.
      for (int j = 0; j < nb; ++j) {
        const T cj(trig[trig_per_blade * j + 0]);
        const T sj(trig[trig_per_blade * j + 1]);
        const T oj(trig[trig_per_blade * j + 2]);
        const T D = penetration_key(q, blade_reach(s.x, u, cj, sj, oj, p), p);
        const auto in = D > T(0);
        if (any(in)) add_blade_contact<Law, Jac>(s, p, u, cj, sj, D, in, a.ax, a.ay, a.fsum, A);
      }
    }
    finish_rhs(s, p, a, ds, force_h);
  }
}

/// Half-step increment (h/2) ds/dphi at state s; trig points at this stage's
/// [blade][cos, sin, 1 - sin]. force_h receives sum_j P_j g / m over the blades in contact.
/// Blades > 0 fixes the blade count at compile time (unrolled); 0 takes `blades`.
/// With Jac, A receives the position block of the Jacobian.
template <contact_law Law, int Blades, class T, class S, bool Jac = false>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rhs(const state4<T>& s, const lane_coeffs<T>& p, const S* trig,
                                         int blades, state4<T>& ds, T& force_h, jac2<T>* A = nullptr) {
  rhs_at<Law, Blades, Jac>(s, p, trig, blades, ds, force_h, A);
}

}  // namespace rotorsweep::kernels
