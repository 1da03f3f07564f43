// Every backend test is written once and runs for each backend present.
#include <gtest/gtest.h>

#include <cmath>

#include "backend_fixture.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"
#include "section_difference.hpp"

namespace rs = rotorsweep;

namespace {

// The paper's equations in physical time, written independently of kernels/: hypot for the
// tip radius, Heaviside and sgn as printed, sin/cos of w t + 2 pi j / B at every stage.
struct physical_time_reference {
  rs::model_params p;
  void deriv(double t, const double* s, double* ds) const {
    const double w = p.spin();
    double fx = 0, fy = 0;
    for (int j = 0; j < p.blades; ++j) {
      const double ph = w * t + 2 * M_PI * j / p.blades;
      const double rx = s[0] + p.L * std::cos(ph), ry = s[1] + p.y0 + p.L * std::sin(ph);
      const double rho = std::hypot(rx, ry);
      if (rho <= p.R) continue;
      const double P = p.k1 * (rho - p.R);
      const double vx = s[2] - p.L * w * std::sin(ph), vy = s[3] + p.L * w * std::cos(ph);
      const double vt = (-ry * vx + rx * vy) / rho;
      const double sg = (vt > 0) - (vt < 0);
      fx += -P / rho * (rx - p.mu * sg * ry);
      fy += -P / rho * (p.mu * sg * rx + ry);
    }
    ds[0] = s[2];
    ds[1] = s[3];
    ds[2] = (fx - p.c * s[2] - p.k * s[0]) / p.m;
    ds[3] = (fy - p.c * s[3] - p.k * s[1]) / p.m;
  }
  // Sections after each revolution (N steps of h = 2 pi / (N w)).
  std::vector<double> sections(int N, int revs) const {
    const double h = 2 * M_PI / (N * p.spin());
    double s[4] = {0, 0, 0, 0}, k1[4], k2[4], k3[4], k4[4], tmp[4];
    std::vector<double> out;
    for (long n = 0; n < long(N) * revs; ++n) {
      const double t = n * h;
      deriv(t, s, k1);
      for (int i = 0; i < 4; ++i) tmp[i] = s[i] + 0.5 * h * k1[i];
      deriv(t + 0.5 * h, tmp, k2);
      for (int i = 0; i < 4; ++i) tmp[i] = s[i] + 0.5 * h * k2[i];
      deriv(t + 0.5 * h, tmp, k3);
      for (int i = 0; i < 4; ++i) tmp[i] = s[i] + h * k3[i];
      deriv(t + h, tmp, k4);
      for (int i = 0; i < 4; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      if ((n + 1) % N == 0) out.insert(out.end(), s, s + 4);
    }
    return out;
  }
};

rs::bifurcation_spec small_spec(const std::string& axis, int N, int transient, int sections) {
  rs::bifurcation_spec s;
  s.params = rs::preset("paper");
  s.axis = rs::parse_axis(axis);
  s.integ.steps_per_rev = N;
  s.integ.transient = transient;
  s.integ.sections = sections;
  return s;
}

// Largest difference of two section arrays in the scaled state (x/delta, v/(delta w_n)) of
// the paper's preset, relative to the largest scaled magnitude.
double scaled_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  return rotorsweep::testing::scaled_relative_difference(a, b, 0.01, 0.1);
}

}  // namespace

class backend_test : public rotorsweep::testing::backend_fixture {};

TEST_P(backend_test, phase_stepping_matches_physical_time_rk4) {
  auto be = make();
  // Periodic orbits with contact (at 0.5 the motion is chaotic and roundoff grows).
  for (double om : {0.25, 0.37, 0.42, 0.6}) {
    const int N = 1024, revs = 40;
    auto spec = small_spec("omega=" + std::to_string(om) + ":" + std::to_string(om) + ":1", N, 0, revs);
    spec.integ.contact_steps = rs::kernels::contact_steps::fixed;  // the reference takes plain steps
    const auto r = rs::run_bifurcation(spec, *be);
    physical_time_reference ref{r.samples[0]};
    const auto expect = ref.sections(N, revs);
    ASSERT_EQ(expect.size(), r.sections_data.size());
    EXPECT_LT(scaled_relative_difference(r.sections_data, expect), 1e-9) << "omega " << om;
    EXPECT_GT(r.values[rs::observable::contact_fraction][0], 0.0)
        << "the check must exercise contact at omega " << om;
  }
}

