// RK4 in phase against the analytic damped oscillation (no contact): the error, the order;
// the contact-free matrix step against the RK4 polynomial and the four stages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"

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
  k::integrate_revolutions<k::contact_law::linear, 3>(
      s, ob, q, table.data.data(), 3, N, revs,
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

// The contact-free matrix step: its offsets are the RK4 polynomial sum_{j=1..4} (dt A)^j / j!
// of the free oscillator, computed here from m, c, k and the time step alone.
TEST(rk4, contact_free_matrix_is_the_rk4_polynomial) {
  free_case fc;
  const int N = 256;
  const auto q = k::make_coeffs(fc.p, N);
  const auto l = k::make_linear_rk4(q);
  const double dt = 2 * M_PI / N / fc.p.spin();
  // A = [[0, 1], [-k/m, -c/m]]; P = sum (dt A)^j / j!.
  double a[4] = {0, dt, -fc.p.k / fc.p.m * dt, -fc.p.c / fc.p.m * dt}, pw[4] = {1, 0, 0, 1},
         sum[4] = {0, 0, 0, 0};
  double fact = 1;
  for (int j = 1; j <= 4; ++j) {
    const double n0 = pw[0] * a[0] + pw[1] * a[2], n1 = pw[0] * a[1] + pw[1] * a[3];
    const double n2 = pw[2] * a[0] + pw[3] * a[2], n3 = pw[2] * a[1] + pw[3] * a[3];
    pw[0] = n0, pw[1] = n1, pw[2] = n2, pw[3] = n3;
    fact *= j;
    for (int i = 0; i < 4; ++i) sum[i] += pw[i] / fact;
  }
  EXPECT_NEAR(l.dxx, sum[0], 1e-15 * std::fabs(sum[0]) + 1e-20);
  EXPECT_NEAR(l.dxv, sum[1], 1e-15 * std::fabs(sum[1]));
  EXPECT_NEAR(l.dvx, sum[2], 1e-15 * std::fabs(sum[2]));
  EXPECT_NEAR(l.dvv, sum[3], 1e-15 * std::fabs(sum[3]));
}

namespace {

// States around the ring at spread phases: some touch at a stage of the step, some do not.
struct step_case {
  k::model_params p;
  k::lane_coeffs<double> q;
  rotorsweep::trig_table<double> table;
  static constexpr int N = 512;
  step_case() : table(rotorsweep::trig_table<double>::make(N, 3)) {
    p.y0 = 0.0100001;
    p.omega = 0.75;
    q = k::make_coeffs(p, N);
  }
  const double* t(int n) const { return table.data.data() + k::trig_offset(2 * n, 3); }
  const double* sc(int n) const { return table.data.data() + k::screen_offset(n, N, 3); }
  k::state4<double> state(int i) const {
    const double a = 0.37 * i, r = 2e-4 * (i % 7) - 3e-4;
    return {r * std::cos(a), r * std::sin(a), 0.02 * std::sin(1.3 * i), -0.015 * std::cos(0.7 * i)};
  }
};

// Whether rhs finds a blade in contact at any of the four stage states of the staged step:
// the exact question the screen bounds, asked without the matrix offsets.
template <class T>
bool stages_touch(const k::state4<T>& s, const k::lane_coeffs<T>& q, const T* t0, const T* th, const T* t1) {
  k::state4<T> k1, k2, k3, k4;
  T f1, f2, f3, f4;
  k::rhs<k::contact_law::linear, 3>(s, q, t0, 3, k1, f1);
  k::rhs<k::contact_law::linear, 3>(k::plus(s, k1), q, th, 3, k2, f2);
  k::rhs<k::contact_law::linear, 3>(k::plus(s, k2), q, th, 3, k3, f3);
  k::rhs<k::contact_law::linear, 3>(k::plus(s, k::plus(k3, k3)), q, t1, 3, k4, f4);
  return f1 > 0 || f2 > 0 || f3 > 0 || f4 > 0;
}

}  // namespace

// The step takes the matrix path exactly where the screen clears it; there no stage touches
// and it agrees with the four stages to rounding; elsewhere it is the four stages, bit for
// bit. The tangent step alike.
TEST(rk4, contact_free_step_is_the_staged_step) {
  step_case c;
  const auto l = k::make_linear_rk4(c.q);
  int free_steps = 0, touching = 0;
  for (int i = 0; i < 200; ++i) {
    const int n = (37 * i) % step_case::N;
    const auto s0 = c.state(i);
    auto a = s0, b = s0;
    double fa = -1, fb = -1;
    k::rk4_step<k::contact_law::linear, 3>(a, c.q, l, c.t(n), c.t(n) + 9, c.t(n) + 18, c.sc(n), 3, fa);
    k::rk4_stages<k::contact_law::linear, 3>(b, c.q, c.t(n), c.t(n) + 9, c.t(n) + 18, 3, fb);
    k::state4<double> ya[1] = {{1, 0.5, -0.25, 2}}, yb[1] = {{1, 0.5, -0.25, 2}};
    auto sa = s0, sb = s0;
    double ga = -1, gb = -1;
    k::rk4_step_tangent<k::contact_law::linear, 3, 1>(sa, ya, c.q, l, c.t(n), c.t(n) + 9, c.t(n) + 18,
                                                      c.sc(n), 3, ga);
    k::rk4_tangent_stages<k::contact_law::linear, 3, 1>(sb, yb, c.q, c.t(n), c.t(n) + 9, c.t(n) + 18, 3, gb);
    if (!k::clear_of_ring<3>(s0, c.q, l, c.sc(n), 3)) {
      ++touching;
      EXPECT_EQ(a.x, b.x) << i;
      EXPECT_EQ(a.vy, b.vy) << i;
      EXPECT_EQ(fa, fb) << i;
      EXPECT_EQ(sa.x, sb.x) << i;
      EXPECT_EQ(ya[0].vx, yb[0].vx) << i;
    } else {
      ++free_steps;
      EXPECT_FALSE(stages_touch(s0, c.q, c.t(n), c.t(n) + 9, c.t(n) + 18)) << i;
      EXPECT_EQ(fa, 0.0);
      EXPECT_EQ(fb, 0.0) << "no force at the start state where no stage touches";
      const double scale_x = std::fabs(s0.x) + std::fabs(s0.y), scale_v = std::fabs(s0.vx) + std::fabs(s0.vy);
      EXPECT_NEAR(a.x, b.x, 1e-15 * scale_x + 1e-18) << i;
      EXPECT_NEAR(a.y, b.y, 1e-15 * scale_x + 1e-18) << i;
      EXPECT_NEAR(a.vx, b.vx, 1e-15 * scale_v + 1e-18) << i;
      EXPECT_NEAR(a.vy, b.vy, 1e-15 * scale_v + 1e-18) << i;
      EXPECT_NEAR(ya[0].x, yb[0].x, 1e-14) << i;
      EXPECT_NEAR(ya[0].vy, yb[0].vy, 1e-14) << i;
    }
  }
  EXPECT_GT(free_steps, 20) << "the states must exercise both paths";
  EXPECT_GT(touching, 20);
}

namespace {

// The screen on real trajectories (the staged step, every step of 40 revolutions after 10)
// and on scattered states, in double and float: it must never clear a step at which rhs
// finds contact, and it must clear most steps at which rhs finds none (else it is useless).
// Calls visit(s, q, l, n) on the states the screen tests judge, for 4 Omega x 6 y0 (both
// sides of the paper's threshold and far from it): the start of every stride-th step of 40
// revolutions of a real trajectory (after 10), then 2000 scattered states at such steps.
template <class T, class Visit>
void for_screen_cases(const rotorsweep::trig_table<T>& table, int stride, std::uint64_t seed, Visit&& visit) {
  const int N = table.steps_per_rev;
  auto t = [&](int n) { return table.data.data() + k::trig_offset(2 * n, 3); };
  auto uniform = [&] {  // in [-1, 1)
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) * 0x1p-52 - 1.0;
  };
  for (double omega : {0.2, 0.5, 0.74, 0.9})
    for (double y0 : {0.0100000048, 0.01000005, 0.0100001, 0.0100002, 0.0098, 0.0105}) {
      k::model_params p;
      p.omega = omega;
      p.y0 = y0;
      const auto q = k::cast_coeffs<T>(k::make_coeffs(p, N));
      const auto l = k::make_linear_rk4(q);
      k::state4<T> s{T(0), T(0), T(0), T(0)};
      for (int r = 0; r < 50; ++r)
        for (int n = 0; n < N; ++n) {
          if (r >= 10 && n % stride == 0) visit(s, q, l, n);
          T f;
          k::rk4_stages<k::contact_law::linear, 3>(s, q, t(n), t(n) + 9, t(n) + 18, 3, f);
        }
      for (int i = 0; i < 2000; ++i) {
        const double a = std::pow(10.0, -9 + 7.5 * (uniform() + 1) / 2);  // 1e-9 .. 3e-2 m
        const k::state4<T> z{T(a * uniform()), T(a * uniform()), T(20 * a * uniform()),
                             T(20 * a * uniform())};
        visit(z, q, l, (i * 37) % (N / stride) * stride);
      }
    }
}

template <class T>
void check_screen() {
  const int N = 256;
  const auto table = rotorsweep::trig_table<T>::make(N, 3);
  auto t = [&](int n) { return table.data.data() + k::trig_offset(2 * n, 3); };
  long touching = 0, free_steps = 0, cleared = 0, wrong = 0;
  for_screen_cases(table, 1, 12345,
                   [&](const k::state4<T>& s, const k::lane_coeffs<T>& q, const k::linear_rk4<T>& l, int n) {
                     const bool touch = stages_touch(s, q, t(n), t(n) + 9, t(n) + 18);
                     const bool clear =
                         k::clear_of_ring<3>(s, q, l, table.data.data() + k::screen_offset(n, N, 3), 3);
                     touching += touch;
                     free_steps += !touch;
                     cleared += clear;
                     if (touch && clear) ++wrong;
                   });
  EXPECT_EQ(wrong, 0) << touching << " touching steps";
  EXPECT_GT(touching, 1000);
  EXPECT_GT(static_cast<double>(cleared), 0.9 * static_cast<double>(free_steps))
      << free_steps << " free steps";
}

// The window screen: where it clears a window of window_steps steps from s, none of the
// steps taken as matrix steps from s may touch at any stage.
template <class T>
void check_window_screen() {
  const int N = 256, K = k::window_steps;
  const auto table = rotorsweep::trig_table<T>::make(N, 3);
  auto t = [&](int n) { return table.data.data() + k::trig_offset(2 * n, 3); };
  long touching = 0, free_windows = 0, cleared = 0, wrong = 0;
  for_screen_cases(table, K, 54321,
                   [&](const k::state4<T>& s0, const k::lane_coeffs<T>& q, const k::linear_rk4<T>& l, int n) {
                     bool touch = false;
                     k::state4<T> s = s0;
                     for (int j = 0; j < K; ++j) {
                       touch |= stages_touch(s, q, t(n + j), t(n + j) + 9, t(n + j) + 18);
                       k::linear_update(s, l);
                     }
                     const bool clear = k::clear_of_ring_for_window<3>(
                         s0, q, l, table.data.data() + k::window_offset(n / K, N, 3), 3);
                     touching += touch;
                     free_windows += !touch;
                     cleared += clear;
                     if (touch && clear) ++wrong;
                   });
  EXPECT_EQ(wrong, 0) << touching << " touching windows";
  EXPECT_GT(touching, 500);
  EXPECT_GT(static_cast<double>(cleared), 0.85 * static_cast<double>(free_windows))
      << free_windows << " free windows";
}

}  // namespace

TEST(rk4, screen_never_clears_a_touching_step_double) { check_screen<double>(); }
TEST(rk4, screen_never_clears_a_touching_step_float) { check_screen<float>(); }
TEST(rk4, window_screen_never_clears_a_touching_window_double) { check_window_screen<double>(); }
TEST(rk4, window_screen_never_clears_a_touching_window_float) { check_window_screen<float>(); }
