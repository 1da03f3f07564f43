// The lanes the batched-warp tests run: a third of them never touch, the
// others rub the ring at their own steps; and each lane run alone, the reference.
#pragma once

#include <cstring>
#include <vector>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"
#include "warp_batch.hpp"

namespace rotorsweep_test {

namespace k = rotorsweep::kernels;
namespace cu = rotorsweep::cuda;

struct lane_result {
  std::vector<double> values;  // per revolution: x, y, vx, vy, max force, max r^2, contact
};

// A lane's values at the end of a revolution.
inline void append_revolution(lane_result& r, const k::state4<double>& q,
                              const k::step_observers<double>& o) {
  r.values.insert(r.values.end(), {q.x, q.y, q.vx, q.vy, o.max_force_h, o.max_r2, o.contact});
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// True where between a quarter and three quarters of the lanes touch in their first
// revolution: a case that both rubs and leaves lanes free.
inline bool rubs_in_a_mix(const std::vector<lane_result>& ref) {
  const int lanes = static_cast<int>(ref.size());
  int rubbing = 0;
  for (const auto& r : ref) rubbing += r.values[6] > 0;
  return rubbing >= lanes / 4 && rubbing <= lanes - lanes / 4;
}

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
        append_revolution(out[std::size_t(i)], s, ob);
      }
    }
    return out;
  }

  struct emulated {
    std::vector<lane_result> lanes;
    long long turns = 0, go_turns = 0, partial_batches = 0, stage_steps = 0;

    void count(const cu::batch_turn& t) {
      ++turns;
      if (t.stages == 0) return;
      ++go_turns;
      stage_steps += t.stages;
      if (t.stages < t.live) ++partial_batches;
    }
  };

  template <int Blades, int Window>
  emulated in_a_warp(const cu::batch_schedule& b) const {
    emulated e;
    e.lanes.resize(std::size_t(lanes));
    auto s = start;
    std::vector<k::step_observers<double>> ob(std::size_t(lanes), k::step_observers<double>{0, 0, 0});
    for (int r = 0; r < revs; ++r) {
      cu::emulate_warp_revolution<k::contact_law::linear, Blades, Window>(
          s.data(), ob.data(), p.data(), lin.data(), lanes, table.data.data(), blades, N, b,
          [&](const cu::batch_turn& t) { e.count(t); });
      for (int i = 0; i < lanes; ++i) {
        k::close_revolution(s[std::size_t(i)], p[std::size_t(i)]);
        append_revolution(e.lanes[std::size_t(i)], s[std::size_t(i)], ob[std::size_t(i)]);
      }
    }
    return e;
  }

  // The same warp over all revolutions back to back (emulate_warp_revolutions): each lane
  // closes its own revolution at its section and goes on; with fewer threads than lanes a
  // thread takes the next lane when its own is done. ahead counts the sections a lane
  // reached while another lane was still a whole revolution behind it.
  template <int Blades, int Window>
  emulated back_to_back(const cu::batch_schedule& b, long long& ahead, int threads) const {
    emulated e;
    e.lanes.resize(std::size_t(lanes));
    auto s = start;
    std::vector<k::step_observers<double>> ob(std::size_t(lanes), k::step_observers<double>{0, 0, 0});
    std::vector<int> done(std::size_t(lanes), 0);
    ahead = 0;
    cu::emulate_warp_revolutions<k::contact_law::linear, Blades, Window>(
        s.data(), ob.data(), p.data(), lin.data(), lanes, table.data.data(), blades, N, revs, b,
        [&](int i, int r) {
          for (int j = 0; j < lanes; ++j) ahead += done[std::size_t(j)] < r;
          done[std::size_t(i)] = r + 1;
          k::close_revolution(s[std::size_t(i)], p[std::size_t(i)]);
          append_revolution(e.lanes[std::size_t(i)], s[std::size_t(i)], ob[std::size_t(i)]);
        },
        threads, [&](const cu::batch_turn& t) { e.count(t); });
    return e;
  }
};

}  // namespace rotorsweep_test