TEST_P(backend_test, continuation_equals_samples_run_one_after_another) {
  auto be = make();
  auto spec = small_spec("omega=0.5:0.7:4", 512, 5, 3);
  spec.continuation = true;
  const auto chained = rs::run_bifurcation(spec, *be);
  std::array<double, 4> state{0, 0, 0, 0};
  const auto values = spec.axis.values();
  for (std::size_t i = 0; i < values.size(); ++i) {
    auto one = small_spec("omega=0:0:1", 512, 5, 3);
    one.axis.from = one.axis.to = values[i];
    one.start.initial = state;
    const auto r = rs::run_bifurcation(one, *be);
    for (int k = 0; k < 3 * 4; ++k) EXPECT_EQ(r.sections_data[k], chained.sections_data[i * 12 + k]) << i;
    std::copy(r.sections_data.end() - 4, r.sections_data.end(), state.begin());
  }
}

TEST_P(backend_test, repeated_runs_and_thread_counts_give_identical_output) {
  auto spec = small_spec("omega=0.3:0.9:7", 256, 3, 4);
  spec.start.starts = 2;
  auto b1 = make(1);
  auto b2 = make(2);
  const auto a = rs::run_bifurcation(spec, *b1);
  const auto b = rs::run_bifurcation(spec, *b1);
  const auto c = rs::run_bifurcation(spec, *b2);
  EXPECT_EQ(a.sections_data, b.sections_data);
  EXPECT_EQ(a.sections_data, c.sections_data);
  EXPECT_EQ(a.values[rs::observable::max_force], c.values[rs::observable::max_force]);
}

TEST_P(backend_test, a_runaway_lane_is_flagged_and_poisons_no_other) {
  auto be = make();
  auto p = rs::resolve(rs::preset("paper"));
  p.omega = 0.6;
  auto bad = p;
  bad.c = -40;  // negative damping: grows without bound
  const int N = 256;
  const auto table = rs::trig_table<double>::make(N, 3);
  auto run = [&](const std::vector<rs::model_params>& ps) {
    rs::ensemble<double> e;
    e.resize(ps.size(), 30, N);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      e.set_params(i, ps[i]);
      e.set_state(i, {0.001, 0, 0, 0});
    }
    e.fill_padding();
    be->advance(e, table, {0, 30, 0});
    return e;
  };
  const auto mixed = run({p, bad, p});
  const auto clean = run({p, p});
  EXPECT_EQ(mixed.flag[0], 0);
  EXPECT_EQ(mixed.flag[1], 1);
  EXPECT_EQ(mixed.flag[2], 0);
  EXPECT_TRUE(std::isnan(mixed.section_data[(1 * 30 + 29) * 4]));
  for (int k = 0; k < 30 * 4; ++k) {
    EXPECT_EQ(mixed.section_data[k], clean.section_data[k]);
    EXPECT_EQ(mixed.section_data[2 * 30 * 4 + k], clean.section_data[30 * 4 + k]);
  }
}

