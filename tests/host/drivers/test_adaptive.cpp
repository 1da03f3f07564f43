// Adaptive maps on every backend: a settled lane's Floquet exponents against finite
// differences of its return map, no settling on chaotic or quasi-periodic lanes (their
// results those of the full-length run, to the bit), and the same bytes whatever the pool's
// size (refills) or the thread count.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "../runtime/backend_fixture.hpp"
#include "rotorsweep/analysis.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/models.hpp"

namespace rs = rotorsweep;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto d =
      fs::temp_directory_path() / ("rotorsweep_adaptive_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The maps' job (twin, 100 + 1000 revolutions) on a grid, N steps a revolution.
rs::map_spec rotor_map(const std::string& x, const std::string& y, int N, bool adaptive) {
  rs::map_spec s;
  s.params = rs::preset("paper");
  s.x = rs::parse_axis(x);
  s.y = rs::parse_axis(y);
  s.integ.steps_per_rev = N;
  s.integ.transient = 100;
  s.integ.sections = 1000;
  s.observables = rs::parse_observables("mle,period,amplitude,max_force,contact_fraction,flag");
  s.lyapunov.enabled = true;
  s.adaptive.enabled = adaptive;
  return s;
}

rs::map_outcome run(const rs::map_spec& s, rs::backend& be, const std::string& name, std::size_t pool = 0) {
  rs::map_run_options o;
  o.batch_lanes = pool;
  auto out = rs::run_map(s, be, scratch(name).string(), o);
  EXPECT_EQ(out.status, rs::map_status::complete);
  return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expect_same_values(const rs::map_result& a, const rs::map_result& b) {
  for (const auto& o : rs::observable_table()) {
    if (!a.values[o.id].empty()) {
      EXPECT_TRUE(same_bits(a.values[o.id], b.values[o.id])) << rs::to_string(o.id);
    }
  }
  EXPECT_TRUE(same_bits(a.spectrum, b.spectrum));
}

// The monodromy matrix of p revolutions by central differences of the return map, in the
// scaled state, about the orbit point s: plain revolutions of perturbed copies only.
std::array<double, 16> return_map_jacobian(rs::backend& be, const rs::model_params& p, int N,
                                           const std::array<double, 4>& s, int period) {
  const auto scale = rs::section_scale(p);
  const double h = 1e-6 * std::max({std::fabs(s[0]) / scale[0], std::fabs(s[1]) / scale[1], 1e-12});
  rs::ensemble<double> e;
  e.configure(p);
  e.resize(8, 0, N);
  for (int k = 0; k < 8; ++k) {
    e.set_params(k, p);
    auto st = s;
    st[k / 2] += (k % 2 ? -h : h) * scale[k / 2];
    e.set_state(k, st);
  }
  e.fill_padding();
  be.advance(e, rs::trig_table<double>::make(N, p.blades), rs::advance_request{0, period, 1 << 30});
  std::array<double, 16> m{};
  for (int c = 0; c < 4; ++c) {
    const auto a = e.state(2 * c), b = e.state(2 * c + 1);
    for (int r = 0; r < 4; ++r) m[c * 4 + r] = (a[r] - b[r]) / (2 * h * scale[r]);
  }
  return m;
}

class adaptive_test : public rs::testing::backend_fixture {
 protected:
  // Runs `on` (adaptive) and the same job off; expects no lane to settle and the same bytes.
  // Returns the full-length run's result.
  rs::map_result expect_never_settles(const rs::map_spec& on, const std::string& name) {
    auto be = make();
    auto off = on;
    off.adaptive.enabled = false;
    const auto a = run(on, *be, name + "_on"), b = run(off, *be, name + "_off");
    EXPECT_EQ(a.lanes_settled, 0);
    expect_same_values(a.result, b.result);
    return b.result;
  }
};

TEST_P(adaptive_test, floquet_exponents_match_finite_differences_of_the_return_map) {
  auto be = make();
  // Two rubbing period-1 orbits of the maps' job (y0 at the top of its range).
  for (const std::string omega : {"0.3774193548", "0.6096774194"}) {
    SCOPED_TRACE("omega " + omega);
    auto s = rotor_map("omega=" + omega + ":" + omega + ":1", "y0=0.0100002:0.0100002:1", 512, true);
    s.lyapunov.method = rs::lyapunov_method::variational;
    const auto o = run(s, *be, "floquet");
    ASSERT_EQ(o.lanes_settled, 1);
    const int per = int(o.result.values[rs::observable::period][0]);
    ASSERT_GE(per, 1);
    // The orbit point, independently: the same lane run long past its settling.
    auto ps = s.params;
    rs::set_param(ps, "omega", std::stod(omega));
    rs::set_param(ps, "y0", 0.0100002);
    const auto p = rs::resolve(ps);
    rs::ensemble<double> e;
    e.configure(p);
    e.resize(1, 0, 512);
    e.set_params(0, p);
    e.set_state(0, {0, 0, 0, 0});
    e.fill_padding();
    const auto table = rs::trig_table<double>::make(512, p.blades);
    be->advance(e, table, rs::advance_request{0, 600, 1 << 30});
    const auto m = return_map_jacobian(*be, p, 512, e.state(0), per);
    double fd[4];
    rs::floquet_exponents(m.data(), 4, rs::recorded_time(p, per), fd);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(o.result.spectrum[k], fd[k], 2e-4 * std::fabs(fd[k]) + 1e-6) << k;
    EXPECT_NEAR(o.result.values[rs::observable::mle][0], fd[0], 2e-4 * std::fabs(fd[0]) + 1e-6);
  }
}

TEST_P(adaptive_test, chaotic_lanes_never_settle_and_keep_their_full_length_bytes) {
  // Omega 0.74 from rest (the reference case's chaos) and a strip beyond it.
  const auto full =
      expect_never_settles(rotor_map("omega=0.74:0.9:6", "y0=0.0100002:0.0100002:1", 512, true), "chaos");
  for (double l : full.values[rs::observable::mle]) EXPECT_GT(l, 0.05);
}

TEST_P(adaptive_test, quasi_periodic_lanes_never_settle) {
  // Undamped linear oscillator forced off resonance: the sections turn on a circle by 2 pi /
  // omega each period, an irrational rotation.
  rs::map_spec s;
  s.params = rs::model_preset("duffing");
  for (auto [k, v] : {std::pair{"delta", 0.0}, {"alpha", 1.0}, {"beta", 0.0}, {"gamma", 0.3}})
    rs::set_param(s.params, k, v);
  const int model = s.params.base.model;
  s.x = rs::parse_axis("omega=1.4142135623:1.7320508075:3", model);
  s.y = rs::parse_axis("gamma=0.2:0.3:2", model);
  s.integ = {64, 50, 200, {}};
  s.start.initial = rs::model_named("duffing").initial;
  s.observables = rs::parse_observables("mle,period");
  s.lyapunov.enabled = true;
  s.adaptive.enabled = true;
  const auto full = expect_never_settles(s, "qp");
  for (double p : full.values[rs::observable::period]) EXPECT_EQ(p, 0);
}

TEST_P(adaptive_test, refills_threads_and_pool_sizes_give_the_same_bytes) {
  // Periodic and chaotic pixels together; a pool of 32 lanes refills many times, one of
  // every lane never does.
  for (const auto method : {rs::lyapunov_method::twin, rs::lyapunov_method::variational}) {
    SCOPED_TRACE(rs::to_string(method));
    auto s = rotor_map("omega=0.5:0.8:8", "y0=0.0100001:0.0100002:6", 256, true);
    s.integ.transient = 50;
    s.integ.sections = 200;
    s.lyapunov.method = method;
    auto all = make(0), one = make(1);
    const auto a = run(s, *all, "pool_all"), b = run(s, *one, "pool_32", 32);
    EXPECT_GT(a.lanes_settled, 0);
    EXPECT_LT(a.lanes_settled, 48);
    EXPECT_EQ(a.lanes_settled, b.lanes_settled);
    expect_same_values(a.result, b.result);
  }
}

TEST_P(adaptive_test, settled_lanes_agree_with_the_full_length_run) {
  auto be = make();
  auto on = rotor_map("omega=0.3:0.7:6", "y0=0.0100001:0.0100002:3", 256, true);
  on.lyapunov.method = rs::lyapunov_method::tangent;
  auto off = on;
  off.adaptive.enabled = false;
  const auto a = run(on, *be, "agree_on"), b = run(off, *be, "agree_off");
  EXPECT_GT(a.lanes_settled, 0);
  const auto& pa = a.result.values[rs::observable::period];
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i], b.result.values[rs::observable::period][i]) << i;
    // The tangent method's 1000-revolution average converges to the Floquet exponent.
    EXPECT_NEAR(a.result.values[rs::observable::mle][i], b.result.values[rs::observable::mle][i], 2e-3) << i;
    EXPECT_NEAR(a.result.values[rs::observable::contact_fraction][i],
                b.result.values[rs::observable::contact_fraction][i], 1e-3)
        << i;
  }
}

