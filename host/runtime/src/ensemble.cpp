#include "rotorsweep/ensemble.hpp"

#include <algorithm>
#include <cmath>

#include "rotorsweep/kernels/rotor/trig.hpp"
#include "rotorsweep/lane_fields.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep {

template <class T>
void ensemble<T>::resize(std::size_t n, int sections_per_lane, int steps_per_revolution) {
  steps_per_rev = steps_per_revolution;
  sections = sections_per_lane;
  // Nothing kept: every lane starts zeroed (force scale 1), as set_lanes makes new lanes.
  set_lanes(0);
  set_lanes(n);
}

template <class T>
void ensemble<T>::configure(const kernels::model_params& p) {
  blades = p.blades;
  law = p.contact;
  model = p.model;
  dim = model_of(p).dim;
}

template <class T>
void ensemble<T>::set_params(std::size_t i, const kernels::model_params& p) {
  coeff_version = 0;
  if (p.model != kernels::rotor_model) {
    const auto& m = model_of(p);
    const double r = m.runaway_radius(p.values.data());
    coeffs[kernels::plain_step][i] = static_cast<T>(section_time(p) / steps_per_rev);
    coeffs[kernels::plain_inv_bound2][i] = static_cast<T>(1.0 / (r * r));
    for (int k = 0; k < kernels::max_plain_params; ++k)
      coeffs[kernels::plain_first_param + k][i] = static_cast<T>(p.values[k]);
    force_scale[i] = 1.0;
    return;
  }
  const auto q = kernels::make_coeffs(p, steps_per_rev, stepping);
  int f = 0;
#define ROTORSWEEP_STORE_FIELD(name) coeffs[f++][i] = static_cast<T>(q.name);
  ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_STORE_FIELD)
#undef ROTORSWEEP_STORE_FIELD
  force_scale[i] = kernels::force_scale(p, steps_per_rev);
}

template <class T>
void ensemble<T>::set_state(std::size_t i, const std::array<double, 4>& s) {
  x[i] = static_cast<T>(s[0]);
  y[i] = static_cast<T>(s[1]);
  vx[i] = static_cast<T>(s[2]);
  vy[i] = static_cast<T>(s[3]);
}

template <class T>
std::array<double, 4> ensemble<T>::state(std::size_t i) const {
  return {double(x[i]), double(y[i]), double(vx[i]), double(vy[i])};
}

template <class T>
void ensemble<T>::reset_observers() {
  for (std::size_t i = 0; i < padded; ++i) reset_observers(i);
}

template <class T>
void ensemble<T>::reset_observers(std::size_t i) {
  max_force_h[i] = T(0);
  max_r2[i] = T(0);
  contact_steps[i] = 0.0;
  observed_steps[i] = 0.0;
}

template <class T>
void ensemble<T>::seed_twins(double eps) {
  for (std::size_t i = 0; i < padded; ++i) seed_twin(i, eps);
}

template <class T>
void ensemble<T>::seed_twin(std::size_t i, double eps) {
  log_sum[i] = 0.0;
  if (model != kernels::rotor_model) {
    // Along (1, ..., 1) / sqrt(dim) in the model's own state.
    std::vector<T>* base[4] = {&x, &y, &vx, &vy};
    std::vector<T>* twin[4] = {&tx, &ty, &tvx, &tvy};
    const double step = eps / std::sqrt(double(dim));
    for (int c = 0; c < 4; ++c)
      (*twin[c])[i] = c < dim ? static_cast<T>(double((*base[c])[i]) + step) : (*base[c])[i];
    return;
  }
  const auto& dl = coeffs[static_cast<int>(kernels::coeff::inv_dl)];
  const auto& dv = coeffs[static_cast<int>(kernels::coeff::inv_dv)];
  const double pl = 0.5 * eps / double(dl[i]), pv = 0.5 * eps / double(dv[i]);
  tx[i] = static_cast<T>(double(x[i]) + pl);
  ty[i] = static_cast<T>(double(y[i]) + pl);
  tvx[i] = static_cast<T>(double(vx[i]) + pv);
  tvy[i] = static_cast<T>(double(vy[i]) + pv);
}

template <class T>
void ensemble<T>::seed_tangents() {
  for (std::size_t i = 0; i < padded; ++i) seed_tangents(i);
}

template <class T>
double ensemble<T>::scaled_state_factor(std::size_t i, int c) const {
  if (model != kernels::rotor_model) return 1.0;
  const auto k = c < 2 ? kernels::coeff::inv_dl : kernels::coeff::inv_dv;
  return double(coeffs[static_cast<int>(k)][i]);
}

// The scaled-state unit vector c in the lane's own units: 1 for a plain model's components
// (0 beyond its dimension); 1 / inv_dl for the rotor's positions, 1 / inv_dv for its velocities.
template <class T>
static T unit_component(const ensemble<T>& e, std::size_t i, int c) {
  if (e.model != kernels::rotor_model) return T(c < e.dim ? 1 : 0);
  return static_cast<T>(1.0 / e.scaled_state_factor(i, c));
}

template <class T>
void ensemble<T>::seed_tangents(std::size_t i) {
  for (int v = 0; v < 4; ++v) {
    for (int c = 0; c < 4; ++c) tangent[4 * v + c][i] = T(0);
    tangent[4 * v + v][i] = unit_component(*this, i, v);
    log_r[v][i] = 0.0;
  }
}

