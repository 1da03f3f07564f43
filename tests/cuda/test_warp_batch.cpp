// The batched warp (kernels/warp_batch.hpp) emulated on the CPU against lone lanes: every
// thread of a warp whose threads drift to different steps and take the stages in batches must
// end each revolution with the bits of the same trajectory run alone, whatever the schedule.
#include <gtest/gtest.h>

#include <algorithm>

#include "rubbing_lanes.hpp"

namespace {

using namespace rotorsweep_test;

template <int Blades, int Window>
void check_schedules(int blades, int lanes = 32) {
  const warp_case c(blades, lanes);
  const auto ref = c.alone<Blades, Window>();
  ASSERT_TRUE(rubs_in_a_mix(ref)) << "the case must rub in many lanes and leave many free";
  for (const cu::batch_schedule b :
       {cu::tuning.batch, cu::batch_schedule{8, 4, 4}, cu::batch_schedule{1, 0, 1},
        cu::batch_schedule{32, 1 << 20, 1}, cu::batch_schedule{12, 16, 2}}) {
    SCOPED_TRACE(testing::Message() << "batch " << b.batch << " wait " << b.wait << " run " << b.run);
    const auto e = c.in_a_warp<Blades, Window>(b);
    EXPECT_GT(e.stage_steps, 0);
    // The threads really were at different steps: some batches left out threads still in
    // the revolution (in lockstep none would), except where a batch waits for every thread.
    if (b.batch >= c.lanes && b.wait >= c.N)
      EXPECT_EQ(e.partial_batches, 0);
    else
      EXPECT_GT(e.partial_batches, 0);
    for (int i = 0; i < c.lanes; ++i)
      for (std::size_t v = 0; v < ref[std::size_t(i)].values.size(); ++v)
        ASSERT_TRUE(same_bits(ref[std::size_t(i)].values[v], e.lanes[std::size_t(i)].values[v]))
            << "lane " << i << " revolution " << v / 7 << " value " << v % 7 << ": "
            << ref[std::size_t(i)].values[v] << " alone, " << e.lanes[std::size_t(i)].values[v]
            << " in the warp";
  }
}

// Revolutions back to back (the GPU's plain kernels): every lane's sections carry the bits of
// the same lane run alone, although lanes are revolutions apart at times; also where the
// warp's threads take lanes from a queue (fewer threads than lanes).
template <int Blades, int Window>
void check_back_to_back(int blades, int lanes = 32, int threads = 32) {
  const warp_case c(blades, lanes);
  const auto ref = c.alone<Blades, Window>();
  ASSERT_TRUE(rubs_in_a_mix(ref));
  for (const cu::batch_schedule b :
       {cu::tuning.batch, cu::batch_schedule{1, 0, 1}, cu::batch_schedule{32, 1 << 20, 1}}) {
    SCOPED_TRACE(testing::Message() << "batch " << b.batch << " wait " << b.wait << " run " << b.run);
    long long ahead = 0;
    const auto e = c.back_to_back<Blades, Window>(b, ahead, std::min(threads, lanes));
    EXPECT_GT(ahead, 0) << "no lane ever got a revolution ahead of another";
    for (int i = 0; i < c.lanes; ++i) {
      ASSERT_EQ(e.lanes[std::size_t(i)].values.size(), ref[std::size_t(i)].values.size()) << "lane " << i;
      for (std::size_t v = 0; v < ref[std::size_t(i)].values.size(); ++v)
        ASSERT_TRUE(same_bits(ref[std::size_t(i)].values[v], e.lanes[std::size_t(i)].values[v]))
            << "lane " << i << " revolution " << v / 7 << " value " << v % 7 << ": "
            << ref[std::size_t(i)].values[v] << " alone, " << e.lanes[std::size_t(i)].values[v]
            << " in the warp";
    }
  }
}

}  // namespace

TEST(warp_batch, emulated_warp_over_revolutions_back_to_back_keeps_every_lanes_bits) {
  check_back_to_back<3, k::window_steps>(3);
}

TEST(warp_batch, emulated_partial_warp_over_revolutions_back_to_back_keeps_every_lanes_bits) {
  check_back_to_back<0, k::window_steps>(4, 19);
}

TEST(warp_batch, emulated_warp_taking_lanes_from_a_queue_keeps_every_lanes_bits) {
  check_back_to_back<3, k::window_steps>(3, 32, 7);
}

TEST(warp_batch, emulated_warp_keeps_every_lanes_bits) { check_schedules<3, k::window_steps>(3); }

TEST(warp_batch, emulated_warp_keeps_every_lanes_bits_with_one_screen_per_step) { check_schedules<3, 1>(3); }

TEST(warp_batch, emulated_warp_keeps_every_lanes_bits_with_a_runtime_blade_count) {
  check_schedules<0, k::window_steps>(4);
}

TEST(warp_batch, emulated_partial_warp_keeps_every_lanes_bits) { check_schedules<3, k::window_steps>(3, 19); }

TEST(warp_batch, waiting_threads_go_at_the_batch_size_or_the_wait_limit) {
  const cu::batch_schedule b{8, 4, 4};
  EXPECT_FALSE(cu::batch_goes(b, 0, 32, 100)) << "no one waits";
  EXPECT_FALSE(cu::batch_goes(b, 7, 32, 3));
  EXPECT_TRUE(cu::batch_goes(b, 8, 32, 0));
  EXPECT_TRUE(cu::batch_goes(b, 1, 32, 4)) << "the wait limit";
  EXPECT_TRUE(cu::batch_goes(b, 3, 3, 0)) << "every live thread waits";
  EXPECT_FALSE(cu::batch_goes(b, 2, 3, 0));
}