// A lane's bits are its own whoever its neighbours are: among 63 rotors that touch the ring
// at other steps, and among 63 that never touch, a rotor that rubs gives the same sections
// and twin exponent to the bit (a GPU warp takes its threads' staged steps at other moments
// then; a SIMD batch blends the two paths per lane).
TEST_P(backend_test, a_lanes_bits_do_not_depend_on_which_neighbours_touch) {
  auto be = make();
  const int N = 256, revs = 12, lanes = 64, probe = 37;
  const auto table = rs::trig_table<double>::make(N, 3);
  auto paper = rs::resolve(rs::preset("paper"));
  auto run = [&](bool touching_neighbours, rs::kernels::lyapunov_mode mode) {
    rs::ensemble<double> e;
    e.resize(lanes, revs, N);
    for (int i = 0; i < lanes; ++i) {
      auto p = paper;
      p.omega = i == probe ? 0.62 : 0.3 + 0.6 * i / lanes;
      if (i != probe && !touching_neighbours) p.y0 = 0.5 * (p.R - p.L);  // well inside the clearance
      e.set_params(std::size_t(i), p);
      e.set_state(std::size_t(i), {i == probe || touching_neighbours ? 0.002 : 0.0, 0, 0, 0});
    }
    e.fill_padding();
    if (mode == rs::kernels::lyapunov_mode::twin) e.seed_twins(1e-9);
    be->advance(e, table, {0, revs, 0, mode, 1e-9});
    return e;
  };
  for (auto mode : {rs::kernels::lyapunov_mode::none, rs::kernels::lyapunov_mode::twin}) {
    const auto busy = run(true, mode), quiet = run(false, mode);
    EXPECT_GT(busy.contact_steps[probe], 0) << "the probe must rub";
    int busy_neighbours = 0, quiet_neighbours = 0;
    for (int i = 0; i < lanes; ++i) {
      if (i == probe) continue;
      busy_neighbours += busy.contact_steps[std::size_t(i)] > 0;
      quiet_neighbours += quiet.contact_steps[std::size_t(i)] > 0;
    }
    EXPECT_GT(busy_neighbours, 8);
    EXPECT_EQ(quiet_neighbours, 0);
    for (int k = 0; k < revs * 4; ++k)
      ASSERT_EQ(busy.section_data[std::size_t(probe * revs * 4 + k)],
                quiet.section_data[std::size_t(probe * revs * 4 + k)])
          << "mode " << int(mode) << " value " << k;
    EXPECT_EQ(busy.contact_steps[probe], quiet.contact_steps[probe]);
    EXPECT_EQ(busy.max_force_h[probe], quiet.max_force_h[probe]);
    if (mode == rs::kernels::lyapunov_mode::twin) {
      EXPECT_EQ(busy.log_sum[probe], quiet.log_sum[probe]);
    }
  }
}

TEST_P(backend_test, multi_start_keeps_start_zero_and_is_reproducible) {
  auto be = make();
  auto spec = small_spec("omega=0.4:0.8:3", 256, 2, 2);
  const auto single = rs::run_bifurcation(spec, *be);
  spec.start.starts = 3;
  const auto multi = rs::run_bifurcation(spec, *be);
  const auto again = rs::run_bifurcation(spec, *be);
  EXPECT_EQ(multi.initial_states, again.initial_states);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 2 * 4; ++k)
      EXPECT_EQ(single.sections_data[i * 8 + k], multi.sections_data[i * 3 * 8 + k]);
  spec.start.seed = 2;
  EXPECT_NE(rs::start_states(spec, multi.samples), multi.initial_states);
  for (std::size_t i = 0; i < multi.initial_states.size(); ++i) {
    const double box = (i % 4) < 2 ? 0.01 : 0.1;
    EXPECT_LE(std::fabs(multi.initial_states[i]), box * (1 + 1e-12));
  }
}

TEST_P(backend_test, agrees_with_scalar_double_on_periodic_orbits_over_100_revolutions) {
  auto be = make();
  auto ref = rs::make_backend(rs::backend_named("scalar"));
  auto spec = small_spec("omega=0.2:0.45:6", 4096, 0, 100);
  spec.axis.count = 1;
  for (double om : {0.25, 0.37, 0.42}) {
    spec.axis.from = spec.axis.to = om;
    const auto a = rs::run_bifurcation(spec, *be);
    const auto b = rs::run_bifurcation(spec, *ref);
    EXPECT_LT(scaled_relative_difference(a.sections_data, b.sections_data), 1e-12) << om;
    EXPECT_NEAR(a.values[rs::observable::max_force][0], b.values[rs::observable::max_force][0],
                1e-9 * b.values[rs::observable::max_force][0])
        << om;
    EXPECT_EQ(a.values[rs::observable::contact_fraction][0], b.values[rs::observable::contact_fraction][0])
        << om;
  }
}

