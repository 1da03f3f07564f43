// Contact forces from the kernel against forces computed by hand (hypot, Heaviside, sgn)
// at chosen states: normal and tangential parts, friction sign both ways, both exponential
// laws, two blades in contact at once.
#include <gtest/gtest.h>

#include <cmath>

#include "rotorsweep/kernels/rotor/rk4.hpp"

namespace k = rotorsweep::kernels;

namespace {

constexpr int N = 4096;

struct force2 {
  double x, y, sum_p;
};

// The kernel's contact force at state s and phase k_index * pi / N, recovered from the RHS.
template <k::contact_law Law>
force2 kernel_force(const k::model_params& p, const k::state4<double>& s, int k_index) {
  std::vector<double> trig(3 * p.blades);
  long double e[3];
  for (int j = 0; j < p.blades; ++j) {
    k::blade_trig_entry(k_index, N, j, p.blades, e);
    for (int c = 0; c < 3; ++c) trig[3 * j + c] = double(e[c]);
  }
  const auto q = k::make_coeffs(p, N);
  k::state4<double> ds;
  double fh = 0;
  k::rhs<Law, 0>(s, q, trig.data(), p.blades, ds, fh);
  const double to_newton = k::force_scale(p, N);
  return {(ds.vx + q.c_h * s.vx + q.k_h * s.x) * to_newton, (ds.vy + q.c_h * s.vy + q.k_h * s.y) * to_newton,
          fh * to_newton};
}

// DESIGN 1 written out directly, blade by blade.
double law_p(const k::model_params& p, double dlt) {
  switch (p.contact) {
    case k::contact_law::linear:
      return p.k1 * dlt;
    case k::contact_law::exp:
      return p.exp_a * std::exp(p.exp_b * dlt) + p.exp_c * std::exp(p.exp_d * dlt);
    case k::contact_law::exp0:
      return p.exp_a * std::exp(p.exp_b * dlt) + p.exp_c * std::exp(p.exp_d * dlt) - (p.exp_a + p.exp_c);
  }
  return 0;
}

force2 hand_force(const k::model_params& p, const k::state4<double>& s, double phi) {
  force2 f{0, 0, 0};
  const double om = p.spin();
  for (int j = 0; j < p.blades; ++j) {
    const double ph = phi + 2 * M_PI * j / p.blades;
    const double rx = s.x + p.L * std::cos(ph), ry = s.y + p.y0 + p.L * std::sin(ph);
    const double rho = std::hypot(rx, ry);
    if (rho <= p.R) continue;
    const double P = law_p(p, rho - p.R);
    const double vx = s.vx - p.L * om * std::sin(ph), vy = s.vy + p.L * om * std::cos(ph);
    const double vt = (-ry * vx + rx * vy) / rho;
    const double sg = vt > 0 ? 1 : (vt < 0 ? -1 : 0);
    f.x += -(P / rho) * (rx - p.mu * sg * ry);
    f.y += -(P / rho) * (p.mu * sg * rx + ry);
    f.sum_p += P;
  }
  return f;
}

k::model_params reference() {
  k::model_params p;
  p.c = 0;
  return p;
}

}  // namespace

TEST(contact, normal_and_tangential_parts_by_hand) {
  // Blade 0 along +x touches the ring 1 mm deep: P = k1 * 1e-3 = 15 N, normal along -x and
  // friction mu * P along -y (the tip slides towards +y).
  auto p = reference();
  const k::state4<double> s{p.R - p.L + 1e-3, -p.y0, 0, 0};
  const auto f = kernel_force<k::contact_law::linear>(p, s, 0);
  EXPECT_NEAR(f.sum_p, 15.0, 1e-9);
  EXPECT_NEAR(f.x, -15.0, 1e-9);
  EXPECT_NEAR(f.y, -1.5, 1e-9);
}

TEST(contact, friction_sign_follows_tangential_velocity) {
  auto p = reference();
  const double om = p.spin();
  // Rotor moving -y faster than the tip's +y speed: the contact slides the other way.
  const k::state4<double> fwd{p.R - p.L + 1e-3, -p.y0, 0, 0};
  const k::state4<double> back{p.R - p.L + 1e-3, -p.y0, 0, -2 * p.L * om};
  const auto a = kernel_force<k::contact_law::linear>(p, fwd, 0);
  const auto b = kernel_force<k::contact_law::linear>(p, back, 0);
  EXPECT_NEAR(a.y, -1.5, 1e-9);
  EXPECT_NEAR(b.y, +1.5, 1e-9);
  EXPECT_NEAR(a.x, b.x, 1e-12);
  // No sliding at all: no friction.
  const k::state4<double> still{p.R - p.L + 1e-3, -p.y0, 0, -p.L * om};
  EXPECT_NEAR(kernel_force<k::contact_law::linear>(p, still, 0).y, 0.0, 1e-9);
}

