// Contact laws P(Delta) for a penetration Delta > 0 (DESIGN 1), times g / m.
#pragma once

#include <cmath>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"

namespace rotorsweep::kernels {

template <contact_law Law, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T contact_force_h(const T& dlt, const lane_coeffs<T>& p) {
  using std::exp;
  using std::expm1;
  if constexpr (Law == contact_law::linear) {
    return p.k1_h * dlt;
  } else if constexpr (Law == contact_law::exp) {
    // As printed: P(0+) = a + c' = 6.28 N, a jump at first contact.
    return p.a_h * exp(p.b * dlt) + p.cx_h * exp(p.d * dlt);
  } else {
    // Continuous variant P(Delta) - P(0).
    return p.a_h * expm1(p.b * dlt) + p.cx_h * expm1(p.d * dlt);
  }
}

/// dP/dDelta (times g / m) of the same law, for the variational equations.
template <contact_law Law, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T contact_stiffness_h(const T& dlt, const lane_coeffs<T>& p) {
  using std::exp;
  if constexpr (Law == contact_law::linear) {
    (void)dlt;
    return p.k1_h;
  } else {
    return p.a_h * p.b * exp(p.b * dlt) + p.cx_h * p.d * exp(p.d * dlt);
  }
}

}  // namespace rotorsweep::kernels