TEST_P(backend_test, float_agrees_with_scalar_double_within_measured_bounds) {
  auto be = make();
  auto ref = rs::make_backend(rs::backend_named("scalar"));
  auto spec = small_spec("omega=0.25:0.25:1", 4096, 0, 100);
  const auto d = rs::run_bifurcation(spec, *ref);
  spec.prec = rs::precision::float32;
  const auto f = rs::run_bifurcation(spec, *be);
  const double rel = scaled_relative_difference(f.sections_data, d.sections_data);
  RecordProperty("float_vs_scalar_double", std::to_string(rel));
  EXPECT_LT(rel, 1e-4);
}

TEST_P(backend_test, padding_lanes_never_reach_outputs_for_odd_lane_counts) {
  auto be = make();
  auto ref = rs::make_backend(rs::backend_named("scalar"));
  for (int count : {1, 3, 17}) {
    auto spec = small_spec("omega=0.3:0.6:" + std::to_string(count), 256, 2, 3);
    const auto a = rs::run_bifurcation(spec, *be);
    const auto b = rs::run_bifurcation(spec, *ref);
    ASSERT_EQ(a.sections_data.size(), b.sections_data.size());
    EXPECT_LT(scaled_relative_difference(a.sections_data, b.sections_data), 1e-12) << count;
  }
}

namespace {
using method = rs::lyapunov_method;
rs::bifurcation_result lyapunov_run(rs::backend& be, const std::string& axis, int periods, method m,
                                    const std::vector<std::string>& sets) {
  auto spec = small_spec(axis, 512, 100, periods);
  for (const auto& a : sets) rs::apply_assignment(spec.params, a);
  spec.keep_sections = false;
  spec.lyapunov.enabled = true;
  spec.lyapunov.method = m;
  return rs::run_bifurcation(spec, be);
}
double mle_at(rs::backend& be, const std::string& axis, int periods, std::vector<std::string> sets = {}) {
  return lyapunov_run(be, axis, periods, method::twin, sets).values[rs::observable::mle][0];
}
}  // namespace

TEST_P(backend_test, twin_exponent_without_contact_is_minus_c_over_2m) {
  auto be = make();
  // y0 = 0: no blade reaches the ring, the rotor is a damped oscillator: lambda = -c/(2m).
  EXPECT_NEAR(mle_at(*be, "omega=0.5:0.5:1", 300, {"y0=0"}), -1.0, 2e-3);
  EXPECT_NEAR(mle_at(*be, "omega=0.8:0.8:1", 300, {"y0=0", "c=4", "m=2"}), -1.0, 2e-3);
  EXPECT_NEAR(mle_at(*be, "omega=0.3:0.3:1", 300, {"y0=0", "xi=0.05"}), -0.5, 2e-3);
}

// Each pixel's twin rides beside its base (in SIMD batches, in the same batch): for any
// pixel count, each pixel keeps its own exponent (-c/2m without contact, c varying per pixel)
// and agrees with the scalar reference, also where blades touch (periodic orbits).
TEST_P(backend_test, twin_exponents_stay_with_their_pixels_for_any_pixel_count) {
  auto be = make();
  auto ref = rs::make_backend(rs::backend_named("scalar"));
  for (int count : {1, 3, 5, 17}) {
    const auto a = lyapunov_run(*be, "c=1:3:" + std::to_string(count), 200, method::twin, {"y0=0"});
    const auto b = lyapunov_run(*ref, "c=1:3:" + std::to_string(count), 200, method::twin, {"y0=0"});
    ASSERT_EQ(a.values[rs::observable::mle].size(), static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
      const double c = count == 1 ? 1.0 : 1.0 + 2.0 * i / (count - 1);
      EXPECT_NEAR(a.values[rs::observable::mle][i], -c / 2, 2e-3) << count << " " << i;
      EXPECT_NEAR(a.values[rs::observable::mle][i], b.values[rs::observable::mle][i], 1e-9)
          << count << " " << i;
    }
    const auto pa = lyapunov_run(*be, "omega=0.36:0.38:" + std::to_string(count), 200, method::twin, {});
    const auto pb = lyapunov_run(*ref, "omega=0.36:0.38:" + std::to_string(count), 200, method::twin, {});
    for (int i = 0; i < count; ++i) {
      EXPECT_LT(pa.values[rs::observable::mle][i], -0.01) << count << " " << i;  // periodic
      EXPECT_NEAR(pa.values[rs::observable::mle][i], pb.values[rs::observable::mle][i], 1e-6)
          << count << " " << i;
    }
  }
}

