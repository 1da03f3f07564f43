// Lyapunov exponents in float: the twin is refused (it cannot be both resolved and linear in
// float); the tangent method gives double's twin exponent, periodic and chaotic.
#include <gtest/gtest.h>

#include <string>

#include "backend_fixture.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/error.hpp"

namespace rs = rotorsweep;

namespace {

rs::bifurcation_spec exponent_spec(double omega, int periods, rs::lyapunov_method m, rs::precision prec) {
  rs::bifurcation_spec s;
  s.params = rs::preset("paper");
  s.axis = rs::parse_axis("omega=" + std::to_string(omega) + ":" + std::to_string(omega) + ":1");
  s.integ.steps_per_rev = 1024;
  s.integ.transient = 100;
  s.integ.sections = periods;
  s.keep_sections = false;
  s.lyapunov.enabled = true;
  s.lyapunov.method = m;
  s.prec = prec;
  return s;
}

}  // namespace

class float_exponent_test : public rotorsweep::testing::backend_fixture {};

TEST_P(float_exponent_test, a_float_twin_is_refused_naming_the_methods_that_work) {
  auto be = make();
  try {
    rs::run_bifurcation(exponent_spec(0.5, 10, rs::lyapunov_method::twin, rs::precision::float32), *be);
    FAIL() << "a float twin ran";
  } catch (const rs::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("tangent"), std::string::npos) << e.what();
  }
}

TEST_P(float_exponent_test, float_tangent_gives_the_double_twins_exponent_periodic_and_chaotic) {
  auto be = make();
  auto mle = [&](double omega, int periods, rs::lyapunov_method m, rs::precision prec) {
    return rs::run_bifurcation(exponent_spec(omega, periods, m, prec), *be).values[rs::observable::mle][0];
  };
  // Omega = 0.40: a periodic orbit (about -0.60); 0.74: chaos (about +1.04). On the periodic orbit the
  // float tangent is double's to rounding, and both are the twin's up to its own start-up.
  const double periodic = mle(0.4, 1000, rs::lyapunov_method::twin, rs::precision::float64);
  EXPECT_LT(periodic, -0.3);
  const double tangent = mle(0.4, 1000, rs::lyapunov_method::tangent, rs::precision::float32);
  EXPECT_NEAR(tangent, mle(0.4, 1000, rs::lyapunov_method::tangent, rs::precision::float64), 5e-4);
  EXPECT_NEAR(tangent, periodic, 2e-3);
  const double chaotic = mle(0.74, 3000, rs::lyapunov_method::twin, rs::precision::float64);
  EXPECT_GT(chaotic, 0.9);
  // On chaos the float orbit is another orbit: a 3000-revolution average of it spreads by
  // about 1.3 % over starts (measured, 8 starts), and the GPU's double twin came out 7 %
  // above its float tangent; 10 % tells a working float tangent from a collapsed one (0).
  EXPECT_NEAR(mle(0.74, 3000, rs::lyapunov_method::tangent, rs::precision::float32), chaotic, 0.1 * chaotic);
}

INSTANTIATE_TEST_SUITE_P(all, float_exponent_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);
