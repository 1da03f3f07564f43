// The trig table's screen entries (per step and per window of steps) against the exact stage
// trigonometry: midpoint values as stored, spreads at least the true ones (rounded up), the
// least 1 - sin of the step or window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"

namespace k = rotorsweep::kernels;

namespace {

// Entry sc covers `steps` steps from phase 2 n0: 2 steps + 1 stage phases.
template <class T>
void check_entry(const T* sc, int n0, int steps, int N, int B) {
  const int P = 2 * steps + 1;
  long double e[3];
  long double cs = 0, ss = 0;
  for (int j = 0; j < B; ++j) {
    long double mid[3];
    k::blade_trig_entry(2 * n0 + steps, N, j, B, mid);
    EXPECT_EQ(sc[3 * j + 0], static_cast<T>(mid[0])) << n0 << " " << j;
    EXPECT_EQ(sc[3 * j + 1], static_cast<T>(mid[1])) << n0 << " " << j;
    T least = static_cast<T>(mid[2]);
    for (int s = 0; s < P; ++s) {
      k::blade_trig_entry(2 * n0 + s, N, j, B, e);
      least = std::min(least, static_cast<T>(e[2]));
      // Against the stored (rounded) entries, which are what the exact test reads.
      cs = std::max(cs, std::fabs(static_cast<long double>(static_cast<T>(e[0])) - static_cast<T>(mid[0])));
      ss = std::max(ss, std::fabs(static_cast<long double>(static_cast<T>(e[1])) - static_cast<T>(mid[1])));
    }
    EXPECT_EQ(sc[3 * j + 2], least) << n0 << " " << j;
  }
  EXPECT_GE(static_cast<long double>(sc[3 * B]), cs) << n0;
  EXPECT_GE(static_cast<long double>(sc[3 * B + 1]), ss) << n0;
  // and not loose: within one rounding of the entry's phase spread (h = 2 pi / N per step)
  EXPECT_LE(static_cast<long double>(sc[3 * B]), steps * 3.1416L / N * 1.0001L) << n0;
}

template <class T>
void check_screen_table(int N, int B) {
  const auto t = rotorsweep::trig_table<T>::make(N, B);
  const int W = N / k::window_steps;
  ASSERT_EQ(t.data.size(), static_cast<std::size_t>(k::window_offset(W, N, B)));
  for (int n = 0; n < N; ++n) check_entry(t.data.data() + k::screen_offset(n, N, B), n, 1, N, B);
  // Every entry starts at a multiple of screen_align scalars (a GPU reads it in 16-byte
  // pieces) and its padding is zero.
  const int used = 3 * B + 2;
  for (int e = 0; e < N + W; ++e) {
    const auto o = k::screen_offset(e, N, B);
    ASSERT_EQ(o % k::screen_align, 0) << e;
    for (int i = used; i < k::screen_stride(B); ++i) ASSERT_EQ(t.data[std::size_t(o + i)], T(0)) << e;
  }
  ASSERT_LE(k::trig_offset(2 * N + 1, B), k::screen_offset(0, N, B));
  ASSERT_LT(k::screen_offset(0, N, B) - k::trig_offset(2 * N + 1, B), k::screen_align);
  for (int w = 0; w < W; ++w)
    check_entry(t.data.data() + k::window_offset(w, N, B), w * k::window_steps, k::window_steps, N, B);
}

}  // namespace

TEST(trig_table, screen_entries_bound_the_stage_trigonometry) {
  check_screen_table<double>(64, 3);
  check_screen_table<double>(256, 5);
  check_screen_table<float>(64, 3);
  check_screen_table<float>(1024, 3);
  check_screen_table<double>(70, 3);  // N mod 4 = 2: two steps without a window
}

TEST(trig_table, table_values_counts_every_scalar_the_table_holds) {
  // N = 16, 3 blades by hand: 33 stage phases x 9 = 297, padded to 300; 16 step screens and
  // 4 window screens of 3 x 3 + 2 = 11 scalars, padded to 12.
  EXPECT_EQ(k::table_values(16, 3), 300 + 16 * 12 + 4 * 12);
  for (auto [N, B] : {std::pair{4, 1}, {7, 3}, {70, 3}, {256, 5}, {1001, 64}})
    EXPECT_EQ(static_cast<std::size_t>(k::table_values(N, B)),
              rotorsweep::trig_table<float>::make(N, B).data.size())
        << N << " steps, " << B << " blades";
  // The largest job the options allow, in 64 bits: 2^24 steps, 64 blades.
  const std::int64_t N = 1 << 24;
  EXPECT_EQ(k::table_values(1 << 24, 64), (2 * N + 1) * 192 + N * 196 + N / 4 * 196);
}
