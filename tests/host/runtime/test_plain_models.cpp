// The plain models (Lorenz, Duffing, the Jeffcott rub-impact example) on every backend: their
// Lyapunov spectra against the literature and the trace of the Jacobian, their sections against
// an independent integration written here, the same bytes for any thread count, and every
// backend within roundoff of the scalar reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "backend_fixture.hpp"
#include "rotorsweep/analysis.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/models.hpp"

namespace rs = rotorsweep;

namespace {

rs::bifurcation_spec model_sweep(const char* model, const char* axis, int N, int transient, int sections) {
  rs::bifurcation_spec s;
  s.params = rs::model_preset(model);
  s.axis = rs::parse_axis(axis, s.params.base.model);
  s.integ.steps_per_rev = N;
  s.integ.transient = transient;
  s.integ.sections = sections;
  s.start.initial = rs::model_named(model).initial;
  return s;
}

rs::bifurcation_spec with_lyapunov(rs::bifurcation_spec s, rs::lyapunov_method m) {
  s.lyapunov = {true, m, 1e-9};
  s.keep_sections = false;
  return s;
}

// Forced Duffing oscillator in physical time t = n h from t = 0, written apart from kernels/.
std::vector<double> duffing_sections(double gamma, int N, int revs) {
  const double delta = 0.3, alpha = -1, beta = 1, omega = 1.2;
  const double h = 2 * M_PI / omega / N;
  auto f = [&](double t, const double* s, double* d) {
    d[0] = s[1];
    d[1] = gamma * std::cos(omega * t) - delta * s[1] - alpha * s[0] - beta * s[0] * s[0] * s[0];
  };
  double s[2] = {1, 0}, k1[2], k2[2], k3[2], k4[2], m[2];
  std::vector<double> out;
  for (long n = 0; n < long(N) * revs; ++n) {
    const double t = double(n % N) * h;  // the forcing's phase, exact at every section
    f(t, s, k1);
    for (int i = 0; i < 2; ++i) m[i] = s[i] + 0.5 * h * k1[i];
    f(t + 0.5 * h, m, k2);
    for (int i = 0; i < 2; ++i) m[i] = s[i] + 0.5 * h * k2[i];
    f(t + 0.5 * h, m, k3);
    for (int i = 0; i < 2; ++i) m[i] = s[i] + h * k3[i];
    f(t + h, m, k4);
    for (int i = 0; i < 2; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    if ((n + 1) % N == 0) out.insert(out.end(), s, s + 2);
  }
  return out;
}

class plain_model_test : public rs::testing::backend_fixture {};

TEST_P(plain_model_test, lorenz_spectrum_matches_the_literature_and_sums_to_the_trace) {
  auto be = make();
  // h = 0.01, 2000 time units after 100.
  const auto r = rs::run_bifurcation(
      with_lyapunov(model_sweep("lorenz", "rho=28:28:1", 100, 100, 2000), rs::lyapunov_method::variational),
      *be);
  ASSERT_EQ(r.spectrum.size(), 4u);
  EXPECT_NEAR(r.spectrum[0], 0.9056, 0.01);
  EXPECT_NEAR(r.spectrum[1], 0.0, 0.01);
  EXPECT_NEAR(r.spectrum[2], -14.5723, 0.01);
  EXPECT_TRUE(std::isnan(r.spectrum[3]));  // three exponents of a three-dimensional system
  // The sum is the time average of the Jacobian's trace, -(sigma + 1 + beta) everywhere; RK4's
  // step contracts volume by exp(trace h) to O(h^5): 1e-4 at h = 0.01, 1e-8 at h = 0.001.
  const double trace = -(10 + 1 + 8.0 / 3);
  EXPECT_NEAR(r.spectrum[0] + r.spectrum[1] + r.spectrum[2], trace, 3e-4);
  const auto fine = rs::run_bifurcation(
      with_lyapunov(model_sweep("lorenz", "rho=28:28:1", 1000, 10, 100), rs::lyapunov_method::variational),
      *be);
  EXPECT_NEAR(fine.spectrum[0] + fine.spectrum[1] + fine.spectrum[2], trace, 1e-7);
}

TEST_P(plain_model_test, lorenz_twin_and_tangent_agree_with_the_spectrum) {
  auto be = make();
  const auto twin = rs::run_bifurcation(
      with_lyapunov(model_sweep("lorenz", "rho=28:28:1", 100, 100, 2000), rs::lyapunov_method::twin), *be);
  const auto tangent = rs::run_bifurcation(
      with_lyapunov(model_sweep("lorenz", "rho=28:28:1", 100, 100, 2000), rs::lyapunov_method::tangent), *be);
  EXPECT_NEAR(twin.values[rs::observable::mle][0], 0.9056, 0.02);
  EXPECT_NEAR(tangent.values[rs::observable::mle][0], 0.9056, 0.01);
  // Below rho = 1 the origin attracts: every exponent negative.
  const auto calm = rs::run_bifurcation(
      with_lyapunov(model_sweep("lorenz", "rho=0.5:0.5:1", 100, 100, 200), rs::lyapunov_method::tangent),
      *be);
  EXPECT_LT(calm.values[rs::observable::mle][0], -0.1);
}

TEST_P(plain_model_test, duffing_spectrum_sums_to_minus_delta_and_its_period_one_orbit_is_exact) {
  auto be = make();
  const auto r = rs::run_bifurcation(with_lyapunov(model_sweep("duffing", "gamma=0.2:0.6:5", 256, 200, 500),
                                                   rs::lyapunov_method::variational),
                                     *be);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.spectrum[4 * i] + r.spectrum[4 * i + 1], -0.3, 1e-6) << "gamma " << r.axis_values[i];
    EXPECT_TRUE(std::isnan(r.spectrum[4 * i + 2]));
  }
  // gamma = 0.2: a period-1 orbit in one well, its multipliers a complex pair: both exponents
  // -delta / 2. gamma = 0.5: chaos (Guckenheimer & Holmes' double well).
  EXPECT_NEAR(r.spectrum[0], -0.15, 1e-3);
  EXPECT_NEAR(r.spectrum[1], -0.15, 1e-3);
  EXPECT_GT(r.values[rs::observable::mle][3], 0.05);
  // The sections against the independent integration, and period 1 found in them.
  auto s = model_sweep("duffing", "gamma=0.2:0.2:1", 256, 0, 300);
  const auto sec = rs::run_bifurcation(s, *be);
  const auto ref = duffing_sections(0.2, 256, 300);
  ASSERT_EQ(sec.sections_data.size(), 300u * 4);
  double worst = 0;
  for (int k = 0; k < 300; ++k)
    for (int c = 0; c < 2; ++c)
      worst = std::max(worst, std::fabs(sec.sections_data[4 * k + c] - ref[2 * k + c]));
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(rs::detect_period(sec.sections_data.data() + 4 * 250, 50, sec.samples[0], {}), 1);
}

