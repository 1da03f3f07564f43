// --contact-steps split against fixed: orders of convergence at contact and without it, each
// against an independent calculation written here, run for every backend.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "backend_fixture.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"
#include "section_difference.hpp"

namespace rs = rotorsweep;
using rs::kernels::contact_steps;

namespace {

// The paper's equations in physical time (hypot, Heaviside and sgn as printed), integrated
// by RK4 whose steps end at every contact and friction event: within a piece the set of
// touching blades and their friction signs is held, so the force is smooth; an event is
// found by bisection of the piece's length. Independent of kernels/ (no phase tables, no
// penetration keys, no screens).
struct event_located_reference {
  rs::model_params p;
  struct held {
    int in[8] = {};
    int sg[8] = {};
  };

  void tip(double t, const double* s, int j, double& rx, double& ry, double& rho, double& vt) const {
    const double w = p.spin(), ph = w * t + 2 * M_PI * j / p.blades;
    rx = s[0] + p.L * std::cos(ph);
    ry = s[1] + p.y0 + p.L * std::sin(ph);
    rho = std::hypot(rx, ry);
    const double vx = s[2] - p.L * w * std::sin(ph), vy = s[3] + p.L * w * std::cos(ph);
    vt = (-ry * vx + rx * vy) / rho;
  }
  held set_at(double t, const double* s) const {
    held h;
    for (int j = 0; j < p.blades; ++j) {
      double rx, ry, rho, vt;
      tip(t, s, j, rx, ry, rho, vt);
      h.in[j] = rho > p.R;
      h.sg[j] = h.in[j] ? (vt > 0) - (vt < 0) : 0;
    }
    return h;
  }
  void deriv(double t, const double* s, const held& h, double* ds) const {
    double fx = 0, fy = 0;
    for (int j = 0; j < p.blades; ++j) {
      if (!h.in[j]) continue;
      double rx, ry, rho, vt;
      tip(t, s, j, rx, ry, rho, vt);
      const double P = p.k1 * (rho - p.R);  // continued smoothly past rho = R
      fx += -P / rho * (rx - p.mu * h.sg[j] * ry);
      fy += -P / rho * (p.mu * h.sg[j] * rx + ry);
    }
    ds[0] = s[2];
    ds[1] = s[3];
    ds[2] = (fx - p.c * s[2] - p.k * s[0]) / p.m;
    ds[3] = (fy - p.c * s[3] - p.k * s[1]) / p.m;
  }
  void rk4(double t, double* s, double h, const held& set) const {
    double k1[4], k2[4], k3[4], k4[4], tmp[4];
    deriv(t, s, set, k1);
    for (int i = 0; i < 4; ++i) tmp[i] = s[i] + 0.5 * h * k1[i];
    deriv(t + 0.5 * h, tmp, set, k2);
    for (int i = 0; i < 4; ++i) tmp[i] = s[i] + 0.5 * h * k2[i];
    deriv(t + 0.5 * h, tmp, set, k3);
    for (int i = 0; i < 4; ++i) tmp[i] = s[i] + h * k3[i];
    deriv(t + h, tmp, set, k4);
    for (int i = 0; i < 4; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  bool differs(const held& a, const held& b) const {
    for (int j = 0; j < p.blades; ++j)
      if (a.in[j] != b.in[j] || (a.in[j] && b.in[j] && a.sg[j] != b.sg[j])) return true;
    return false;
  }
  // From t over h: pieces that end where the held set stops describing the state.
  void step(double t, double* s, double h) const {
    for (int piece = 0; piece < 16 && h > 0; ++piece) {
      const held set = set_at(t, s);
      auto left_by = [&](double tau) {
        double z[4] = {s[0], s[1], s[2], s[3]};
        rk4(t, z, tau, set);
        return differs(set, set_at(t + tau, z));
      };
      double hit = h;
      if (left_by(h) || left_by(h / 2)) {
        double lo = 0, hi = left_by(h / 2) ? h / 2 : h;
        for (int it = 0; it < 60 && hi - lo > 1e-15 * h; ++it) {
          const double mid = 0.5 * (lo + hi);
          (left_by(mid) ? hi : lo) = mid;
        }
        hit = hi;
      }
      rk4(t, s, hit, set);
      t += hit;
      h -= hit;
    }
  }
  // Sections after revolutions transient+1 .. transient+sections, from `start`.
  std::vector<double> sections(int N, int transient, int sections, std::array<double, 4> start) const {
    const double h = 2 * M_PI / (N * p.spin());
    double s[4] = {start[0], start[1], start[2], start[3]};
    std::vector<double> out;
    for (long n = 0; n < long(N) * (transient + sections); ++n) {
      step(n * h, s, h);
      if ((n + 1) % N == 0 && (n + 1) / N > transient) out.insert(out.end(), s, s + 4);
    }
    return out;
  }
};

// Largest difference in the scaled state (x/delta, v/(delta w_n)), relative to the orbit's
// largest scaled magnitude (the "relative error").
double relative_error(const std::vector<double>& a, const std::vector<double>& ref,
                      const rs::model_params& p) {
  const double d = p.R - p.L;
  return rotorsweep::testing::scaled_relative_difference(a, ref, d, d * p.omega_n());
}

rs::bifurcation_spec section_spec(double omega, int N, int transient, int sections, contact_steps mode) {
  rs::bifurcation_spec s;
  s.params = rs::preset("paper");
  s.axis = rs::parse_axis("omega=" + std::to_string(omega) + ":" + std::to_string(omega) + ":1");
  s.integ.steps_per_rev = N;
  s.integ.transient = transient;
  s.integ.sections = sections;
  s.integ.contact_steps = mode;
  return s;
}

// The comparison: revolutions 101-105 from rest; the reference at N = 32768.
constexpr int transient = 100, recorded = 5, reference_n = 32768;

const std::vector<double>& reference_sections(const rs::model_params& p) {
  static std::map<double, std::vector<double>> cache;
  auto& r = cache[p.omega];
  if (r.empty()) r = event_located_reference{p}.sections(reference_n, transient, recorded, {0, 0, 0, 0});
  return r;
}

}  // namespace

class contact_steps_test : public rotorsweep::testing::backend_fixture {
 protected:
  double error_at(double omega, int N, contact_steps mode) {
    auto be = make();
    const auto r = rs::run_bifurcation(section_spec(omega, N, transient, recorded, mode), *be);
    return relative_error(r.sections_data, reference_sections(r.samples[0]), r.samples[0]);
  }
};

TEST_P(contact_steps_test, split_steps_converge_at_fourth_order_where_fixed_steps_do_not) {
  for (double omega : {0.30, 0.62}) {
    const double s1024 = error_at(omega, 1024, contact_steps::split);
    const double s2048 = error_at(omega, 2048, contact_steps::split);
    const double s4096 = error_at(omega, 4096, contact_steps::split);
    const double s8192 = error_at(omega, 8192, contact_steps::split);
    const double f2048 = error_at(omega, 2048, contact_steps::fixed);
    const double f8192 = error_at(omega, 8192, contact_steps::fixed);
    const double split_order = std::log2(s2048 / s8192) / 2, fixed_order = std::log2(f2048 / f8192) / 2;
    RecordProperty("omega_" + std::to_string(omega), std::to_string(split_order));
    std::printf("omega %.2f split %.2e %.2e %.2e %.2e order %.2f; fixed %.2e %.2e order %.2f\n", omega, s1024,
                s2048, s4096, s8192, split_order, f2048, f8192, fixed_order);
    EXPECT_LT(s1024, 1e-3) << "omega " << omega;
    EXPECT_LT(s4096, 1e-5) << "omega " << omega;
    // 0.62 is in its asymptotic range by N = 2048; 0.30 only from 8192 (4.0 up to 16384).
    EXPECT_GT(split_order, omega > 0.5 ? 3.5 : 3.3) << "omega " << omega;
    EXPECT_LT(fixed_order, 2.5) << "omega " << omega;
    EXPECT_GT(f8192, 10 * s8192) << "omega " << omega;
  }
}

// Without contact (ring centred, a small free oscillation) both modes take the same plain
// RK4 steps: the same bytes, fourth order against the damped oscillator's closed form.
TEST_P(contact_steps_test, without_contact_both_modes_are_the_same_fourth_order_steps) {
  auto be = make();
  const std::array<double, 4> start{0.002, -0.001, 0.0, 0.01};
  auto run = [&](int N, contact_steps mode) {
    auto spec = section_spec(0.37, N, 0, 4, mode);
    spec.params.base.y0 = 0;
    spec.start.initial = start;
    const auto r = rs::run_bifurcation(spec, *be);
    EXPECT_EQ(r.values[rs::observable::contact_fraction][0], 0.0) << "the check must be free of contact";
    return r;
  };
  const rs::model_params p = run(64, contact_steps::fixed).samples[0];
  // x'' + (c/m) x' + (k/m) x = 0 per axis, from (x0, v0): the closed form.
  const double zeta_w = p.c / (2 * p.m), wd = std::sqrt(p.k / p.m - zeta_w * zeta_w);
  auto exact = [&](double x0, double v0, double t, double& x, double& v) {
    const double A = x0, B = (v0 + zeta_w * x0) / wd, e = std::exp(-zeta_w * t);
    x = e * (A * std::cos(wd * t) + B * std::sin(wd * t));
    v = e * (-zeta_w * (A * std::cos(wd * t) + B * std::sin(wd * t)) +
             wd * (-A * std::sin(wd * t) + B * std::cos(wd * t)));
  };
  std::vector<double> ref;
  for (int rev = 1; rev <= 4; ++rev) {
    const double t = rev * 2 * M_PI / p.spin();
    double x, vx, y, vy;
    exact(start[0], start[2], t, x, vx);
    exact(start[1], start[3], t, y, vy);
    ref.insert(ref.end(), {x, y, vx, vy});
  }
  double err[3];
  int i = 0;
  for (int N : {64, 128, 256}) {
    const auto fixed = run(N, contact_steps::fixed), split = run(N, contact_steps::split);
    EXPECT_EQ(fixed.sections_data, split.sections_data) << "N " << N;
    err[i++] = relative_error(split.sections_data, ref, p);
  }
  EXPECT_NEAR(std::log2(err[0] / err[1]), 4.0, 0.15);
  EXPECT_NEAR(std::log2(err[1] / err[2]), 4.0, 0.15);
}

// Split steps on every backend agree with the scalar double code to the rounding that the
// orbit amplifies, and do not depend on the thread count.
TEST_P(contact_steps_test, split_steps_agree_across_backends_and_threads) {
  auto spec = section_spec(0.5, 1024, 20, 8, contact_steps::split);
  spec.axis = rs::parse_axis("omega=0.3:0.9:13");
  const auto one = rs::run_bifurcation(spec, *make(1));
  const auto two = rs::run_bifurcation(spec, *make(2));
  EXPECT_EQ(one.sections_data, two.sections_data);
  const auto ref = rs::run_bifurcation(spec, *rs::make_backend(rs::backend_named("scalar")));
  const auto& p = one.samples[0];
  // Periodic samples only: Omega 0.3 .. 0.45 and 0.6 .. 0.65 of the reference case.
  for (int i : {0, 1, 2, 6, 7}) {
    const std::vector<double> a(one.sections_data.begin() + i * 32, one.sections_data.begin() + (i + 1) * 32);
    const std::vector<double> b(ref.sections_data.begin() + i * 32, ref.sections_data.begin() + (i + 1) * 32);
    EXPECT_LT(relative_error(a, b, p), 1e-9) << "sample " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(all, contact_steps_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);
