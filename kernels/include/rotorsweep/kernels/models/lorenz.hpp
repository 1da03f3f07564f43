// The Lorenz system (Lorenz 1963): x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z;
// autonomous, a section every T time units. The system the GPU ensemble solvers benchmark.
#pragma once

#include <string>

#include "rotorsweep/kernels/core/plain_model.hpp"

namespace rotorsweep::kernels {

struct lorenz {
  static constexpr const char* name = "lorenz";
  static constexpr const char* title =
      "Lorenz system x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z";
  static constexpr int dim = 3;
  enum : int { sigma, rho, beta, T };
  static constexpr plain_param params[] = {
      {"sigma", "-", 10.0, "Prandtl number"},
      {"rho", "-", 28.0, "Rayleigh number ratio"},
      {"beta", "-", 8.0 / 3.0, "geometric factor"},
      {"T", "-", 1.0, "time between Poincare sections (the 'revolution' of this model)"},
  };
  static constexpr plain_component state[] = {{"x", "-"}, {"y", "-"}, {"z", "-"}};
  static constexpr double initial[] = {1.0, 1.0, 1.0};
  // The GPU ensemble solvers' published protocol (MPGOS, DiffEqGPU): rho from 0 to 21 across
  // the ensemble, fixed RK4 steps of 0.01 from (10, 10, 10).
  static constexpr plain_bench bench{rho, 0.0, 21.0, T, 0.01, {10.0, 10.0, 10.0, 0.0}};

  static double section_time(const double* p) { return p[T]; }
  static std::string check(const double* p) { return p[T] > 0 ? std::string() : "T must be > 0"; }

  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static void rhs(const U* p, const U&, const U* x, U* f) {
    f[0] = p[sigma] * (x[1] - x[0]);
    f[1] = x[0] * (p[rho] - x[2]) - x[1];
    f[2] = x[0] * x[1] - p[beta] * x[2];
  }
  template <class U>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static void jacobian(const U* p, const U&, const U* x, U (*J)[dim]) {
    J[0][0] = -p[sigma];
    J[0][1] = p[sigma];
    J[0][2] = U(0);
    J[1][0] = p[rho] - x[2];
    J[1][1] = U(-1);
    J[1][2] = -x[0];
    J[2][0] = x[1];
    J[2][1] = x[0];
    J[2][2] = -p[beta];
  }
};

}  // namespace rotorsweep::kernels
