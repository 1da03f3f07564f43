// The CUDA backend's launch plan, pure host arithmetic: no GPU needed.
#include <gtest/gtest.h>

#include "launch_plan.hpp"

namespace cu = rotorsweep::cuda;
using rotorsweep::gpu_launch_options;
using rotorsweep::kernels::lyapunov_mode;

namespace {
constexpr std::size_t h100_wave = 2048 * 132;
}

TEST(launch_plan, a_million_lanes_go_in_eight_pieces_of_launches_of_four_revolutions) {
  const auto p = cu::plan_launches(1 << 20, 1 << 20, h100_wave, lyapunov_mode::none, 10, {});
  EXPECT_TRUE(p.single);
  EXPECT_TRUE(p.pieced);
  EXPECT_EQ(p.parts, 8u);
  EXPECT_EQ(p.part % 32, 0u);
  EXPECT_TRUE(p.own_streams);
  EXPECT_EQ(p.launch_revs, 4);
  std::size_t covered = 0;
  for (std::size_t i = 0; i < p.parts; ++i) covered += p.part_size(i);
  EXPECT_EQ(covered, std::size_t(1) << 20);
}

TEST(launch_plan, pieces_are_at_least_half_a_wave_and_twins_count_twice) {
  const auto plain = cu::plan_launches(300000, 300000, h100_wave, lyapunov_mode::none, 10, {});
  EXPECT_EQ(plain.part, (h100_wave / 2 + 31) / 32 * 32);
  EXPECT_EQ(plain.parts, 3u);
  const auto twin = cu::plan_launches(300000, 300000, h100_wave, lyapunov_mode::twin, 10, {});
  EXPECT_EQ(twin.part, (h100_wave / 4 + 31) / 32 * 32);
  // The exponents' launches take a call's revolutions at once.
  EXPECT_EQ(twin.launch_revs, 10);
}

TEST(launch_plan, small_calls_go_whole_and_options_turn_pieces_off) {
  const auto small = cu::plan_launches(4096, 4096, h100_wave, lyapunov_mode::none, 10, {});
  EXPECT_FALSE(small.pieced);
  EXPECT_EQ(small.parts, 1u);
  EXPECT_EQ(small.launch_revs, 10);
  gpu_launch_options whole;
  whole.max_pieces = 0;
  EXPECT_FALSE(cu::plan_launches(1 << 22, 1 << 22, h100_wave, lyapunov_mode::none, 10, whole).pieced);
  gpu_launch_options two_streams;
  two_streams.piece_streams = false;
  EXPECT_FALSE(
      cu::plan_launches(1 << 22, 1 << 22, h100_wave, lyapunov_mode::none, 10, two_streams).own_streams);
}

TEST(launch_plan, chunks_that_do_not_fit_take_turns_in_whole_warps) {
  EXPECT_EQ(cu::chunk_for_memory(1000, 5000), 1000u);
  EXPECT_EQ(cu::chunk_for_memory(1000, 700), 320u);
  EXPECT_EQ(cu::chunk_for_memory(1000, 10), 32u);
  const auto p = cu::plan_launches(1000, 320, h100_wave, lyapunov_mode::none, 3, {});
  EXPECT_FALSE(p.single);
  EXPECT_EQ(p.parts, 4u);
  EXPECT_EQ(p.part_size(3), 40u);
}

TEST(launch_plan, gpu_ranges_are_whole_warps_that_cover_every_lane) {
  for (std::size_t G : {1, 2, 3, 8}) {
    std::size_t next = 0;
    for (std::size_t g = 0; g < G; ++g) {
      const auto [b, e] = cu::gpu_range(4160, g, G);
      EXPECT_EQ(b, next);
      EXPECT_EQ(b % 32, 0u);
      next = e;
    }
    EXPECT_EQ(next, 4160u);
  }
}

TEST(launch_plan, the_first_piece_has_the_highest_priority_and_the_last_three_share_the_lowest) {
  EXPECT_EQ(cu::piece_rank(0, 8), 0);
  EXPECT_EQ(cu::piece_rank(4, 8), 4);
  EXPECT_EQ(cu::piece_rank(5, 8), 5);
  EXPECT_EQ(cu::piece_rank(6, 8), 5);
  EXPECT_EQ(cu::piece_rank(7, 8), 5);
}
