// The throughput table's ensembles and timed revolutions, run for each backend present.
#include <gtest/gtest.h>

#include <cmath>

#include "../runtime/backend_fixture.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/throughput.hpp"

namespace rs = rotorsweep;
using rs::kernels::lyapunov_mode;

namespace {

class throughput_test : public rotorsweep::testing::backend_fixture {};

// A timed row in a Lyapunov mode must really carry its twins or tangents: their logarithmic
// sums move, and only theirs.
TEST_P(throughput_test, timed_revolutions_carry_the_lyapunov_mode) {
  constexpr int N = 128;
  const auto table = rs::trig_table<double>::make(N, 3);
  const auto settled = rs::reference_ensemble<double>(64, N, 5);
  for (auto mode :
       {lyapunov_mode::none, lyapunov_mode::twin, lyapunov_mode::variational, lyapunov_mode::tangent}) {
    SCOPED_TRACE(rs::bench_mode_name(mode));
    auto be = make(1);
    auto e = settled;
    const double rate = rs::time_revolutions(*be, e, table, 2, nullptr, mode);
    EXPECT_TRUE(std::isfinite(rate) && rate > 0);
    const int V = rs::kernels::tangents_of(mode);
    for (std::size_t i = 0; i < e.lanes; ++i) {
      ASSERT_EQ(e.flag[i], 0) << "lane " << i;
      EXPECT_EQ(e.log_sum[i] != 0.0, mode == lyapunov_mode::twin) << "lane " << i;
      for (int v = 0; v < 4; ++v) EXPECT_EQ(e.log_r[v][i] != 0.0, v < V) << "lane " << i << " tangent " << v;
    }
  }
}

TEST(throughput, mode_names_round_trip_and_an_unknown_one_is_an_input_error) {
  for (auto mode :
       {lyapunov_mode::none, lyapunov_mode::twin, lyapunov_mode::variational, lyapunov_mode::tangent})
    EXPECT_EQ(rs::parse_bench_mode(rs::bench_mode_name(mode)), mode);
  EXPECT_EQ(rs::bench_mode_name(lyapunov_mode::none), "plain");
  EXPECT_THROW(rs::parse_bench_mode("lyapunov"), rs::input_error);
}

TEST(throughput, the_table_has_one_row_per_backend_precision_mode_and_thread_count) {
  const auto rows = rs::throughput_table({32}, 64, 1, {rs::precision::float32}, false, {"scalar"},
                                         {lyapunov_mode::none, lyapunov_mode::tangent});
  const std::size_t threads = rs::resolve_threads(0) > 1 ? 2 : 1;
  ASSERT_EQ(rows.size(), 2 * threads);
  EXPECT_EQ(rows.front().mode, "plain");
  EXPECT_EQ(rows.back().mode, "tangent");
  for (const auto& r : rows) {
    EXPECT_EQ(r.backend, "scalar");
    EXPECT_EQ(r.precision, "float");
    EXPECT_DOUBLE_EQ(r.speedup_vs_scalar, 1.0);
  }
  const auto json = rs::table_json(rows, 64, 1);
  EXPECT_NE(json.find("\"mode\": \"tangent\""), std::string::npos);
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(all, throughput_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);
