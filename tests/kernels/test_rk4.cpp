// RK4 in phase against the analytic damped oscillation (no contact): the error, the order.
#include <gtest/gtest.h>

#include <cmath>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/integrate.hpp"

namespace k = rotorsweep::kernels;

namespace {

struct free_case {
  k::model_params p;
  double x0 = 0.004, y0s = -0.003, vx0 = 0.01, vy0 = 0.02;
  free_case() {
    p.y0 = 0;  // rotor centre within delta of the ring centre: no blade can touch
    p.omega = 0.45;
  }
  // x(t) of m x'' + c x' + k x = 0.
  double analytic(double q0, double v0, double t) const {
    const double wn = p.omega_n(), z = p.c / (2 * std::sqrt(p.k * p.m)), wd = wn * std::sqrt(1 - z * z);
    return std::exp(-z * wn * t) * (q0 * std::cos(wd * t) + (v0 + z * wn * q0) / wd * std::sin(wd * t));
  }
};

double error_after(const free_case& fc, int N, int revs) {
  const auto table = rotorsweep::trig_table<double>::make(N, 3);
  const auto q = k::make_coeffs(fc.p, N);
  k::state4<double> s{fc.x0, fc.y0s, fc.vx0, fc.vy0};
  k::step_observers<double> ob{0, 0, 0};
  double contact = 0;
  k::integrate_revolutions<k::contact_law::linear, 3>(s, ob, q, table.data.data(), 3, N, revs,
                                                      [&](int, const auto&, const auto& o, bool) { contact += o.contact; });
  EXPECT_EQ(contact, 0.0);
  const double t = 2 * M_PI * revs / fc.p.spin();
  return std::hypot(s.x - fc.analytic(fc.x0, fc.vx0, t), s.y - fc.analytic(fc.y0s, fc.vy0, t));
}

}  // namespace

TEST(rk4, converges_with_order_four_without_contact) {
  free_case fc;
  const double e1 = error_after(fc, 32, 5), e2 = error_after(fc, 64, 5), e3 = error_after(fc, 128, 5);
  const double o1 = std::log2(e1 / e2), o2 = std::log2(e2 / e3);
  EXPECT_NEAR(o1, 4.0, 0.25) << e1 << " " << e2;
  EXPECT_NEAR(o2, 4.0, 0.25) << e2 << " " << e3;
}

TEST(rk4, reference_resolution_is_accurate_without_contact) {
  free_case fc;
  EXPECT_LT(error_after(fc, 4096, 3), 1e-13);
}
