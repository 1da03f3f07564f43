// The forced Duffing oscillator x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t), as a
// first-order system in (x, v); a section at every forcing period 2 pi / omega (the forcing's
// phase 0), the system of the MPGOS tutorials.
#pragma once

#include <cmath>
#include <string>

#include "rotorsweep/kernels/core/plain_model.hpp"

namespace rotorsweep::kernels {

struct duffing {
  static constexpr const char* name = "duffing";
  static constexpr const char* title =
      "forced Duffing oscillator x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)";
  static constexpr int dim = 2;
  enum : int { delta, alpha, beta, gamma, omega };
  static constexpr plain_param params[] = {
      {"delta", "1/s", 0.3, "damping"},
      {"alpha", "1/s^2", -1.0, "linear stiffness (negative: the double well)"},
      {"beta", "1/s^2", 1.0, "cubic stiffness"},
      {"gamma", "1/s^2", 0.5, "forcing amplitude"},
      {"omega", "rad/s", 1.2, "forcing frequency; a section every 2 pi / omega"},
  };
  static constexpr plain_component state[] = {{"x", "-"}, {"v", "1/s"}};
  static constexpr double initial[] = {1.0, 0.0};

  static double section_time(const double* p) { return 6.283185307179586476925286766559005768 / p[omega]; }
  static std::string check(const double* p) { return p[omega] > 0 ? std::string() : "omega must be > 0"; }

  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static void rhs(const U* p, const U& t, const U* x, U* f) {
    using std::cos;
    f[0] = x[1];
    f[1] = p[gamma] * cos(p[omega] * t) - p[delta] * x[1] - (p[alpha] + p[beta] * x[0] * x[0]) * x[0];
  }
  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static void jacobian(const U* p, const U&, const U* x, U (*J)[dim]) {
    J[0][0] = U(0);
    J[0][1] = U(1);
    J[1][0] = -(p[alpha] + U(3) * p[beta] * x[0] * x[0]);
    J[1][1] = -p[delta];
  }
};

}  // namespace rotorsweep::kernels