TEST(contact, matches_hand_computation_at_generic_states) {
  auto p = reference();
  p.mu = 0.3;
  const k::state4<double> states[] = {
      {0.004, 0.003, 0.2, -0.1}, {-0.006, 0.002, -0.05, 0.3}, {0.001, 0.0005, 1.0, 0.7}};
  for (const auto& s : states)
    for (int ki : {0, 100, 1365, 2048, 3000, 5000, 8191}) {
      const auto f = kernel_force<k::contact_law::linear>(p, s, ki);
      const auto h = hand_force(p, s, ki * M_PI / N);
      EXPECT_NEAR(f.x, h.x, 1e-9 * (1 + std::fabs(h.x))) << ki;
      EXPECT_NEAR(f.y, h.y, 1e-9 * (1 + std::fabs(h.y))) << ki;
      EXPECT_NEAR(f.sum_p, h.sum_p, 1e-9 * (1 + h.sum_p)) << ki;
    }
}

TEST(contact, exponential_laws_as_printed_and_continuous) {
  auto p = reference();
  const double dlt = 2e-4;
  const k::state4<double> s{p.R - p.L + dlt, -p.y0, 0, 0};
  p.contact = k::contact_law::exp;
  const double P = 32.53 * std::exp(10.36 * dlt) - 26.25 * std::exp(-2012 * dlt);
  const auto fe = kernel_force<k::contact_law::exp>(p, s, 0);
  EXPECT_NEAR(fe.sum_p, P, 1e-9);
  EXPECT_NEAR(fe.x, -P, 1e-9);
  EXPECT_NEAR(fe.y, -0.1 * P, 1e-9);
  p.contact = k::contact_law::exp0;
  const auto f0 = kernel_force<k::contact_law::exp0>(p, s, 0);
  EXPECT_NEAR(f0.sum_p, P - 6.28, 1e-9);
  // The printed law jumps to 6.28 N at first contact; the continuous one starts at 0.
  const k::state4<double> graze{p.R - p.L + 1e-12, -p.y0, 0, 0};
  EXPECT_NEAR(kernel_force<k::contact_law::exp>(p, graze, 0).sum_p, 6.28, 1e-6);
  EXPECT_NEAR(kernel_force<k::contact_law::exp0>(p, graze, 0).sum_p, 0.0, 1e-6);
  // Just outside: nothing.
  const k::state4<double> out{p.R - p.L - 1e-9, -p.y0, 0, 0};
  EXPECT_EQ(kernel_force<k::contact_law::exp>(p, out, 0).sum_p, 0.0);
}

TEST(contact, two_blades_at_once_sum) {
  // Rotor centre on the bisector of blades 0 and 1 (60 degrees) so both tips are 1 mm deep.
  auto p = reference();
  p.y0 = 0;
  const double L = p.L, target = p.R + 1e-3;
  const double t = (-L + std::sqrt(L * L - 4 * (L * L - target * target))) / 2;  // t^2 + L t + L^2 = target^2
  const k::state4<double> s{t * 0.5, t * std::sqrt(3.0) / 2, 0.01, -0.02};
  const auto f = kernel_force<k::contact_law::linear>(p, s, 0);
  const auto h = hand_force(p, s, 0);
  EXPECT_NEAR(f.sum_p, 2 * 15.0, 1e-8);
  EXPECT_NEAR(h.sum_p, 2 * 15.0, 1e-8);
  EXPECT_NEAR(f.x, h.x, 1e-9);
  EXPECT_NEAR(f.y, h.y, 1e-9);
}

TEST(contact, grazing_penetration_without_cancellation) {
  // At the paper's y0_min the penetration is ~1e-8 m: float must keep several digits.
  k::model_params p;
  p.y0 = 0.010000019;
  const double expect = p.y0 + p.L - p.R;  // blade 1 of 4 points along +y at phase 0
  p.blades = 4;
  long double e[3];
  k::blade_trig_entry(0, N, 1, 4, e);
  const auto qd = k::make_coeffs(p, N);
  const auto qf = k::cast_coeffs<float>(qd);
  const float uf = 0.0f + qf.e;
  const float Df = k::penetration_key<float>(
      k::penetration_shared<float>(0.0f, uf, qf),
      k::blade_reach<float>(0.0f, uf, float(e[0]), float(e[1]), float(e[2]), qf), qf);
  const float dltf = Df / (std::sqrt(qf.R2 + Df) + qf.R);
  EXPECT_NEAR(double(dltf), expect, 1e-6 * expect);
}

