// Pooled lanes (kernels/lane_pool.hpp) emulated on the CPU against lone lanes: lanes handed
// to threads as items, those that wait for the stages first, and running from revolution to
// revolution on their own, must give every section, force, amplitude and contact count the
// bits of the same trajectory run alone, whatever the schedule.
#include <gtest/gtest.h>

#include <algorithm>

#include "rotorsweep/kernels/lane_pool.hpp"
#include "rubbing_lanes.hpp"

namespace {

using namespace rotorsweep_test;

struct pooled {
  std::vector<lane_result> lanes;
  long long rounds = 0, mixed_rounds = 0, chained = 0;
  int most_revolutions_apart = 0;  // revolutions a lane had ended beyond the slowest one
};

template <int Blades, int Window>
pooled in_a_pool(const warp_case& c, const k::pool_schedule& b) {
  pooled e;
  e.lanes.resize(std::size_t(c.lanes));
  auto s = c.start;
  std::vector<k::step_observers<double>> ob(std::size_t(c.lanes), k::step_observers<double>{0, 0, 0});
  std::vector<int> done(std::size_t(c.lanes), 0);
  k::emulate_pool<k::contact_law::linear, Blades, Window>(
      s.data(), ob.data(), c.p.data(), c.lin.data(), c.lanes, c.table.data.data(), c.blades, c.N, c.revs, b,
      [&](int i, int r, const k::state4<double>& q, const k::step_observers<double>& o, bool) {
        EXPECT_EQ(r, done[std::size_t(i)]) << "lane " << i << ": sections in order";
        done[std::size_t(i)] = r + 1;
        e.most_revolutions_apart =
            std::max(e.most_revolutions_apart, r + 1 - *std::min_element(done.begin(), done.end()));
        append_revolution(e.lanes[std::size_t(i)], q, o);
      },
      [&](const std::vector<k::pool_moved>& stage_items, const std::vector<k::pool_moved>& move_items) {
        ++e.rounds;
        if (!stage_items.empty() && !move_items.empty()) ++e.mixed_rounds;
        for (const auto& m : stage_items) {
          EXPECT_TRUE(m.stages);
          e.chained += m.move.screened || m.move.windows > 0;
        }
        for (const auto& m : move_items) EXPECT_FALSE(m.stages);
      });
  return e;
}

template <int Blades, int Window>
void check_pool(int blades, int lanes) {
  const warp_case c(blades, lanes);
  const auto ref = c.alone<Blades, Window>();
  ASSERT_TRUE(rubs_in_a_mix(ref)) << "the case must rub in many lanes and leave many free";
  for (const k::pool_schedule b :
       {k::cuda_pool_schedule, k::pool_schedule{1, 0}, k::pool_schedule{8, 4}, k::pool_schedule{2, 2}}) {
    SCOPED_TRACE(testing::Message() << "run " << b.run << " chain " << b.chain);
    const auto e = in_a_pool<Blades, Window>(c, b);
    // Lanes that wait and lanes that move shared rounds, and with windows a free lane ended a
    // revolution while a rubbing one had not ended the one before.
    EXPECT_GT(e.mixed_rounds, 0);
    if (Window > 1) {
      EXPECT_GE(e.most_revolutions_apart, 2);
    }
    if (b.chain > 0) {
      EXPECT_GT(e.chained, 0);
    } else {
      EXPECT_EQ(e.chained, 0);
    }
    for (int i = 0; i < c.lanes; ++i) {
      ASSERT_EQ(ref[std::size_t(i)].values.size(), e.lanes[std::size_t(i)].values.size()) << "lane " << i;
      for (std::size_t v = 0; v < ref[std::size_t(i)].values.size(); ++v)
        ASSERT_TRUE(same_bits(ref[std::size_t(i)].values[v], e.lanes[std::size_t(i)].values[v]))
            << "lane " << i << " revolution " << v / 7 << " value " << v % 7 << ": "
            << ref[std::size_t(i)].values[v] << " alone, " << e.lanes[std::size_t(i)].values[v] << " pooled";
    }
  }
}

}  // namespace

TEST(lane_pool, emulated_pool_keeps_every_lanes_bits) { check_pool<3, k::window_steps>(3, 40); }

TEST(lane_pool, emulated_pool_keeps_every_lanes_bits_with_one_screen_per_step) { check_pool<3, 1>(3, 32); }

TEST(lane_pool, emulated_pool_keeps_every_lanes_bits_with_a_runtime_blade_count) {
  check_pool<0, k::window_steps>(4, 19);
}