TEST_P(backend_test, twin_exponent_negative_when_periodic_positive_when_chaotic_and_settles) {
  auto be = make();
  const double p1 = mle_at(*be, "omega=0.37:0.37:1", 200), p2 = mle_at(*be, "omega=0.37:0.37:1", 400),
               p3 = mle_at(*be, "omega=0.37:0.37:1", 800);
  EXPECT_LT(p3, -0.1);
  EXPECT_LT(std::fabs(p3 - p2), std::fabs(p2 - p1) + 1e-12);
  EXPECT_LT(std::fabs(p3 - p2), 1e-3);
  const double c1 = mle_at(*be, "omega=0.8:0.8:1", 2000), c2 = mle_at(*be, "omega=0.8:0.8:1", 4000);
  EXPECT_GT(c2, 0.3);
  EXPECT_LT(std::fabs(c2 - c1), 0.1);
}

TEST_P(backend_test, variational_spectrum_without_contact_is_minus_c_over_2m_four_times) {
  auto be = make();
  const auto r = lyapunov_run(*be, "omega=0.5:0.5:1", 300, method::variational, {"y0=0"});
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.spectrum[k], -1.0, 2e-3) << k;
  EXPECT_EQ(r.values[rs::observable::mle][0], r.spectrum[0]);
}

TEST_P(backend_test, variational_spectrum_sums_to_minus_2c_over_m_everywhere) {
  auto be = make();
  // Periodic, chaotic and strongly chaotic samples, two damping values.
  for (const char* c : {"c=2", "c=1"}) {
    const auto r = lyapunov_run(*be, "omega=0.37:0.9:3", 400, method::variational, {c});
    const double expect = -2.0 * (c[2] - '0');
    for (int i = 0; i < 3; ++i) {
      const double sum =
          r.spectrum[4 * i] + r.spectrum[4 * i + 1] + r.spectrum[4 * i + 2] + r.spectrum[4 * i + 3];
      EXPECT_NEAR(sum, expect, 5e-3) << c << " sample " << i;
      EXPECT_GE(r.spectrum[4 * i], r.spectrum[4 * i + 3]);
    }
  }
}

TEST_P(backend_test, twin_and_variational_agree_at_a_chaotic_point_and_are_negative_at_a_periodic_one) {
  auto be = make();
  const double tw =
      lyapunov_run(*be, "omega=0.7:0.7:1", 2000, method::twin, {}).values[rs::observable::mle][0];
  const double va =
      lyapunov_run(*be, "omega=0.7:0.7:1", 2000, method::variational, {}).values[rs::observable::mle][0];
  const double ta =
      lyapunov_run(*be, "omega=0.7:0.7:1", 2000, method::tangent, {}).values[rs::observable::mle][0];
  EXPECT_GT(tw, 0.3);
  EXPECT_NEAR(tw, va, 0.05);
  EXPECT_NEAR(ta, va, 0.05);  // chaos: the same exponent, not the same rounding
  for (auto m : {method::twin, method::variational, method::tangent})
    EXPECT_LT(lyapunov_run(*be, "omega=0.37:0.37:1", 400, m, {}).values[rs::observable::mle][0], -0.1)
        << rs::to_string(m);
}

