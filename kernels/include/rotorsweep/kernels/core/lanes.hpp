// What rides along with a lane's state, and compile-time constants for runtime choices.
#pragma once

#include <type_traits>

#include "rotorsweep/kernels/core/config.hpp"

namespace rotorsweep::kernels {

/// A lane's state: position and velocity of the rotor centre (x, y, vx, vy).
template <class T>
struct state4 {
  T x, y, vx, vy;
};

/// Where a backend's lanes put what happens at a section: raw pointers (host or device), so
/// every backend records the same way whatever owns the memory. Lane i is relative to the
/// pointers.
template <class T>
struct lane_outputs {
  T* sections;             // [lane][sections_per_lane][4]
  double* contact_steps;   // steps that started in contact, since the last reset
  double* observed_steps;  // steps since the last reset
  unsigned char* flag;     // 1 = non-finite or runaway
  int sections_per_lane;
  int steps_per_rev;
  int first_rev;  // global index of the call's first revolution
  int transient;  // sections are recorded for global revolutions >= transient

  // The contact counters, like the max observers, count every revolution since the host last
  // reset them (after the transient): `transient` only places the kept sections, which may be
  // just the last few of the recorded revolutions (a map's period window).
  ROTORSWEEP_HD ROTORSWEEP_INLINE void record(long long i, int r, T x, T y, T vx, T vy, T contact,
                                              bool ok) const {
    if (!ok) flag[i] = 1;
    contact_steps[i] += static_cast<double>(contact);
    observed_steps[i] += steps_per_rev;
    const int k = first_rev + r - transient;
    if (k >= 0 && k < sections_per_lane) {
      T* o = sections + (i * sections_per_lane + k) * 4;
      o[0] = x;
      o[1] = y;
      o[2] = vx;
      o[3] = vy;
    }
  }
};

/// Which Lyapunov computation rides along with the state: nothing, a twin, 4 tangent vectors
/// (the spectrum) or 1 tangent vector (the largest exponent).
enum class lyapunov_mode { none, twin, variational, tangent };

/// Tangent vectors integrated in a mode.
ROTORSWEEP_HD ROTORSWEEP_INLINE constexpr int tangents_of(lyapunov_mode m) {
  return m == lyapunov_mode::variational ? 4 : m == lyapunov_mode::tangent ? 1 : 0;
}

/// Calls f(mode_constant) for the runtime Lyapunov mode.
template <class F>
inline void dispatch_lyapunov(lyapunov_mode mode, F&& f) {
  switch (mode) {
    case lyapunov_mode::none:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::none>{});
      break;
    case lyapunov_mode::twin:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::twin>{});
      break;
    case lyapunov_mode::variational:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::variational>{});
      break;
    case lyapunov_mode::tangent:
      f(std::integral_constant<lyapunov_mode, lyapunov_mode::tangent>{});
      break;
  }
}

}  // namespace rotorsweep::kernels
