// Lane-independent stage trigonometry. RK4 stages fall on phases k*pi/N (k = 0..2N) for every
// lane, so one table per run serves every lane, warp and block.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "rotorsweep/kernels/core/config.hpp"

namespace rotorsweep::kernels {

/// Per blade and stage phase: cos, sin and 1 - sin (formed without cancellation, it feeds
/// the grazing penetration).
inline constexpr int trig_per_blade = 3;

/// Entry k (phase k*pi/N) for blade j of B, in long double; k may run from 0 to 2N.
inline void blade_trig_entry(std::int64_t k, int N, int j, int B, long double out[3]) {
  // Reduce the angle exactly in rational turns: k/(2N) + j/B = (k*B + j*2N) / (2N*B).
  const std::int64_t den = 2 * static_cast<std::int64_t>(N) * B;
  const std::int64_t num = (k * B + static_cast<std::int64_t>(j) * 2 * N) % den;
  const long double two_pi = 6.283185307179586476925286766559005768L;
  const long double theta = two_pi * static_cast<long double>(num) / static_cast<long double>(den);
  out[0] = std::cos(theta);
  out[1] = std::sin(theta);
  // 1 - sin(theta) = 2 sin^2(pi/4 - theta/2)
  const long double h = std::sin(two_pi / 8 - theta / 2);
  out[2] = 2 * h * h;
}

/// Offset (in scalars) of stage-phase entry k in a table laid out [k][blade][3].
ROTORSWEEP_HD inline constexpr std::int64_t trig_offset(std::int64_t k, int blades) {
  return k * blades * trig_per_blade;
}

/// Behind the 2N + 1 stage entries, one screen entry per step n over its three stage phases
/// (2n, 2n + 1, 2n + 2): per blade cos and sin at the midpoint and min (1 - sin); then the
/// largest |cos - cos mid| and |sin - sin mid| of any blade. It lets a lane rule out contact
/// for the whole step with a few operations (see clear_of_ring).
/// Screen entries start and repeat at multiples of screen_align scalars (the padding is
/// zero), so that a GPU reads one in 16-byte pieces (load_screen_entry).
inline constexpr int screen_per_blade = 3;
inline constexpr int screen_align = 4;
// A mask, not a signed division: a GPU thread that forms a screen's offset again from N (a
// register-starved kernel does) then needs no sign fix-ups. n is never negative.
ROTORSWEEP_HD inline constexpr std::int64_t align_screen(std::int64_t n) {
  return (n + screen_align - 1) & ~std::int64_t(screen_align - 1);
}
ROTORSWEEP_HD inline constexpr std::int64_t screen_stride(int blades) {
  return align_screen(static_cast<std::int64_t>(blades) * screen_per_blade + 2);
}
ROTORSWEEP_HD inline constexpr std::int64_t screen_offset(std::int64_t n, int N, int blades) {
  return align_screen(trig_offset(2 * static_cast<std::int64_t>(N) + 1, blades)) + n * screen_stride(blades);
}

/// Steps per window: behind the N step screens, one screen entry of the same layout per
/// window of window_steps consecutive steps (steps 0..3, 4..7, ...; the N mod 4 steps left at
/// the end of a revolution have none), over the window's 2 window_steps + 1 stage phases and
/// with the cos and sin of its middle phase. A lane it clears takes the window's steps as
/// matrix steps without screening each (clear_of_ring_for_window).
inline constexpr int window_steps = 4;
ROTORSWEEP_HD inline constexpr std::int64_t window_offset(std::int64_t w, int N, int blades) {
  return screen_offset(N, N, blades) + w * screen_stride(blades);
}

/// Scalars in the whole table of N steps per revolution: stage entries, step screens,
/// window screens.
ROTORSWEEP_HD inline constexpr std::int64_t table_values(int N, int blades) {
  return window_offset(N / window_steps, N, blades);
}

}  // namespace rotorsweep::kernels
