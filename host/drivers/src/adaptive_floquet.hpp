// The settled lanes' period: the monodromy matrix of p revolutions from the variational
// equations (one tangent lane per column, the tangent method's kernels: a single vector's
// renormalisations are one scale factor, kept in its log sum), its Floquet exponents, and the
// cycle's observers and sections. Part of adaptive_pass.hpp.
#pragma once

#include <map>

#include "adaptive_pass.hpp"

namespace rotorsweep::detail {

template <class T>
void adaptive_pool<T>::floquet() {
  std::map<int, std::vector<settled_lane>> by_period;
  for (const auto& s : settled_) by_period[s.period].push_back(s);
  settled_.clear();
  const int dim = ph_[0].e.dim;
  std::vector<double> window;
  for (const auto& [per, lanes] : by_period) {
    ensemble<T> m;
    m.configure((*jobs_)[lanes.front().job].p);
    m.resize(lanes.size() * dim, check_, in_.steps_per_rev);  // the pool's sections: one device buffer
    m.stepping = in_.contact_steps;
    for (std::size_t k = 0; k < lanes.size(); ++k)
      for (int c = 0; c < dim; ++c) {
        const std::size_t l = k * dim + c;
        m.set_params(l, (*jobs_)[lanes[k].job].p);
        m.set_state(l, lanes[k].state);
        m.seed_tangent_along(l, c);
      }
    m.fill_padding();
    be_.advance(m, table_, advance_request{0, per, 0, kernels::lyapunov_mode::tangent, ly_.eps});
    for (std::size_t k = 0; k < lanes.size(); ++k) {
      const auto& s = lanes[k];
      const auto& p = (*jobs_)[s.job].p;
      auto& o = (*out_)[s.job];
      const std::size_t l0 = k * dim;
      o.v = observables_of(m, l0, lyapunov_settings{}, per, p);
      o.settled_period = per;
      o.settled_rev = s.rev;
      // Column c of the monodromy matrix in the scaled state: the tangent times its scale.
      std::array<double, 16> mono{};
      bool bad = false;
      for (int c = 0; c < dim; ++c) {
        const std::size_t l = l0 + c;
        bad = bad || m.flag[l];
        const double grow = std::exp(m.log_r[0][l]);
        for (int r = 0; r < dim; ++r)
          mono[c * dim + r] = double(m.tangent[r][l]) * m.scaled_state_factor(l, r) * grow;
      }
      const double nan = std::nan("");
      std::array<double, 4> ex{nan, nan, nan, nan};
      if (!bad) floquet_exponents(mono.data(), dim, recorded_time(p, per), ex.data());
      if (ly_.enabled) o.v[int(observable::mle)] = ex[0];
      if (ly_.spectrum()) o.spectrum = ex;
      // The rest of the lane's revolutions repeat the cycle: section q of the monodromy run
      // is the lane's section after revolution s.rev + q + 1.
      window.assign(std::size_t(window_) * 4, nan);
      const T* cyc = m.section_data.data() + l0 * std::size_t(check_) * 4;
      for (int w = 0; w < window_; ++w) {
        const int rev = end_rev() - window_ + w + 1;
        const int q = ((rev - s.rev - 1) % per + per) % per;
        for (int c = 0; c < 4; ++c) window[std::size_t(w) * 4 + c] = cyc[std::size_t(q) * 4 + c];
      }
      summary_(o, window.data(), p);
      if (keep_window_) o.window = window;
    }
  }
}

}  // namespace rotorsweep::detail
