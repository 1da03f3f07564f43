// How a GPU thread reads the shared table: a stage's or a screen's entry copied into
// registers in 8- or 16-byte loads before the arithmetic, where the blade count is fixed
// (kernels' direct_reads reads each value where it is used). The host pass of nvcc and the
// CPU emulations read directly.
#pragma once

#include <cassert>
#include <cstdint>
#include <type_traits>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"

namespace rotorsweep::cuda {

using kernels::screen_align;
using kernels::screen_stride;
using kernels::trig_per_blade;

#if defined(__CUDA_ARCH__)
/// A screen entry copied into a GPU thread's registers in 16-byte loads (the entries are
/// aligned to them: screen_align), 3 instead of 11 for three float blades; Stride scalars.
template <int Stride, class S>
struct screen_entry {
  static_assert(Stride % screen_align == 0, "screen entries are padded to screen_align");
  S v[Stride];
  __device__ __forceinline__ explicit screen_entry(const S* sc) {
    if constexpr (std::is_same_v<S, float>) {
      const float4* q = reinterpret_cast<const float4*>(sc);
      for (int i = 0; i < Stride / 4; ++i) {
        const float4 a = __ldg(q + i);
        v[4 * i] = a.x, v[4 * i + 1] = a.y, v[4 * i + 2] = a.z, v[4 * i + 3] = a.w;
      }
    } else {
      static_assert(std::is_same_v<S, double>, "a GPU table holds float or double");
      const double2* q = reinterpret_cast<const double2*>(sc);
      for (int i = 0; i < Stride / 2; ++i) {
        const double2 a = __ldg(q + i);
        v[2 * i] = a.x, v[2 * i + 1] = a.y;
      }
    }
  }
  __device__ __forceinline__ const S& operator[](int i) const { return v[i]; }
};

/// A stage's trig ([blade][cos, sin, 1 - sin]) copied into a GPU thread's registers in 8-byte
/// (float) or 16-byte (double) loads: 5 instead of 9 for three blades. Step n's stages start
/// at table + 6 Blades n (t0 and t1: even offsets) and table + 6 Blades n + 3 Blades (th: odd
/// where Blades is), and the table starts 256-byte aligned (cudaMalloc): Odd says which, and
/// an odd entry's first value is read alone.
template <int Blades, bool Odd, class S>
struct stage_entry {
  static constexpr int n = trig_per_blade * Blades;
  S v[n];
  __device__ __forceinline__ explicit stage_entry(const S* t) {
    using pair = std::conditional_t<std::is_same_v<S, float>, float2, double2>;
    constexpr int first = Odd ? 1 : 0;
    assert(reinterpret_cast<std::uintptr_t>(t + first) % sizeof(pair) == 0);
    if constexpr (Odd) v[0] = __ldg(t);
    const pair* q = reinterpret_cast<const pair*>(t + first);
    for (int k = 0; k < (n - first) / 2; ++k) {
      const pair a = __ldg(q + k);
      v[first + 2 * k] = a.x, v[first + 2 * k + 1] = a.y;
    }
    if constexpr ((n - first) % 2 == 1) v[n - 1] = __ldg(t + n - 1);
  }
  __device__ __forceinline__ const S& operator[](int i) const { return v[i]; }
};
#endif

/// The table reads of a GPU thread (kernels' Reads): a fixed blade count's screen entries in
/// registers, and in float its stage entries too (in double the exponential laws' kernels
/// then spilled more). Its kernels take fixed contact steps: the split steps' code in a
/// kernel costs its fixed steps a third of their speed (registers), so they have kernels of
/// their own (device_split_reads).
struct device_reads {
  static constexpr bool split_steps = false;
  template <int Blades, int Phase, class S>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static auto stage(const S* t) {
#if defined(__CUDA_ARCH__)
    if constexpr (Blades > 0 && std::is_same_v<S, float>)
      return stage_entry<Blades, (trig_per_blade * Blades * Phase) % 2 == 1, S>(t);
    else
      return t;
#else
    return t;
#endif
  }
  template <int Blades, class S>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static auto screen(const S* entry) {
#if defined(__CUDA_ARCH__)
    if constexpr (Blades > 0)
      return screen_entry<static_cast<int>(screen_stride(Blades)), S>(entry);
    else
      return entry;
#else
    return entry;
#endif
  }
};

/// device_reads for the kernels of --contact-steps split.
struct device_split_reads : device_reads {
  static constexpr bool split_steps = true;
};

}  // namespace rotorsweep::cuda
