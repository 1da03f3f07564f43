// The per-step observers that every revolution loop keeps in registers.
#pragma once

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"

namespace rotorsweep::kernels {

/// Running per-lane observers over the steps of a revolution.
template <class T>
struct step_observers {
  T max_force_h;  // max over step starts of sum P g / m (see force_scale)
  T max_r2;       // max of x^2 + y^2 at step starts
  T contact;      // steps of this revolution that started in contact
};

/// x^2 + y^2, the same bits wherever it is computed (see mul_add).
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T radius2(const state4<T>& s) {
  return mul_add(s.x, s.x, s.y * s.y);
}

/// The per-step observers' update at a step's start state.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void observe(step_observers<T>& ob, const T& f0, const T& r2) {
  // max(new, old) keeps old when new is NaN.
  ob.max_force_h = max(f0, ob.max_force_h);
  ob.max_r2 = max(r2, ob.max_r2);
  ob.contact += select(f0 > T(0), T(1), T(0));
}

}  // namespace rotorsweep::kernels
