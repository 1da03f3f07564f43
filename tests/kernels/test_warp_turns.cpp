// The warp in turns of one probe (kernels/warp_turns.hpp) emulated on the CPU against lone
// lanes: every thread takes one screen or one stage a turn, threads at different steps and
// revolutions, and each must end every revolution with the bits of the same trajectory run
// alone. And the probe itself: a stage's probe is the stage's penetration key to the bit.
#include <gtest/gtest.h>

#include <random>

#include "rubbing_lanes.hpp"

namespace {

using namespace rotorsweep_test;

struct turns_run {
  std::vector<lane_result> lanes;
  long long turns = 0, mixed = 0, stage_turns = 0, ahead = 0;
};

template <int Blades, int Window>
turns_run in_turns(const warp_case& c, int threads) {
  turns_run e;
  e.lanes.resize(std::size_t(c.lanes));
  auto s = c.start;
  std::vector<k::step_observers<double>> ob(std::size_t(c.lanes), k::step_observers<double>{0, 0, 0});
  std::vector<int> done(std::size_t(c.lanes), 0);
  auto table = c.table.data;
  k::append_phase_entries(table, c.N, c.blades);
  k::emulate_warp_turns<k::contact_law::linear, Blades, Window>(
      s.data(), ob.data(), c.p.data(), c.lin.data(), c.lanes, table.data(), c.blades, c.N, c.revs,
      [&](int i, int r) {
        for (int j = 0; j < c.lanes; ++j) e.ahead += done[std::size_t(j)] < r;
        done[std::size_t(i)] = r + 1;
        k::close_revolution(s[std::size_t(i)], c.p[std::size_t(i)]);
        append_revolution(e.lanes[std::size_t(i)], s[std::size_t(i)], ob[std::size_t(i)]);
      },
      threads,
      [&](const k::warp_turn& t) {
        ++e.turns;
        e.stage_turns += t.stagers > 0;
        e.mixed += t.stagers > 0 && t.movers > 0;
      });
  return e;
}

// threads < lanes: a thread whose lane is done takes the next one.
template <int Blades, int Window>
void check_turns(int blades, int lanes = 32, int threads = 32) {
  const warp_case c(blades, lanes);
  const auto ref = c.alone<Blades, Window>();
  ASSERT_TRUE(rubs_in_a_mix(ref)) << "the case must rub in many lanes and leave many free";
  const turns_run e = in_turns<Blades, Window>(c, std::min(threads, lanes));
  // Screens and stages really shared turns, and lanes really were revolutions apart.
  EXPECT_GT(e.mixed, e.stage_turns / 2) << "stages mostly beside screens";
  EXPECT_GT(e.ahead, 0) << "no lane ever got a revolution ahead of another";
  for (int i = 0; i < c.lanes; ++i) {
    ASSERT_EQ(e.lanes[std::size_t(i)].values.size(), ref[std::size_t(i)].values.size()) << "lane " << i;
    for (std::size_t v = 0; v < ref[std::size_t(i)].values.size(); ++v)
      ASSERT_TRUE(same_bits(ref[std::size_t(i)].values[v], e.lanes[std::size_t(i)].values[v]))
          << "lane " << i << " revolution " << v / 7 << " value " << v % 7 << ": "
          << ref[std::size_t(i)].values[v] << " alone, " << e.lanes[std::size_t(i)].values[v] << " in turns";
  }
}

// The phase entries behind a table; a stage's probe (zero allowances, the padded phase entry)
// against the stage's own penetration key and farthest blade; a screen's tracked probe
// against clear_of_ring's.
template <class T>
void check_probe(int blades) {
  const int N = 64;
  const auto shared = rotorsweep::trig_table<T>::make(N, blades);
  auto table = shared;
  k::append_phase_entries(table.data, N, blades);
  // The phase entries: the stage entries' values, zero spreads and padding, aligned like the
  // screens, behind the shared table.
  ASSERT_EQ(k::phase_offset(0, N, blades), static_cast<std::int64_t>(shared.data.size()));
  for (int e = 0; e <= 2 * N; ++e) {
    const auto o = k::phase_offset(e, N, blades);
    ASSERT_EQ(o % k::screen_align, 0) << e;
    for (int i = 0; i < 3 * blades; ++i)
      ASSERT_TRUE(table.data[std::size_t(o + i)] == shared.data[std::size_t(k::trig_offset(e, blades) + i)])
          << e;
    for (int i = 3 * blades; i < k::screen_stride(blades); ++i)
      ASSERT_EQ(table.data[std::size_t(o + i)], T(0)) << e;
  }
  k::model_params m;
  m.blades = blades;
  const auto p = k::cast_coeffs<T>(k::make_coeffs(m, N));
  const auto lin = k::make_linear_rk4(p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-0.012, 0.012), vel(-0.2, 0.2);
  int touching = 0, clear = 0;
  for (int i = 0; i < 400; ++i) {
    const k::state4<T> s{T(pos(rng)), T(pos(rng)), T(vel(rng)), T(vel(rng))};
    const int ph = i % (2 * N + 1);
    const T* trig = table.data.data() + k::trig_offset(ph, blades);
    const T u = s.y + p.e;
    const T q = k::penetration_shared(s.x, u, p);
    const auto f = k::farthest_by_selects<0>(s.x, u, p, trig, blades);
    const T D = k::penetration_key(q, f.w, p);
    const auto r = k::probe_key<0, true>(s, p, T(0), T(0), T(0),
                                         table.data.data() + k::phase_offset(ph, N, blades), blades);
    ASSERT_TRUE(r.key == D && r.q == q && r.u == u && r.f.w == f.w && r.f.w2 == f.w2 && r.f.j == f.j) << i;
    touching += D > T(0);
    const T* sc = table.data.data() + k::screen_offset(i % N, N, blades);
    const auto a = k::probe_key<0, true>(s, p, lin.sx, lin.sv, lin.sm, sc, blades);
    const auto b = k::probe_key<0, false>(s, p, lin.sx, lin.sv, lin.sm, sc, blades);
    ASSERT_TRUE(a.key == b.key) << i;
    clear += k::clear_of_ring<0>(s, p, lin, sc, blades);
  }
  EXPECT_GT(touching, 20);
  EXPECT_GT(clear, 20);
}

}  // namespace

TEST(warp_turns, emulated_warp_in_turns_keeps_every_lanes_bits) { check_turns<3, k::window_steps>(3); }

TEST(warp_turns, emulated_warp_in_turns_keeps_every_lanes_bits_with_one_screen_per_step) {
  check_turns<3, 1>(3);
}

TEST(warp_turns, emulated_warp_in_turns_keeps_every_lanes_bits_with_a_runtime_blade_count) {
  check_turns<0, k::window_steps>(4);
}

TEST(warp_turns, emulated_partial_warp_in_turns_keeps_every_lanes_bits) {
  check_turns<3, k::window_steps>(3, 19);
}

TEST(warp_turns, emulated_warp_in_turns_taking_lanes_from_a_queue_keeps_every_lanes_bits) {
  check_turns<3, k::window_steps>(3, 32, 7);
}

TEST(warp_turns, a_stages_probe_is_its_penetration_key_to_the_bit) {
  check_probe<double>(3);
  check_probe<float>(3);
  check_probe<double>(5);
}
