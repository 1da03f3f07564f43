#include <gtest/gtest.h>

#include <cmath>

#include "rotorsweep/analysis.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"

namespace rs = rotorsweep;

namespace {
// Sections cycling through `period` distinct states, plus noise of amplitude `noise` (scaled).
std::vector<double> cycle(int period, int count, double noise = 0) {
  std::vector<double> s(4 * count);
  for (int i = 0; i < count; ++i)
    for (int c = 0; c < 4; ++c) {
      const double base = 0.001 * std::sin(1.0 + (i % period) * 2.1 + c);
      const double jitter = noise * std::sin(7.3 * i + 3.1 * c);
      s[4 * i + c] = (base + jitter) * (c < 2 ? 1.0 : 10.0);
    }
  return s;
}
}  // namespace

TEST(period, exact_on_synthetic_sequences) {
  const auto p = rs::resolve(rs::preset("paper"));
  rs::period_settings st;
  for (int per : {1, 2, 3, 5, 7, 16})
    EXPECT_EQ(rs::detect_period(cycle(per, 100).data(), 100, p, st), per) << per;
  // Noise below the tolerance keeps the period, above it loses it.
  EXPECT_EQ(rs::detect_period(cycle(3, 100, 1e-10).data(), 100, p, st), 3);
  EXPECT_EQ(rs::detect_period(cycle(3, 100, 1e-6).data(), 100, p, st), 0);
  // Longer than max_period, or than half the record: not periodic.
  st.max_period = 4;
  EXPECT_EQ(rs::detect_period(cycle(5, 100).data(), 100, p, st), 0);
  st.max_period = 32;
  EXPECT_EQ(rs::detect_period(cycle(7, 12).data(), 12, p, st), 0);
  // Quasi-periodic (irrational rotation) and non-finite: 0.
  std::vector<double> q(400);
  for (int i = 0; i < 100; ++i)
    for (int c = 0; c < 4; ++c) q[4 * i + c] = 0.001 * std::cos(i * 2.0 * M_PI * 0.6180339887 + c);
  EXPECT_EQ(rs::detect_period(q.data(), 100, p, st), 0);
  auto n = cycle(1, 100);
  n[17] = NAN;
  EXPECT_EQ(rs::detect_period(n.data(), 100, p, st), 0);
}

TEST(period, a_known_period_one_orbit) {
  // Omega = 0.37 of the reference case settles on a period-1 orbit with contact.
  rs::bifurcation_spec spec;
  spec.params = rs::preset("paper");
  spec.axis = rs::parse_axis("omega=0.37:0.37:1");
  spec.integ = {1024, 200, 20};
  auto be = rs::make_backend(rs::backend_named("auto"));
  const auto r = rs::run_bifurcation(spec, *be);
  EXPECT_GT(r.values[rs::observable::contact_fraction][0], 0.0);
  const auto per = rs::detect_periods(r.sections_data, r.sections, r.samples, r.starts, {});
  EXPECT_EQ(per[0], 1);
}
