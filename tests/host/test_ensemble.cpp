// The trig table's screen entries against the exact stage trigonometry: midpoint values as
// stored, spreads at least the true ones (rounded up), the least 1 - sin of the step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/trig.hpp"

namespace k = rotorsweep::kernels;

namespace {

template <class T>
void check_screen_table(int N, int B) {
  const auto t = rotorsweep::trig_table<T>::make(N, B);
  ASSERT_EQ(t.data.size(), static_cast<std::size_t>(k::screen_offset(N, N, B)));
  long double e[3][3];
  for (int n = 0; n < N; ++n) {
    const T* sc = t.data.data() + k::screen_offset(n, N, B);
    long double cs = 0, ss = 0;
    for (int j = 0; j < B; ++j) {
      for (int s = 0; s < 3; ++s) k::blade_trig_entry(2 * n + s, N, j, B, e[s]);
      EXPECT_EQ(sc[3 * j + 0], static_cast<T>(e[1][0])) << n << " " << j;
      EXPECT_EQ(sc[3 * j + 1], static_cast<T>(e[1][1])) << n << " " << j;
      EXPECT_EQ(sc[3 * j + 2],
                std::min({static_cast<T>(e[0][2]), static_cast<T>(e[1][2]), static_cast<T>(e[2][2])}));
      for (int s : {0, 2}) {
        // Against the stored (rounded) entries, which are what the exact test reads.
        cs = std::max(cs,
                      std::fabs(static_cast<long double>(static_cast<T>(e[s][0])) - static_cast<T>(e[1][0])));
        ss = std::max(ss,
                      std::fabs(static_cast<long double>(static_cast<T>(e[s][1])) - static_cast<T>(e[1][1])));
      }
    }
    EXPECT_GE(static_cast<long double>(sc[3 * B]), cs) << n;
    EXPECT_GE(static_cast<long double>(sc[3 * B + 1]), ss) << n;
    // and not loose: within one rounding of the step's phase spread (h = 2 pi / N)
    EXPECT_LE(static_cast<long double>(sc[3 * B]), 3.1416L / N * 1.0001L) << n;
  }
}

}  // namespace

TEST(trig_table, screen_entries_bound_the_stage_trigonometry) {
  check_screen_table<double>(64, 3);
  check_screen_table<double>(256, 5);
  check_screen_table<float>(64, 3);
  check_screen_table<float>(1024, 3);
}
