// Contact steps split at their crossings (--contact-steps split): the force has a kink where a
// blade enters or leaves the ring and a jump where its friction changes sign, and a fixed RK4
// step across either loses its order. A step that crosses is redone as sub-steps between the
// crossings, each with the contact set of its start held (a smooth force). The crossings are
// located on a cubic through a piece's ends, a jump's refined on the real sub-step, far below
// the step's own error. The step still ends on the common phase grid.
#pragma once

#include <cmath>
#include <cstdint>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/rotor/rhs.hpp"
#include "rotorsweep/kernels/rotor/screen.hpp"

namespace rotorsweep::kernels {

/// Which blades touch and which way their friction acts, held over a sub-step.
struct contact_set {
  std::uint64_t in = 0;   // blade j touches (D_j > 0)
  std::uint64_t pos = 0;  // its tangential cross product is > 0
  std::uint64_t neg = 0;  // < 0
};

ROTORSWEEP_HD ROTORSWEEP_INLINE std::uint64_t blade_bit(int j) { return std::uint64_t(1) << j; }

/// A phase theta past the step's start: cos, sin and 1 - cos (without cancellation).
template <class E>
struct phase_turn {
  E c, s, omc;
};

template <class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE phase_turn<E> turn_of(E theta) {
  using std::cos;
  using std::sin;
  if (theta > E(0.25) || theta < E(-0.25)) {
    const E h = sin(theta / E(2));
    return {cos(theta), sin(theta), E(2) * h * h};
  }
  // A sub-step's turn is at most one step (2 pi / N): Taylor series, exact to rounding for
  // |theta| <= 1/4 and far cheaper than the library's sin and cos.
  const E t2 = theta * theta;
  const E sn =
      theta *
      (E(1) + t2 * (E(-1.0 / 6) +
                    t2 * (E(1.0 / 120) +
                          t2 * (E(-1.0 / 5040) + t2 * (E(1.0 / 362880) + t2 * (E(-1.0 / 39916800) +
                                                                               t2 * E(1.0 / 6227020800)))))));
  const E omc =
      t2 *
      (E(0.5) +
       t2 * (E(-1.0 / 24) +
             t2 * (E(1.0 / 720) +
                   t2 * (E(-1.0 / 40320) +
                         t2 * (E(1.0 / 3628800) + t2 * (E(-1.0 / 479001600) + t2 * E(1.0 / 87178291200)))))));
  return {E(1) - omc, sn, omc};
}

/// Blade j's cos, sin and 1 - sin at the step's start phase plus the turn r, from the table's
/// entry t0 of the step's start.
template <class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void turned_blade(const S* t0, int j, const phase_turn<E>& r, E& c, E& sn,
                                                  E& oms) {
  const E c0(t0[trig_per_blade * j]), s0(t0[trig_per_blade * j + 1]), o0(t0[trig_per_blade * j + 2]);
  c = c0 * r.c - s0 * r.s;
  sn = s0 * r.c + c0 * r.s;
  oms = o0 + s0 * r.omc - c0 * r.s;  // 1 - sin(a + theta)
}

/// Blade j's two event functions at a state: its penetration key D (contact where > 0) and
/// the cross product whose sign is its friction's; with their gradients (state, then phase).
template <class E>
struct blade_events {
  E D, cross;
  E rx, ry, tvx, tvy, c, sn;
};

template <class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE blade_events<E> events_of(const state4<E>& s, const lane_coeffs<E>& p,
                                                          const E& c, const E& sn, const E& oms) {
  const E u = s.y + p.e;
  blade_events<E> b;
  b.D = penetration_key(penetration_shared(s.x, u, p), blade_reach(s.x, u, c, sn, oms, p), p);
  b.rx = s.x + p.L * c;
  b.ry = u + p.delta + p.L * sn;
  b.tvx = s.vx - p.L_omega * sn;
  b.tvy = s.vy + p.L_omega * c;
  b.cross = b.rx * b.tvy - b.ry * b.tvx;
  b.c = c;
  b.sn = sn;
  return b;
}

template <class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE blade_events<E> events_at(const state4<E>& s, const lane_coeffs<E>& p,
                                                          const S* t0, int j, const phase_turn<E>& r) {
  E c, sn, oms;
  turned_blade(t0, j, r, c, sn, oms);
  return events_of(s, p, c, sn, oms);
}

/// The friction sign bits of blade j from its cross product.
ROTORSWEEP_HD ROTORSWEEP_INLINE void set_friction(contact_set& cs, int j, bool positive, bool negative) {
  const std::uint64_t b = blade_bit(j);
  cs.pos = positive ? cs.pos | b : cs.pos & ~b;
  cs.neg = negative ? cs.neg | b : cs.neg & ~b;
}

template <class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE contact_set contact_set_at(const state4<E>& s, const lane_coeffs<E>& p,
                                                           const S* t0, int nb, const phase_turn<E>& r) {
  contact_set cs;
  for (int j = 0; j < nb; ++j) {
    const blade_events<E> b = events_at(s, p, t0, j, r);
    if (b.D > E(0)) {
      cs.in |= blade_bit(j);
      set_friction(cs, j, b.cross > E(0), b.cross < E(0));
    }
  }
  return cs;
}

/// The friction of a held contact set: each blade's sign as at the sub-step's start.
struct held_friction {
  const contact_set* cs;
  template <class T>
  ROTORSWEEP_HD ROTORSWEEP_INLINE T operator()(const T&, const T& mu, int j) const {
    const std::uint64_t b = blade_bit(j);
    return (cs->pos & b) ? mu : (cs->neg & b) ? -mu : T(0);
  }
};

/// rhs with the contact set held: the blades in cs.in push with the law continued past D = 0
/// (a smooth force), the others not at all.
template <contact_law Law, bool Jac, class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void held_rhs(const state4<E>& s, const lane_coeffs<E>& p, const S* t0,
                                              int nb, const phase_turn<E>& r, const contact_set& cs,
                                              state4<E>& ds, jac2<E>* A = nullptr) {
  const E u = s.y + p.e;
  const E q = penetration_shared(s.x, u, p);
  stage_sums<E> a = free_sums<Jac>(s, p, A);
  const held_friction fr{&cs};
  for (int j = 0; j < nb; ++j) {
    if (!(cs.in & blade_bit(j))) continue;
    E c, sn, oms;
    turned_blade(t0, j, r, c, sn, oms);
    const E D = penetration_key(q, blade_reach(s.x, u, c, sn, oms, p), p);
    add_blade_contact<Law, Jac>(s, p, u, c, sn, D, true, a.ax, a.ay, a.fsum, A, fr, j);
  }
  E f;
  finish_rhs(s, p, a, ds, f);
}

/// s += (k1 + 2 k2 + 2 k3 + k4) / 3: RK4's update from half-step increments, as rk4_stages
/// writes it.
template <class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE void rk4_update(state4<E>& s, const state4<E>& k1, const state4<E>& k2,
                                                const state4<E>& k3, const state4<E>& k4) {
  const E third(1.0 / 3.0);
  s.x += third * (k1.x + k4.x + E(2) * (k2.x + k3.x));
  s.y += third * (k1.y + k4.y + E(2) * (k2.y + k3.y));
  s.vx += third * (k1.vx + k4.vx + E(2) * (k2.vx + k3.vx));
  s.vy += third * (k1.vy + k4.vy + E(2) * (k2.vy + k3.vy));
}

/// RK4 from fraction a to b of the step (of p.split_h in phase) with cs held, the V tangents
/// alongside (the exact linearisation of this sub-step).
template <contact_law Law, int V, class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void held_substep(state4<E>& s, state4<E>* y, const lane_coeffs<E>& p,
                                                  const S* t0, int nb, E a, E b, const contact_set& cs) {
  const E h = p.split_h, f = b - a;
  const phase_turn<E> r0 = turn_of(a * h), rm = turn_of((a + b) / E(2) * h), r1 = turn_of(b * h);
  auto stage = [&](const state4<E>& at, const phase_turn<E>& r, jac2<E>& A) {
    state4<E> k;
    held_rhs<Law, (V > 0)>(at, p, t0, nb, r, cs, k, &A);
    return state4<E>{f * k.x, f * k.y, f * k.vx, f * k.vy};
  };
  jac2<E> A1, A2, A3, A4;
  const state4<E> k1 = stage(s, r0, A1);
  const state4<E> k2 = stage(plus(s, k1), rm, A2);
  const state4<E> k3 = stage(plus(s, k2), rm, A3);
  const state4<E> k4 = stage(plus(s, plus(k3, k3)), r1, A4);
  for (int v = 0; v < V; ++v) {
    auto lin = [&](const jac2<E>& A, const state4<E>& z) {
      const state4<E> l = jac_times(A, p, z);
      return state4<E>{f * l.x, f * l.y, f * l.vx, f * l.vy};
    };
    const state4<E> l1 = lin(A1, y[v]);
    const state4<E> l2 = lin(A2, plus(y[v], l1));
    const state4<E> l3 = lin(A3, plus(y[v], l2));
    const state4<E> l4 = lin(A4, plus(y[v], plus(l3, l3)));
    rk4_update(y[v], l1, l2, l3, l4);
  }
  rk4_update(s, k1, k2, k3, k4);
}

/// One event function: blade j's contact (kind 0, g = D) or friction (kind 1, g = cross).
struct step_event {
  int j = -1, kind = 0;
};

/// Whether g of blade j has left the side that cs holds.
template <class E>
ROTORSWEEP_HD ROTORSWEEP_INLINE bool left_side(const blade_events<E>& b, const contact_set& cs, int j,
                                               int kind) {
  const std::uint64_t bit = blade_bit(j);
  if (kind == 0) return (b.D > E(0)) != bool(cs.in & bit);
  if (cs.pos & bit) return !(b.cross > E(0));
  if (cs.neg & bit) return !(b.cross < E(0));
  return false;
}

/// A held sub-step from fraction a to 1 of the step as a cubic (Hermite) in u in [0, 1], from
/// its end states and their rates: the crossings are bracketed and located on it without
/// further sub-steps.
template <class E>
struct held_cubic {
  state4<E> s0, s1, d0, d1;  // the states at u = 0, 1 and their derivatives in u
  E a;
  ROTORSWEEP_HD ROTORSWEEP_INLINE state4<E> at(E u) const {
    const E u2 = u * u, u3 = u2 * u;
    const E h00 = E(2) * u3 - E(3) * u2 + E(1), h10 = u3 - E(2) * u2 + u, h01 = E(3) * u2 - E(2) * u3,
            h11 = u3 - u2;
    auto mix = [&](E q0, E r0, E q1, E r1) { return h00 * q0 + h10 * r0 + h01 * q1 + h11 * r1; };
    return {mix(s0.x, d0.x, s1.x, d1.x), mix(s0.y, d0.y, s1.y, d1.y), mix(s0.vx, d0.vx, s1.vx, d1.vx),
            mix(s0.vy, d0.vy, s1.vy, d1.vy)};
  }
  ROTORSWEEP_HD ROTORSWEEP_INLINE E fraction(E u) const { return a + u * (E(1) - a); }
};

/// Event ev's function at state z and step fraction t, signed so that cs's side is positive,
/// and whether it has left that side.
template <class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE E held_value(const state4<E>& z, const lane_coeffs<E>& p, const S* t0, E t,
                                             const contact_set& cs, step_event ev, bool& left) {
  const blade_events<E> g = events_at(z, p, t0, ev.j, turn_of(t * p.split_h));
  left = left_side(g, cs, ev.j, ev.kind);
  const std::uint64_t bit = blade_bit(ev.j);
  const bool held_positive = ev.kind == 0 ? bool(cs.in & bit) : bool(cs.pos & bit);
  const E v = ev.kind == 0 ? g.D : g.cross;
  return held_positive ? v : -v;
}

/// Where on the cubic, within [lo held, hi left] in u, event ev leaves cs's side: Illinois,
/// until two estimates agree to tol. At lo the function may sit a rounding on the wrong side
/// (an event just flipped there), which counts as held.
template <class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE E locate_on_cubic(const held_cubic<E>& q, const lane_coeffs<E>& p,
                                                  const S* t0, E lo, E hi, const contact_set& cs,
                                                  step_event ev, E tol) {
  bool left;
  E glo = held_value(q.at(lo), p, t0, q.fraction(lo), cs, ev, left);
  E ghi = held_value(q.at(hi), p, t0, q.fraction(hi), cs, ev, left);
  glo = glo < E(0) ? -glo : glo;
  ghi = ghi > E(0) ? E(0) : ghi;
  int side = 0;
  E m = (lo + hi) / E(2), last = E(-1);
  for (int it = 0; it < 60 && hi - lo > tol; ++it) {
    m = (glo != ghi) ? lo + glo * (hi - lo) / (glo - ghi) : (lo + hi) / E(2);
    if (!(m > lo && m < hi)) m = (lo + hi) / E(2);
    if (m - last < tol && last - m < tol) break;
    last = m;
    const E gm = held_value(q.at(m), p, t0, q.fraction(m), cs, ev, left);
    if (left) {
      hi = m, ghi = gm > E(0) ? E(0) : gm;
      if (side == 1) glo /= E(2);
      side = 1;
    } else {
      lo = m, glo = gm < E(0) ? E(0) : gm;
      if (side == -1) ghi /= E(2);
      side = -1;
    }
  }
  return m;
}

/// The crossing at fraction t (located on the cubic) corrected by one Newton step on the
/// real held sub-step from s at a, m its state there: the location then lies far below the
/// step's own error.
template <contact_law Law, class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE E refine_crossing(const held_cubic<E>& q, const state4<E>& s, state4<E>& m,
                                                  const lane_coeffs<E>& p, const S* t0, int nb, E u,
                                                  const contact_set& cs, step_event ev) {
  const E a = q.a, t = q.fraction(u);
  m = s;
  held_substep<Law, 0>(m, static_cast<state4<E>*>(nullptr), p, t0, nb, a, t, cs);
  bool left;
  const E g = held_value(m, p, t0, t, cs, ev, left);
  const E du = E(sizeof(E) == 4 ? 1e-2 : 1e-4);
  const E ul = u > du ? u - du : E(0), ur = u + du < E(1) ? u + du : E(1);
  const E slope = (held_value(q.at(ur), p, t0, q.fraction(ur), cs, ev, left) -
                   held_value(q.at(ul), p, t0, q.fraction(ul), cs, ev, left)) /
                  (ur - ul);
  if (!(slope < E(0))) return t;  // a graze: the cubic's root stands
  const E u2 = u - g / slope;
  if (!(u2 > E(0) && u2 < E(1)) || u2 == u) return t;
  const E t2 = q.fraction(u2);
  m = s;
  held_substep<Law, 0>(m, static_cast<state4<E>*>(nullptr), p, t0, nb, a, t2, cs);
  return t2;
}

/// Tangents across a crossing where the force jumps (friction, or a law with P(0+) != 0):
/// y += (f+ - f-) (grad g . y) / (grad g . f- + dg/dphase), the saltation matrix; it is the
/// identity where the force is continuous.
template <contact_law Law, int V, class E, class S>
ROTORSWEEP_HD ROTORSWEEP_INLINE void cross_tangents(const state4<E>& s, state4<E>* y, const lane_coeffs<E>& p,
                                                    const S* t0, int nb, E at, const contact_set& before,
                                                    const contact_set& after, step_event ev) {
  const phase_turn<E> r = turn_of(at * p.split_h);
  state4<E> fm, fp;
  held_rhs<Law, false>(s, p, t0, nb, r, before, fm);
  held_rhs<Law, false>(s, p, t0, nb, r, after, fp);
  const blade_events<E> b = events_at(s, p, t0, ev.j, r);
  // Gradients in the state and in the blade angle; rhs gives (h/2) ds/dphase.
  E gx, gy, gvx, gvy, ga;
  if (ev.kind == 0) {
    gx = E(2) * b.rx, gy = E(2) * b.ry, gvx = E(0), gvy = E(0);
    ga = E(2) * p.L * (b.ry * b.c - b.rx * b.sn);
  } else {
    gx = b.tvy, gy = -b.tvx, gvx = -b.ry, gvy = b.rx;
    ga = p.L_omega * (b.c * b.ry - b.sn * b.rx) - p.L * (b.sn * b.tvy + b.c * b.tvx);
  }
  const E den = gx * fm.x + gy * fm.y + gvx * fm.vx + gvy * fm.vy + ga * (p.split_h / E(2));
  if (!(den != E(0))) return;
  const state4<E> d{fp.x - fm.x, fp.y - fm.y, fp.vx - fm.vx, fp.vy - fm.vy};
  for (int v = 0; v < V; ++v) {
    const E w = (gx * y[v].x + gy * y[v].y + gvx * y[v].vx + gvy * y[v].vy) / den;
    y[v] = {y[v].x + w * d.x, y[v].y + w * d.y, y[v].vx + w * d.vx, y[v].vy + w * d.vy};
  }
}

/// What the fixed RK4 step found: its end and its first stage's increment.
template <class E>
struct fixed_step {
  state4<E> end, k1;
};

/// One step of one lane (a scalar, a GPU thread) from s at the step's start (table entry t0)
/// split at its crossings, the V tangents alongside. At most max_pieces sub-steps: a lane
/// that crosses more often in one step takes the rest held. Isa: the caller's lane group
/// type, so that each instruction-set translation unit keeps its own copy of this
/// out-of-line function (one shared symbol would run one unit's code, FMA or not, for all).
template <contact_law Law, int V, class E, class S, class Isa = E>
ROTORSWEEP_HD ROTORSWEEP_RARE void split_step(state4<E>& s, state4<E>* y, const lane_coeffs<E>& p,
                                              const S* t0, int nb, const fixed_step<E>& fx) {
  // A force continuous at D = 0 has a kink there, which a crossing located to O(h^3) already
  // leaves far below the step's error: the fixed step predicts it (a quadratic through its
  // start, first stage and end).
  constexpr bool kink = Law != contact_law::exp;
  constexpr int max_pieces = 8;
  contact_set cs = contact_set_at(s, p, t0, nb, turn_of(E(0)));
  E a(0);
  bool predicted = kink;
  for (int piece = 1;; ++piece) {
    held_cubic<E> q;
    q.a = a, q.s0 = s, q.s1 = s;
    bool have_rates = piece == 1 && predicted;
    if (have_rates) {
      q.s1 = fx.end;
      q.d0 = {E(2) * fx.k1.x, E(2) * fx.k1.y, E(2) * fx.k1.vx, E(2) * fx.k1.vy};
      const E two(2);
      q.d1 = {two * (q.s1.x - q.s0.x) - q.d0.x, two * (q.s1.y - q.s0.y) - q.d0.y,
              two * (q.s1.vx - q.s0.vx) - q.d0.vx, two * (q.s1.vy - q.s0.vy) - q.d0.vy};
    } else {
      held_substep<Law, 0>(q.s1, static_cast<state4<E>*>(nullptr), p, t0, nb, a, E(1), cs);
    }
    // The cubic's rates at its ends, from the held rhs (d/du of its half-step increments).
    auto rates = [&] {
      const E rate = E(2) * (E(1) - a);
      held_rhs<Law, false>(q.s0, p, t0, nb, turn_of(a * p.split_h), cs, q.d0);
      held_rhs<Law, false>(q.s1, p, t0, nb, turn_of(p.split_h), cs, q.d1);
      q.d0 = {rate * q.d0.x, rate * q.d0.y, rate * q.d0.vx, rate * q.d0.vy};
      q.d1 = {rate * q.d1.x, rate * q.d1.y, rate * q.d1.vx, rate * q.d1.vy};
      have_rates = true;
    };
    // The earliest event whose function has left its side by the end of the step, or, on
    // the first piece, by its middle (a graze in and out within the step).
    step_event first;
    E u_first(2);
    auto search = [&](int k) {
      const E u = E(k) / E(2);
      const state4<E> z = k == 2 ? q.s1 : q.at(u);
      const phase_turn<E> r = turn_of(q.fraction(u) * p.split_h);
      for (int j = 0; j < nb; ++j) {
        const blade_events<E> g = events_at(z, p, t0, j, r);
        for (int kind = 0; kind < 2; ++kind) {
          if (!left_side(g, cs, j, kind)) continue;
          if (!have_rates) rates();
          const step_event ev{j, kind};
          // A kink's error grows as the cube of the distance by which its crossing is missed,
          // so 1/4096 of a step is ample; a jump's crossing is refined on the real sub-step.
          const bool coarse = kink && kind == 0;
          const E tol = coarse ? E(0x1p-12) : E(sizeof(E) == 4 ? 0x1p-16 : 0x1p-30);
          const E at = locate_on_cubic(q, p, t0, E(0), u, cs, ev, tol);
          if (at < u_first) u_first = at, first = ev;
        }
      }
    };
    if (piece < max_pieces) {
      search(2);
      if (first.j < 0 && piece == 1) {
        if (!have_rates) rates();
        search(1);
      }
    }
    if (predicted && piece == 1 && (first.j < 0 || first.kind != 0)) {
      predicted = false;  // no contact crossing after all: the held sub-step decides
      --piece;
      continue;
    }
    if (first.j < 0) {
      if constexpr (V == 0)
        s = q.s1;
      else
        held_substep<Law, V>(s, y, p, t0, nb, a, E(1), cs);
      return;
    }
    state4<E> m;
    E at = q.fraction(u_first);
    if (kink && first.kind == 0) {
      held_substep<Law, V>(s, y, p, t0, nb, a, at, cs);
    } else {
      at = refine_crossing<Law>(q, s, m, p, t0, nb, u_first, cs, first);
      if constexpr (V == 0)
        s = m;
      else
        held_substep<Law, V>(s, y, p, t0, nb, a, at, cs);
    }
    contact_set next = cs;
    const std::uint64_t bit = blade_bit(first.j);
    if (first.kind == 0) {
      next.in ^= bit;
      const blade_events<E> b = events_at(s, p, t0, first.j, turn_of(at * p.split_h));
      set_friction(next, first.j, (next.in & bit) && b.cross > E(0), (next.in & bit) && b.cross < E(0));
    } else {
      set_friction(next, first.j, bool(cs.neg & bit), bool(cs.pos & bit));
    }
    if constexpr (V > 0) cross_tangents<Law, V>(s, y, p, t0, nb, at, cs, next, first);
    cs = next;
    a = at;
  }
}

/// split_step for the lanes of a SIMD batch in `crossed`, each from its (s0, y0), by the
/// scalar code: the rare crossing steps do not widen the batch's common path.
template <contact_law Law, int V, class T, class Mask, class S>
inline void split_lanes(const Mask& crossed, const state4<T>& s0, state4<T>& s, const state4<T>& k1,
                        const state4<T>* y0, state4<T>* y, const lane_coeffs<T>& p, const S* t0, int nb) {
  using E = typename scalar_of<T>::type;
  constexpr int W = static_cast<int>(T::size);
  constexpr int Y = V > 0 ? V : 1;
  alignas(64) E which[W], c[coeff_count][W], st[4][W], sy[Y][4][W];
  select(crossed, T(1), T(0)).store_aligned(which);
  int k = 0;
#define ROTORSWEEP_STORE_FIELD(name) p.name.store_aligned(c[k++]);
  ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_STORE_FIELD)
#undef ROTORSWEEP_STORE_FIELD
  auto put = [](const state4<T>& z, E(&to)[4][W]) {
    z.x.store_aligned(to[0]);
    z.y.store_aligned(to[1]);
    z.vx.store_aligned(to[2]);
    z.vy.store_aligned(to[3]);
  };
  auto get = [](const E(&from)[4][W]) {
    return state4<T>{T::load_aligned(from[0]), T::load_aligned(from[1]), T::load_aligned(from[2]),
                     T::load_aligned(from[3])};
  };
  put(s, st);
  for (int v = 0; v < V; ++v) put(y[v], sy[v]);
  alignas(64) E st0[4][W], sy0[Y][4][W], sk1[4][W];
  put(s0, st0);
  put(k1, sk1);
  for (int v = 0; v < V; ++v) put(y0[v], sy0[v]);
  for (int j = 0; j < W; ++j) {
    if (which[j] == E(0)) continue;
    lane_coeffs<E> q;
    k = 0;
#define ROTORSWEEP_LOAD_FIELD(name) q.name = c[k++][j];
    ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_LOAD_FIELD)
#undef ROTORSWEEP_LOAD_FIELD
    state4<E> z{st0[0][j], st0[1][j], st0[2][j], st0[3][j]};
    state4<E> yz[Y];
    for (int v = 0; v < V; ++v) yz[v] = {sy0[v][0][j], sy0[v][1][j], sy0[v][2][j], sy0[v][3][j]};
    const fixed_step<E> fx{{st[0][j], st[1][j], st[2][j], st[3][j]},
                           {sk1[0][j], sk1[1][j], sk1[2][j], sk1[3][j]}};
    split_step<Law, V, E, S, T>(z, yz, q, t0, nb, fx);
    st[0][j] = z.x, st[1][j] = z.y, st[2][j] = z.vx, st[3][j] = z.vy;
    for (int v = 0; v < V; ++v)
      sy[v][0][j] = yz[v].x, sy[v][1][j] = yz[v].y, sy[v][2][j] = yz[v].vx, sy[v][3][j] = yz[v].vy;
  }
  s = get(st);
  for (int v = 0; v < V; ++v) y[v] = get(sy[v]);
}

}  // namespace rotorsweep::kernels
