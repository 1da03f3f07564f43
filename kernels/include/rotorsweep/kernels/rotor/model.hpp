// The bladed Jeffcott rotor of Thiery & Aidanpaa (2012): base parameters and the per-lane
// coefficients the integrator actually uses. No I/O, no allocation.
#pragma once

#include <array>
#include <cmath>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/core/lanes.hpp"
#include "rotorsweep/kernels/core/plain_model.hpp"

namespace rotorsweep::kernels {

enum class contact_law : int { linear = 0, exp = 1, exp0 = 2 };

/// How a step in which a blade enters or leaves the ring (or its friction turns) is taken:
/// as one RK4 step (fixed) or split at the crossings (split, kernels/rotor/split_step.hpp).
enum class contact_steps : int { fixed = 0, split = 1 };

/// The id of the bladed rotor among the models; plain model k of kernels/models/model_list.hpp
/// is k + 1.
inline constexpr int rotor_model = 0;

/// Base (SI) parameters of one rotor. Derived names (xi, k1_over_k, delta) are resolved by
/// the host before a value lands here.
struct model_params {
  double omega = 0.5;      // Omega = w / w_n (dimensionless)
  double y0 = 0.0100001;   // initial eccentricity of the ring centre [m] (inferred)
  double c = 2.0;          // external damping [N s/m] (inferred, xi = 0.1)
  double k = 100.0;        // shaft stiffness [N/m]
  double k1 = 15000.0;     // ring spring stiffness [N/m]
  double mu = 0.1;         // Coulomb friction coefficient
  double m = 1.0;          // rotor mass [kg]
  double L = 0.1;          // blade length [m]
  double R = 0.11;         // ring radius [m]
  double exp_a = 32.53;    // exponential law a [N]
  double exp_b = 10.36;    // exponential law b [1/m]
  double exp_c = -26.25;   // exponential law c' [N]
  double exp_d = -2012.0;  // exponential law d [1/m]
  contact_law contact = contact_law::linear;
  int blades = 3;
  // The model these are parameters of (kernels/models/model_list.hpp): 0 is this rotor, whose
  // fields are the above; another model's parameters are `values`, in its table's order.
  int model = 0;
  std::array<double, max_plain_params> values{};
  // The initial state where a job sets it by name (state.x=..., a basin's axes); NaN: the
  // job's initial state (--initial, --starts).
  std::array<double, 4> initial{NAN, NAN, NAN, NAN};

  double omega_n() const { return std::sqrt(k / m); }
  double spin() const { return omega * omega_n(); }  // w [rad/s]
};

// X-macro of every per-lane coefficient, so storage (SoA) and loading are written once.
// Rates are pre-multiplied by g = h / (2 w) (h = 2 pi / N, the phase step), so an RK4 stage
// derivative is already the half-step increment: fewer multiplies on the critical path.
#define ROTORSWEEP_COEFF_FIELDS(X)                                       \
  X(hw)        /* g = h / (2 w): dx increment per unit velocity */       \
  X(c_h)       /* g c / m */                                             \
  X(k_h)       /* g k / m */                                             \
  X(k1_h)      /* g k1 / m (linear law) */                               \
  X(a_h)       /* g a / m (exp laws) */                                  \
  X(cx_h)      /* g c' / m (exp laws) */                                 \
  X(b)         /* exp law b */                                           \
  X(d)         /* exp law d */                                           \
  X(mu)        /* friction coefficient */                                \
  X(L)         /* blade length */                                        \
  X(two_L)     /* 2 L */                                                 \
  X(L_omega)   /* L w: blade tip speed */                                \
  X(delta)     /* R - L */                                               \
  X(two_delta) /* 2 (R - L) */                                           \
  X(R)         /* ring radius */                                         \
  X(R2)        /* R^2 */                                                 \
  X(e)         /* y0 - delta, formed in double so float lanes keep it */ \
  X(inv_dl)    /* 1 / delta: scaled positions (Lyapunov twins) */        \
  X(inv_dv)    /* 1 / (delta w_n): scaled velocities */                  \
  X(inv_pos2)  /* 1 / (runaway radius)^2 */                              \
  X(inv_vel2)  /* 1 / (runaway speed)^2 */                               \
  X(split_h)   /* h where contact steps are split at crossings, else 0 */

template <class T>
struct lane_coeffs {
#define ROTORSWEEP_DECLARE_FIELD(name) T name;
  ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_DECLARE_FIELD)
#undef ROTORSWEEP_DECLARE_FIELD
};

