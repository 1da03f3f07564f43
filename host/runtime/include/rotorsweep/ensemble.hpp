/// \file
/// Structure-of-arrays storage for a set of independent rotor lanes, and the shared stage
/// trigonometry table. Backends advance an ensemble; they never see files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rotorsweep/kernels/rotor/model.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"

namespace rotorsweep {

/// Lanes are stored padded to a multiple of this, so every SIMD or GPU group is whole.
inline constexpr std::size_t lane_padding = 32;

/// State, coefficients, observers and recorded sections of `lanes` rotors (SoA, padded).
/// Padding lanes copy lane 0's coefficients and never reach the outputs.
template <class T>
struct ensemble {
  std::size_t lanes = 0;
  std::size_t padded = 0;
  int blades = 3;
  // The model of every lane (models.hpp): 0, the rotor; another's state is its first `dim`
  // state rows (x, y, vx, vy in order) and its coefficients the plain slots.
  int model = 0;
  int dim = 4;
  kernels::contact_law law = kernels::contact_law::linear;
  int sections = 0;       // recorded sections per lane
  int steps_per_rev = 0;  // N: the coefficients are scaled by the phase step
  // How set_params sets the lanes' contact steps (split_h): set it before them.
  kernels::contact_steps stepping = kernels::contact_steps::fixed;

  std::vector<T> x, y, vx, vy;
  std::array<std::vector<T>, kernels::coeff_count> coeffs;
  std::vector<double> force_scale;           // per lane, turns the force observer into newtons
  std::vector<T> max_force_h;                // observers since the last reset
  std::vector<T> max_r2;                     // max of x^2 + y^2 at step starts
  std::vector<double> contact_steps;         // steps since the last reset that started in contact
  std::vector<double> observed_steps;        // steps since the last reset
  std::vector<std::uint8_t> flag;            // 1 = non-finite or runaway, lane stopped
  std::vector<T> section_data;               // [padded][sections][4]: x, y, vx, vy
  std::vector<T> tx, ty, tvx, tvy;           // Lyapunov twin states (advance_request::twin)
  std::vector<double> log_sum;               // sum of ln(d / eps) over the renormalisations
  std::array<std::vector<T>, 16> tangent;    // variational: vector v, component c at [4 v + c]
  std::array<std::vector<double>, 4> log_r;  // variational: sum of ln |R_jj|
  // 0 whenever the coefficients may have changed; a device backend that has copied them sets
  // its own nonzero tag here and may skip the copy while the tag is unchanged.
  std::uint64_t coeff_version = 0;

  /// Takes p's model, blades and contact law for every lane (before set_params).
  void configure(const kernels::model_params& p);
  /// Allocates n lanes with `sections` recorded sections each, for N steps per revolution;
  /// everything zeroed.
  void resize(std::size_t n, int sections_per_lane, int steps_per_revolution);
  /// Sets lane i's model parameters (model, blades and law must match the ensemble's).
  void set_params(std::size_t i, const kernels::model_params& p);
  void set_state(std::size_t i, const std::array<double, 4>& s);
  std::array<double, 4> state(std::size_t i) const;
  /// Clears the observers (max force, amplitude, contact count) of every lane.
  void reset_observers();
  /// Starts every twin at its base state plus eps along (1, 1, 1, 1)/2 in the scaled state
  /// and clears the log sums.
  void seed_twins(double eps);
  /// Sets the four tangent vectors to the scaled-state unit vectors and clears their sums.
  void seed_tangents();
  /// Clears the tangents' log sums and keeps the vectors (aligned by a transient).
  void clear_tangent_sums();
  /// Fills padding lanes with lane 0's coefficients and state.
  void fill_padding();

  // One lane at a time, for drivers that start and finish lanes at different revolutions
  // (adaptive maps): the same values as the all-lane calls above give that lane.
  void reset_observers(std::size_t i);
  void seed_twin(std::size_t i, double eps);
  void seed_tangents(std::size_t i);
  /// What component c of lane i is multiplied by in the scaled state the twins, tangents and
  /// periods use: inv_dl (positions) or inv_dv (velocities) for the rotor, 1 for a plain model.
  double scaled_state_factor(std::size_t i, int c) const;
  /// Tangent vector 0 along the scaled-state unit vector c (what seed_tangents gives vector
  /// c), its log sum cleared: the tangent method then carries column c of a monodromy matrix.
  void seed_tangent_along(std::size_t i, int c);
  /// Copies every per-lane value (state, coefficients, observers, twins, tangents, sums, flag)
  /// of lane `from` of `src` (of the same model, blades and law) to lane `to`; recorded
  /// sections are not copied.
  void copy_lane(ensemble& src, std::size_t from, std::size_t to);
  /// n lanes: the first min(n, lanes) keep their values, new ones are zero; the padding is
  /// refilled.
  void set_lanes(std::size_t n);

  std::span<T> coeff(kernels::coeff c) {
    coeff_version = 0;
    return coeffs[static_cast<int>(c)];
  }
};

/// cos, sin, 1 - sin of every blade at the 2N + 1 stage phases k*pi/N of one revolution,
/// then the per-step contact screen (kernels/trig.hpp).
template <class T>
struct trig_table {
  int steps_per_rev = 0;
  int blades = 0;
  std::vector<T> data;  // [2N + 1][blades][3], then [N][3 blades + 2] steps, [N / 4][3 blades + 2] windows

  static trig_table make(int steps_per_rev, int blades);
};

extern template struct ensemble<double>;
extern template struct ensemble<float>;
extern template struct trig_table<double>;
extern template struct trig_table<float>;

}  // namespace rotorsweep