TEST_P(plain_model_test, jeffcott_example_off_the_stator_is_the_linear_response) {
  auto be = make();
  // Omega = 0.5 keeps the orbit inside the clearance: the steady whirl of radius
  // rho Omega^2 / sqrt((1 - Omega^2)^2 + (2 xi Omega)^2), no force.
  const auto r = rs::run_bifurcation(model_sweep("jeffcott", "Omega=0.5:0.5:1", 512, 300, 20), *be);
  const double W = 0.5, radius = 0.3 * W * W / std::hypot(1 - W * W, 2 * 0.05 * W);
  EXPECT_NEAR(r.values[rs::observable::amplitude][0], radius, 1e-6);
  EXPECT_EQ(r.values[rs::observable::max_force][0], 0.0);
  // Rubbing at Omega = 1.2 (the linear whirl would reach 1.2 clearances): part of every orbit
  // on the stator, and the spectrum still sums to the trace -4 xi (the stator's forces depend
  // on the position alone).
  auto rub = with_lyapunov(model_sweep("jeffcott", "Omega=1.2:1.2:1", 512, 300, 200),
                           rs::lyapunov_method::variational);
  const auto q = rs::run_bifurcation(rub, *be);
  EXPECT_GT(q.values[rs::observable::contact_fraction][0], 0.05);
  EXPECT_GT(q.values[rs::observable::max_force][0], 0.0);
  EXPECT_NEAR(q.spectrum[0] + q.spectrum[1] + q.spectrum[2] + q.spectrum[3], -4 * 0.05, 1e-6);
}

TEST_P(plain_model_test, same_bytes_for_any_thread_count) {
  auto one = make(1), all = make(0);
  auto s = model_sweep("lorenz", "rho=10:40:37", 100, 5, 20);
  s.start.starts = 3;
  const auto a = rs::run_bifurcation(s, *one), b = rs::run_bifurcation(s, *all);
  EXPECT_EQ(a.sections_data, b.sections_data);
  auto l =
      with_lyapunov(model_sweep("duffing", "gamma=0.2:0.6:37", 64, 5, 20), rs::lyapunov_method::variational);
  const auto c = rs::run_bifurcation(l, *one), d = rs::run_bifurcation(l, *all);
  ASSERT_EQ(c.spectrum.size(), d.spectrum.size());  // NaN past the dimension: compare bytes
  EXPECT_EQ(std::memcmp(c.spectrum.data(), d.spectrum.data(), c.spectrum.size() * sizeof(double)), 0);
}

TEST_P(plain_model_test, within_roundoff_of_the_scalar_reference) {
  auto be = make();
  auto ref_be = rs::make_backend(rs::backend_named("scalar"));
  for (const char* model : {"lorenz", "duffing", "jeffcott"}) {
    const char* axis = std::string(model) == "lorenz"    ? "rho=10:40:37"
                       : std::string(model) == "duffing" ? "gamma=0.2:0.6:37"
                                                         : "Omega=0.5:3:37";
    const auto s = model_sweep(model, axis, 256, 0, 5);
    const auto a = rs::run_bifurcation(s, *be), b = rs::run_bifurcation(s, *ref_be);
    double worst = 0;
    for (std::size_t i = 0; i < a.sections_data.size(); ++i)
      worst = std::max(
          worst, std::fabs(a.sections_data[i] - b.sections_data[i]) / (1 + std::fabs(b.sections_data[i])));
    EXPECT_LT(worst, 1e-9) << model;
  }
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(all, plain_model_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);
