// The batched warp (kernels/warp_batch.hpp) emulated on the CPU against lone lanes: every
// thread of a warp whose threads drift to different steps and take the stages in batches must
// end each revolution with the bits of the same trajectory run alone, whatever the schedule.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/integrate.hpp"

namespace k = rotorsweep::kernels;

namespace {

struct lane_result {
  std::vector<double> values;  // per revolution: x, y, vx, vy, max force, max r^2, contact
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct warp_case {
  int N = 512, revs = 6, lanes = 32, blades = 3;
  std::vector<k::lane_coeffs<double>> p;
  std::vector<k::linear_rk4<double>> lin;
  std::vector<k::state4<double>> start;
  rotorsweep::trig_table<double> table;

  explicit warp_case(int blade_count, int lane_count = 32) : lanes(lane_count), blades(blade_count) {
    table = rotorsweep::trig_table<double>::make(N, blades);
    for (int i = 0; i < lanes; ++i) {
      k::model_params m;
      m.blades = blades;
      m.omega = 0.3 + 0.6 * i / lanes;
      // Every third lane sits well inside the clearance and never touches.
      if (i % 3 == 2) m.y0 = 0.5 * (m.R - m.L);
      p.push_back(k::make_coeffs(m, N));
      lin.push_back(k::make_linear_rk4(p.back()));
      start.push_back({i % 3 == 2 ? 0.0 : 0.002 * (1 + i % 4), 0, 0, 0});
    }
  }

  template <int Blades, int Window>
  std::vector<lane_result> alone() const {
    std::vector<lane_result> out(static_cast<std::size_t>(lanes));
    for (int i = 0; i < lanes; ++i) {
      auto s = start[std::size_t(i)];
      k::step_observers<double> ob{0, 0, 0};
      for (int r = 0; r < revs; ++r) {
        k::base_revolution<k::contact_law::linear, Blades, Window>(
            s, ob, p[std::size_t(i)], lin[std::size_t(i)], table.data.data(), blades, N);
        k::close_revolution(s, p[std::size_t(i)]);
        out[std::size_t(i)].values.insert(out[std::size_t(i)].values.end(),
                                          {s.x, s.y, s.vx, s.vy, ob.max_force_h, ob.max_r2, ob.contact});
      }
    }
    return out;
  }

  struct emulated {
    std::vector<lane_result> lanes;
    long long turns = 0, go_turns = 0, partial_batches = 0, stage_steps = 0;
  };

  template <int Blades, int Window>
  emulated in_a_warp(const k::batch_schedule& b) const {
    emulated e;
    e.lanes.resize(std::size_t(lanes));
    auto s = start;
    std::vector<k::step_observers<double>> ob(std::size_t(lanes), k::step_observers<double>{0, 0, 0});
    for (int r = 0; r < revs; ++r) {
      k::emulate_warp_revolution<k::contact_law::linear, Blades, Window>(
          s.data(), ob.data(), p.data(), lin.data(), lanes, table.data.data(), blades, N, b,
          [&](const k::batch_turn& t) {
            ++e.turns;
            if (t.stages == 0) return;
            ++e.go_turns;
            e.stage_steps += t.stages;
            if (t.stages < t.live) ++e.partial_batches;
          });
      for (int i = 0; i < lanes; ++i) {
        k::close_revolution(s[std::size_t(i)], p[std::size_t(i)]);
        const auto& q = s[std::size_t(i)];
        const auto& o = ob[std::size_t(i)];
        e.lanes[std::size_t(i)].values.insert(e.lanes[std::size_t(i)].values.end(),
                                              {q.x, q.y, q.vx, q.vy, o.max_force_h, o.max_r2, o.contact});
      }
    }
    return e;
  }
};

template <int Blades, int Window>
void check_schedules(int blades, int lanes = 32) {
  const warp_case c(blades, lanes);
  const auto ref = c.alone<Blades, Window>();
  int rubbing = 0;
  for (int i = 0; i < c.lanes; ++i) rubbing += ref[std::size_t(i)].values[6] > 0;
  ASSERT_GE(rubbing, c.lanes / 4) << "the case must rub in many lanes";
  ASSERT_LE(rubbing, c.lanes - c.lanes / 4) << "and leave many lanes free";
  for (const k::batch_schedule b :
       {k::tuned_batch_schedule, k::batch_schedule{8, 4, 4}, k::batch_schedule{1, 0, 1},
        k::batch_schedule{32, 1 << 20, 1}, k::batch_schedule{12, 16, 2}}) {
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

}  // namespace

TEST(warp_batch, emulated_warp_keeps_every_lanes_bits) { check_schedules<3, k::window_steps>(3); }

TEST(warp_batch, emulated_warp_keeps_every_lanes_bits_with_one_screen_per_step) { check_schedules<3, 1>(3); }

TEST(warp_batch, emulated_warp_keeps_every_lanes_bits_with_a_runtime_blade_count) {
  check_schedules<0, k::window_steps>(4);
}

TEST(warp_batch, emulated_partial_warp_keeps_every_lanes_bits) { check_schedules<3, k::window_steps>(3, 19); }

TEST(warp_batch, waiting_threads_go_at_the_batch_size_or_the_wait_limit) {
  const k::batch_schedule b{8, 4, 4};
  EXPECT_FALSE(k::batch_goes(b, 0, 32, 100)) << "no one waits";
  EXPECT_FALSE(k::batch_goes(b, 7, 32, 3));
  EXPECT_TRUE(k::batch_goes(b, 8, 32, 0));
  EXPECT_TRUE(k::batch_goes(b, 1, 32, 4)) << "the wait limit";
  EXPECT_TRUE(k::batch_goes(b, 3, 3, 0)) << "every live thread waits";
  EXPECT_FALSE(k::batch_goes(b, 2, 3, 0));
}