enum class coeff : int {
#define ROTORSWEEP_ENUM_FIELD(name) name,
  ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_ENUM_FIELD)
#undef ROTORSWEEP_ENUM_FIELD
      count
};
inline constexpr int coeff_count = static_cast<int>(coeff::count);

/// The same coefficients rounded to T once each.
template <class T>
ROTORSWEEP_HD inline lane_coeffs<T> cast_coeffs(const lane_coeffs<double>& q) {
  lane_coeffs<T> r;
#define ROTORSWEEP_CAST_FIELD(name) r.name = static_cast<T>(q.name);
  ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_CAST_FIELD)
#undef ROTORSWEEP_CAST_FIELD
  return r;
}

/// Radius and speed beyond which a lane counts as run away (flagged and stopped).
inline double runaway_radius(const model_params& p) { return 1e3 * (p.R + std::fabs(p.y0)); }
inline double runaway_speed(const model_params& p) {
  const double rates[] = {p.spin(), std::sqrt(p.k / p.m), std::sqrt(std::fabs(p.k1) / p.m),
                          std::sqrt(std::fabs(p.exp_a * p.exp_b + p.exp_c * p.exp_d) / p.m)};
  double r = 0;
  for (double v : rates) r = v > r ? v : r;
  return runaway_radius(p) * r;
}

/// Phase step of N steps per revolution.
inline double phase_step(int steps_per_rev) { return 6.283185307179586476925286766559005768 / steps_per_rev; }

/// Factor from the integrator's force sum (sum P * g / m) back to newtons: m / g.
inline double force_scale(const model_params& p, int steps_per_rev) {
  return p.m * 2.0 * p.spin() / phase_step(steps_per_rev);
}

/// All coefficients in double for N steps per revolution; a float lane rounds each once,
/// after the differences are formed.
inline lane_coeffs<double> make_coeffs(const model_params& p, int steps_per_rev,
                                       contact_steps steps = contact_steps::fixed) {
  lane_coeffs<double> q{};
  const double om = p.spin();
  const double g = phase_step(steps_per_rev) / (2.0 * om);
  const double delta = p.R - p.L;
  q.hw = g;
  q.c_h = g * p.c / p.m;
  q.k_h = g * p.k / p.m;
  q.k1_h = g * p.k1 / p.m;
  q.a_h = g * p.exp_a / p.m;
  q.cx_h = g * p.exp_c / p.m;
  q.b = p.exp_b;
  q.d = p.exp_d;
  q.mu = p.mu;
  q.L = p.L;
  q.two_L = 2.0 * p.L;
  q.L_omega = p.L * om;
  q.delta = delta;
  q.two_delta = 2.0 * delta;
  q.R = p.R;
  q.R2 = p.R * p.R;
  q.inv_dl = 1.0 / delta;
  q.inv_dv = 1.0 / (delta * p.omega_n());
  q.e = p.y0 - delta;
  const double rr = runaway_radius(p), vv = runaway_speed(p);
  q.inv_pos2 = 1.0 / (rr * rr);
  q.inv_vel2 = 1.0 / (vv * vv);
  q.split_h = steps == contact_steps::split ? phase_step(steps_per_rev) : 0.0;
  return q;
}

}  // namespace rotorsweep::kernels
