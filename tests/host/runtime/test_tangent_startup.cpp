// Tangent and variational exponents on a grazing periodic orbit (Omega = 0.74, k1/k = 39)
// after 300 periods, against the Floquet exponent from finite differences of the same
// integrator's return map, in both contact-step modes. Fixed steps at N = 4096 give -0.184
// there, split steps the converged -0.199 (fixed steps reach it only near N = 16384).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "backend_fixture.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/params.hpp"

namespace rs = rotorsweep;

namespace {

rs::bifurcation_spec grazing_spec(int transient, int sections, rs::kernels::contact_steps mode,
                                  int N = 4096) {
  rs::bifurcation_spec s;
  s.params = rs::preset("paper");
  rs::apply_assignment(s.params, "omega=0.74");
  s.axis = rs::parse_axis("k1_over_k=39:39:1");
  s.integ.steps_per_rev = N;
  s.integ.contact_steps = mode;
  s.integ.transient = transient;
  s.integ.sections = sections;
  return s;
}

using mat4 = std::array<std::array<double, 4>, 4>;

mat4 times(const mat4& a, const mat4& b) {
  mat4 c{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

// ln of the spectral radius: ln ||J^(2^m)|| / 2^m by repeated squaring, normalised each time.
double log_spectral_radius(mat4 J) {
  double log_norm = 0, weight = 1;
  for (int m = 0; m < 40; ++m) {
    double n = 0;
    for (const auto& row : J)
      for (double v : row) n = std::max(n, std::fabs(v));
    for (auto& row : J)
      for (double& v : row) v /= n;
    log_norm += weight * std::log(n);
    J = times(J, J);
    weight /= 2;
  }
  return log_norm;
}

// The Floquet exponent of the settled orbit from central differences of the period-p return
// map (scaled state, step 1e-8 of the clearance: below it the differences no longer straddle a
// step's contact changes).
double return_map_exponent(rs::backend& be, rs::kernels::contact_steps mode) {
  const auto settled = rs::run_bifurcation(grazing_spec(2000, 8, mode), be);
  const auto& sec = settled.sections_data;
  const rs::model_params p = settled.samples[0];
  const double d = p.R - p.L, v = d * p.omega_n();
  const double scale[4] = {d, d, v, v};
  int period = 0;
  for (int k = 1; k <= 4 && !period; ++k) {
    double gap = 0;
    for (int c = 0; c < 4; ++c) gap = std::max(gap, std::fabs(sec[4 * k + c] - sec[c]) / scale[c]);
    if (gap < 1e-9) period = k;
  }
  EXPECT_GT(period, 0) << "the reference orbit must be periodic";
  if (period == 0) return NAN;
  const std::array<double, 4> star{sec[0], sec[1], sec[2], sec[3]};
  auto image = [&](std::array<double, 4> s0) {
    auto one = grazing_spec(0, period, mode);
    one.start.initial = s0;
    const auto r = rs::run_bifurcation(one, be);
    const double* end = &r.sections_data[4 * (period - 1)];
    return std::array<double, 4>{end[0], end[1], end[2], end[3]};
  };
  mat4 J{};
  const double h = 1e-8;
  for (int c = 0; c < 4; ++c) {
    auto up = star, down = star;
    up[c] += h * scale[c];
    down[c] -= h * scale[c];
    const auto a = image(up), b = image(down);
    for (int r = 0; r < 4; ++r) J[r][c] = (a[r] - b[r]) / (2 * h * scale[r]);
  }
  return log_spectral_radius(J) / (period * 2 * M_PI / p.spin());
}

}  // namespace

class tangent_startup_test : public rotorsweep::testing::backend_fixture {};

TEST_P(tangent_startup_test, tangents_give_the_floquet_exponent_of_a_grazing_orbit_in_300_periods) {
  auto be = make();
  using rs::kernels::contact_steps;
  auto mle = [&](rs::lyapunov_method m, contact_steps mode, int N) {
    auto spec = grazing_spec(100, 300, mode, N);
    spec.keep_sections = false;
    spec.lyapunov.enabled = true;
    spec.lyapunov.method = m;
    return rs::run_bifurcation(spec, *be).values[rs::observable::mle][0];
  };
  for (auto mode : {contact_steps::fixed, contact_steps::split}) {
    const double floquet = return_map_exponent(*be, mode);
    for (auto m : {rs::lyapunov_method::tangent, rs::lyapunov_method::variational})
      EXPECT_NEAR(mle(m, mode, 4096), floquet, 0.01) << rs::to_string(m) << " " << rs::to_string(mode);
  }
  // Split steps have converged at N = 2048 already; fixed steps are still 0.08 away there.
  const double converged = mle(rs::lyapunov_method::tangent, contact_steps::split, 4096);
  EXPECT_NEAR(converged, -0.199, 0.002);
  EXPECT_NEAR(mle(rs::lyapunov_method::tangent, contact_steps::split, 2048), converged, 1e-4);
  EXPECT_GT(std::fabs(mle(rs::lyapunov_method::tangent, contact_steps::fixed, 2048) - converged), 0.05);
}

INSTANTIATE_TEST_SUITE_P(all, tangent_startup_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);
