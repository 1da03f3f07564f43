// A user's model, as docs/models.md adds it: the classic Jeffcott rotor with rub-impact
// against a stator (point contact, radial stator stiffness, Coulomb friction, a clearance,
// unbalance), in the dimensionless form of Chu & Zhang (1998), J. Sound Vib. 210(1), 1-18:
// lengths in units of the clearance, time tau = w_n t,
//   x'' + 2 xi x' + x + H(r - 1) beta (1 - 1/r) (x - f y) = rho Omega^2 cos(Omega tau)
//   y'' + 2 xi y' + y + H(r - 1) beta (1 - 1/r) (f x + y) = rho Omega^2 sin(Omega tau)
// with r = sqrt(x^2 + y^2), beta = stator / shaft stiffness, f the friction coefficient, rho
// the unbalance eccentricity / clearance. A section every forcing period 2 pi / Omega.
#pragma once

#include <cmath>
#include <string>

#include "rotorsweep/kernels/core/plain_model.hpp"

namespace rotorsweep::kernels {

struct jeffcott_rub {
  static constexpr const char* name = "jeffcott";
  static constexpr const char* title = "Jeffcott rotor with rub-impact on a stator (Chu & Zhang 1998)";
  static constexpr int dim = 4;
  enum : int { xi, beta, f, rho, Omega };
  static constexpr plain_param params[] = {
      {"xi", "-", 0.05, "damping ratio"},
      {"beta", "-", 20.0, "stator stiffness / shaft stiffness"},
      {"f", "-", 0.1, "Coulomb friction coefficient at the contact"},
      {"rho", "-", 0.3, "unbalance eccentricity / clearance"},
      {"Omega", "-", 2.0, "rotation speed / natural frequency; a section every 2 pi / Omega"},
  };
  static constexpr plain_component state[] = {
      {"x", "clearance"}, {"y", "clearance"}, {"vx", "clearance w_n"}, {"vy", "clearance w_n"}};
  static constexpr double initial[] = {0.0, 0.0, 0.0, 0.0};

  static double section_time(const double* p) { return 6.283185307179586476925286766559005768 / p[Omega]; }
  static std::string check(const double* p) {
    if (!(p[Omega] > 0)) return "Omega must be > 0";
    if (!(p[beta] >= 0)) return "beta must be >= 0";
    return {};
  }

  // The rub's normal force, in units of the shaft's k times the clearance: the max_force and
  // contact_fraction observables.
  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static U force(const U* p, const U&, const U* x) {
    using std::sqrt;
    const U r = sqrt(x[0] * x[0] + x[1] * x[1]);
    return select(r > U(1), p[beta] * (r - U(1)), U(0));
  }
  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static U amplitude2(const U* x) {
    return x[0] * x[0] + x[1] * x[1];
  }

  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static void rhs(const U* p, const U& t, const U* x, U* dx) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const U r2 = x[0] * x[0] + x[1] * x[1];
    const auto in = r2 > U(1);
    const U g = select(in, p[beta] * (U(1) - U(1) / sqrt(r2)), U(0));
    const U u = p[rho] * p[Omega] * p[Omega], phase = p[Omega] * t;
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = u * cos(phase) - U(2) * p[xi] * x[2] - x[0] - g * (x[0] - p[f] * x[1]);
    dx[3] = u * sin(phase) - U(2) * p[xi] * x[3] - x[1] - g * (p[f] * x[0] + x[1]);
  }
  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static void jacobian(const U* p, const U&, const U* x, U (*J)[dim]) {
    using std::sqrt;
    const U r2 = x[0] * x[0] + x[1] * x[1];
    const auto in = r2 > U(1);
    const U r = sqrt(r2);
    const U g = select(in, p[beta] * (U(1) - U(1) / r), U(0));
    const U gr = select(in, p[beta] / (r2 * r), U(0));  // d g / d x = gr x, d g / d y = gr y
    const U ax = x[0] - p[f] * x[1], ay = p[f] * x[0] + x[1];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 4; ++j) J[i][j] = U(j == i + 2 ? 1 : 0);
    J[2][0] = -(U(1) + g + ax * gr * x[0]);
    J[2][1] = -(-p[f] * g + ax * gr * x[1]);
    J[2][2] = U(-2) * p[xi];
    J[2][3] = U(0);
    J[3][0] = -(p[f] * g + ay * gr * x[0]);
    J[3][1] = -(U(1) + g + ay * gr * x[1]);
    J[3][2] = U(0);
    J[3][3] = U(-2) * p[xi];
  }
};

}  // namespace rotorsweep::kernels