INSTANTIATE_TEST_SUITE_P(all, adaptive_test, ::testing::ValuesIn(rs::backend_variants()),
                         rs::testing::variant_label);

TEST(settled_period, needs_every_pair_of_the_window_and_is_relative_to_the_orbit) {
  rs::model_params p = rs::resolve(rs::preset("paper"));
  const auto scale = rs::section_scale(p);
  rs::adaptive_settings a;
  std::vector<double> sec;
  // A period-2 orbit of size 1e-7 (scaled): settles at 2, not at 1; a change of one section
  // by 1e-10 of the orbit's size is within the tolerance, by 1e-8 it is not.
  for (int i = 0; i < 24; ++i)
    for (int c = 0; c < 4; ++c) sec.push_back((i % 2 ? 1e-7 : -0.5e-7) * scale[c]);
  EXPECT_EQ(rs::settled_period(sec.data(), 24, p, a), 2);
  sec[4 * 20] += 1e-17 * scale[0];
  EXPECT_EQ(rs::settled_period(sec.data(), 24, p, a), 2);
  sec[4 * 20] += 1e-15 * scale[0];
  EXPECT_EQ(rs::settled_period(sec.data(), 24, p, a), 0);
  sec[4 * 20] = std::nan("");
  EXPECT_EQ(rs::settled_period(sec.data(), 24, p, a), 0);
}

TEST(floquet_exponents, of_a_rotation_and_a_diagonal_matrix) {
  // A rotation by 0.3 rad scaled by 0.5: a complex pair of modulus 0.5; and diag(2, 0.25).
  const double c = 0.5 * std::cos(0.3), s = 0.5 * std::sin(0.3);
  const double m[16] = {c, s, 0, 0, -s, c, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0.25};
  double ex[4];
  rs::floquet_exponents(m, 4, 2.0, ex);
  EXPECT_NEAR(ex[0], std::log(2.0) / 2, 1e-14);
  EXPECT_NEAR(ex[1], std::log(0.5) / 2, 1e-14);
  EXPECT_NEAR(ex[2], std::log(0.5) / 2, 1e-14);
  EXPECT_NEAR(ex[3], std::log(0.25) / 2, 1e-14);
}

}  // namespace