template <class T>
void ensemble<T>::seed_tangent_along(std::size_t i, int c) {
  for (int k = 0; k < 4; ++k) tangent[k][i] = T(0);
  tangent[c][i] = unit_component(*this, i, c);
  log_r[0][i] = 0.0;
}

template <class T>
void ensemble<T>::copy_lane(ensemble& src, std::size_t from, std::size_t to) {
  coeff_version = 0;
  kernels::soa_lanes<T> view{};
  kernels::lane_outputs<T> out{};
  std::array<std::vector<T>*, value_rows> values{};
  std::array<std::vector<double>*, count_rows> counts{};
  for_each_value_field(src, view, [&](int row, std::vector<T>& v, T*&, field_use, int) { values[row] = &v; });
  for_each_count_field(src, view, out,
                       [&](int row, std::vector<double>& v, double*&, field_use, int) { counts[row] = &v; });
  for_each_value_field(
      *this, view, [&](int row, std::vector<T>& v, T*&, field_use, int) { v[to] = (*values[row])[from]; });
  for_each_count_field(*this, view, out, [&](int row, std::vector<double>& v, double*&, field_use, int) {
    v[to] = (*counts[row])[from];
  });
  force_scale[to] = src.force_scale[from];
  flag[to] = src.flag[from];
}

template <class T>
void ensemble<T>::set_lanes(std::size_t n) {
  coeff_version = 0;
  lanes = n;
  padded = (n + lane_padding - 1) / lane_padding * lane_padding;
  kernels::soa_lanes<T> view{};
  kernels::lane_outputs<T> out{};
  for_each_value_field(*this, view,
                       [&](int, std::vector<T>& v, T*&, field_use, int) { v.resize(padded, T(0)); });
  for_each_count_field(*this, view, out,
                       [&](int, std::vector<double>& v, double*&, field_use, int) { v.resize(padded, 0.0); });
  force_scale.resize(padded, 1.0);
  flag.resize(padded, 0);
  section_data.resize(padded * static_cast<std::size_t>(sections) * 4, T(0));
  if (n > 0) fill_padding();
}

template <class T>
void ensemble<T>::clear_tangent_sums() {
  for (auto& sums : log_r) std::fill(sums.begin(), sums.end(), 0.0);
}

template <class T>
void ensemble<T>::fill_padding() {
  coeff_version = 0;
  for (std::size_t i = lanes; i < padded; ++i) {
    for (auto& c : coeffs) c[i] = c[0];
    force_scale[i] = force_scale[0];
    x[i] = x[0];
    y[i] = y[0];
    vx[i] = vx[0];
    vy[i] = vy[0];
  }
}

template <class T>
trig_table<T> trig_table<T>::make(int steps_per_rev, int blades) {
  trig_table t;
  t.steps_per_rev = steps_per_rev;
  t.blades = blades;
  t.data.resize(static_cast<std::size_t>(2 * steps_per_rev + 1) * blades * kernels::trig_per_blade);
  long double e[3];
  for (std::int64_t k = 0; k <= 2 * static_cast<std::int64_t>(steps_per_rev); ++k)
    for (int j = 0; j < blades; ++j) {
      kernels::blade_trig_entry(k, steps_per_rev, j, blades, e);
      const auto o = static_cast<std::size_t>(kernels::trig_offset(k, blades)) +
                     static_cast<std::size_t>(j * kernels::trig_per_blade);
      for (int c = 0; c < 3; ++c) t.data[o + c] = static_cast<T>(e[c]);
    }
  // The screens, from the rounded entries the exact test reads; the spreads rounded up. A
  // step's screen covers its phases 2n..2n + 2, a window's 2 n0..2 n0 + 2 K.
  const std::int64_t windows = steps_per_rev / kernels::window_steps;
  t.data.resize(static_cast<std::size_t>(kernels::table_values(steps_per_rev, blades)));
  auto up = [](long double v) {
    T r = static_cast<T>(v);
    return static_cast<long double>(r) < v ? std::nextafter(r, T(1)) : r;
  };
  auto screen = [&](T* sc, std::int64_t first_phase, std::int64_t steps) {
    long double cs = 0, ss = 0;
    for (int j = 0; j < blades; ++j) {
      auto at = [&](std::int64_t k) {
        return t.data.data() + kernels::trig_offset(k, blades) + j * kernels::trig_per_blade;
      };
      const T* mid = at(first_phase + steps);
      sc[3 * j + 0] = mid[0];
      sc[3 * j + 1] = mid[1];
      T least = mid[2];
      for (std::int64_t k = first_phase; k <= first_phase + 2 * steps; ++k) {
        least = std::min(least, at(k)[2]);
        cs = std::max(cs, std::fabs(static_cast<long double>(at(k)[0]) - mid[0]));
        ss = std::max(ss, std::fabs(static_cast<long double>(at(k)[1]) - mid[1]));
      }
      sc[3 * j + 2] = least;
    }
    sc[3 * blades] = up(cs);
    sc[3 * blades + 1] = up(ss);
  };
  for (std::int64_t n = 0; n < steps_per_rev; ++n)
    screen(t.data.data() + kernels::screen_offset(n, steps_per_rev, blades), 2 * n, 1);
  for (std::int64_t w = 0; w < windows; ++w)
    screen(t.data.data() + kernels::window_offset(w, steps_per_rev, blades), 2 * w * kernels::window_steps,
           kernels::window_steps);
  return t;
}

template struct ensemble<double>;
template struct ensemble<float>;
template struct trig_table<double>;
template struct trig_table<float>;

}  // namespace rotorsweep