TEST(jacobian, matches_finite_differences_in_contact) {
  for (auto law : {k::contact_law::linear, k::contact_law::exp0}) {
    auto p = reference();
    p.contact = law;
    p.mu = 0.2;
    const auto q = k::make_coeffs(p, N);
    std::vector<double> trig(9);
    long double e[3];
    const int ki = 1200;
    for (int j = 0; j < 3; ++j) {
      k::blade_trig_entry(ki, N, j, 3, e);
      for (int c = 0; c < 3; ++c) trig[3 * j + c] = double(e[c]);
    }
    auto incr = [&](const k::state4<double>& s, k::jac2<double>* A) {
      k::state4<double> ds;
      double f;
      if (law == k::contact_law::linear) {
        if (A)
          k::rhs<k::contact_law::linear, 3, double, double, true>(s, q, trig.data(), 3, ds, f, A);
        else
          k::rhs<k::contact_law::linear, 3>(s, q, trig.data(), 3, ds, f);
      } else {
        if (A)
          k::rhs<k::contact_law::exp0, 3, double, double, true>(s, q, trig.data(), 3, ds, f, A);
        else
          k::rhs<k::contact_law::exp0, 3>(s, q, trig.data(), 3, ds, f);
      }
      return ds;
    };
    // A state with blade 0 about 1 mm into the ring at this phase.
    const double ph = ki * M_PI / N;
    const k::state4<double> s{(p.R + 1e-3) * std::cos(ph) - p.L * std::cos(ph),
                              (p.R + 1e-3) * std::sin(ph) - p.L * std::sin(ph) - p.y0, 0.03, -0.02};
    k::jac2<double> A;
    double f;
    k::state4<double> ds;
    k::rhs<k::contact_law::linear, 3>(s, q, trig.data(), 3, ds, f);
    ASSERT_GT(f, 0.0) << "the state must be in contact";
    incr(s, &A);
    const double h = 1e-7;
    auto fd = [&](int which) {
      auto sp = s, sm = s;
      (which == 0 ? sp.x : sp.y) += h;
      (which == 0 ? sm.x : sm.y) -= h;
      const auto a = incr(sp, nullptr), b = incr(sm, nullptr);
      return std::pair<double, double>{(a.vx - b.vx) / (2 * h), (a.vy - b.vy) / (2 * h)};
    };
    const auto [dxx, dyx] = fd(0);
    const auto [dxy, dyy] = fd(1);
    const double scale = std::fabs(A.xx) + std::fabs(A.yy);
    EXPECT_NEAR(A.xx, dxx, 1e-6 * scale);
    EXPECT_NEAR(A.xy, dxy, 1e-6 * scale);
    EXPECT_NEAR(A.yx, dyx, 1e-6 * scale);
    EXPECT_NEAR(A.yy, dyy, 1e-6 * scale);
    // Velocity derivatives are constant: the trace is -2 c_h.
    k::state4<double> sv = s;
    sv.vx += 1e-6;
    EXPECT_NEAR((incr(sv, nullptr).vx - incr(s, nullptr).vx) / 1e-6, -q.c_h, 1e-9);
  }
}

TEST(trig, table_entries_exact_and_one_minus_sin) {
  long double e[3];
  k::blade_trig_entry(N / 2, N, 0, 3, e);  // phase pi/2
  EXPECT_NEAR(double(e[0]), 0.0, 1e-18);
  EXPECT_EQ(double(e[1]), 1.0);
  EXPECT_EQ(double(e[2]), 0.0);
  k::blade_trig_entry(7, N, 2, 3, e);
  const long double th = 7 * M_PIl / N + 4 * M_PIl / 3;
  EXPECT_NEAR(double(e[0]), double(std::cos(th)), 1e-17);
  EXPECT_NEAR(double(e[1]), double(std::sin(th)), 1e-17);
  EXPECT_NEAR(double(e[2]), double(1 - std::sin(th)), 1e-17);
  // Near pi/2, 1 - sin keeps its relative precision.
  k::blade_trig_entry(N / 2 + 1, N, 0, 3, e);
  const double d = M_PI / N;
  EXPECT_NEAR(double(e[2]) / (d * d / 2), 1.0, 1e-6);
}