TEST_P(backend_test, tangent_exponent_without_contact_is_minus_c_over_2m) {
  auto be = make();
  EXPECT_NEAR(
      lyapunov_run(*be, "omega=0.5:0.5:1", 300, method::tangent, {"y0=0"}).values[rs::observable::mle][0],
      -1.0, 2e-3);
  EXPECT_NEAR(lyapunov_run(*be, "omega=0.3:0.3:1", 300, method::tangent, {"y0=0", "xi=0.05"})
                  .values[rs::observable::mle][0],
              -0.5, 2e-3);
}

TEST_P(backend_test, one_tangent_vector_follows_the_first_of_four) {
  // No other vector enters the first one's evolution or norm, so the cheap mode is the
  // spectrum's first column: to the bit where the compiler contracts both the same way
  // (no FMA), to rounding otherwise. Periodic lanes in contact, so rounding stays small.
  auto be = make();
  auto p = rs::resolve(rs::preset("paper"));
  const int N = 256, revs = 60;
  const double omegas[3] = {0.3, 0.37, 0.6};
  const auto table = rs::trig_table<double>::make(N, 3);
  auto run = [&](rs::kernels::lyapunov_mode mode) {
    rs::ensemble<double> e;
    e.resize(3, revs, N);
    for (int i = 0; i < 3; ++i) {
      p.omega = omegas[i];
      e.set_params(i, p);
    }
    e.fill_padding();
    e.seed_tangents();
    be->advance(e, table, {0, revs, 0, mode});
    return e;
  };
  const auto four = run(rs::kernels::lyapunov_mode::variational);
  const auto one = run(rs::kernels::lyapunov_mode::tangent);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(four.contact_steps[i], 0.0) << i;
    EXPECT_LT(four.log_r[0][i], 0.0) << i;
    EXPECT_NEAR(one.log_r[0][i], four.log_r[0][i], 1e-9 * std::fabs(four.log_r[0][i])) << i;
    double norm = 0;
    for (int c = 0; c < 4; ++c) norm = std::max(norm, std::fabs(four.tangent[c][i]));
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(one.tangent[c][i], four.tangent[c][i], 1e-9 * norm) << i << "," << c;
  }
}

INSTANTIATE_TEST_SUITE_P(all, backend_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);

namespace {

// A backend that takes tables of at most 1000 values and advances nothing.
struct small_table_backend final : rs::backend {
  std::string name() const override { return "tiny"; }
  std::string instruction_set() const override { return "none"; }
  int threads() const override { return 1; }
  void advance(rs::ensemble<double>&, const rs::trig_table<double>&, const rs::advance_request&) override {}
  void advance(rs::ensemble<float>&, const rs::trig_table<float>&, const rs::advance_request&) override {}
  std::int64_t max_table_values() const override { return 1000; }
};

}  // namespace

TEST(check_table_fits, refuses_a_table_beyond_the_backends_limit_naming_the_options) {
  const small_table_backend tiny;
  EXPECT_NO_THROW(rs::check_table_fits(tiny, 16, 3));  // 540 values
  try {
    rs::check_table_fits(tiny, 64, 3);  // 1161 stage values alone
    FAIL() << "a 64-step table was taken";
  } catch (const rs::input_error& e) {
    // The library names the field; the CLI spells it as its flag.
    const std::string m = e.what(), flags = e.with_flags();
    for (const char* w : {"steps_per_rev 64", "3 blades", "tiny", "1000"})
      EXPECT_NE(m.find(w), std::string::npos) << w << " not in: " << m;
    EXPECT_NE(flags.find("--steps-per-rev 64"), std::string::npos) << flags;
    EXPECT_EQ(m.find("--"), std::string::npos) << m;
  }
  // The CPU backends take any table the options allow.
  const auto cpu = rs::make_backend(rs::backend_named("scalar", 1));
  EXPECT_NO_THROW(rs::check_table_fits(*cpu, 1 << 24, 64));
}
