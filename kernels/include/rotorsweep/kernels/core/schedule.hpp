// How a lane group walks through a revolution's steps, and how it reads the shared table.
// The kernels take both as types, so that a backend with its own way (the CUDA backend's
// batched warps and register loads, cuda/src/) brings it without kernels/ knowing of it.
#pragma once

#include "rotorsweep/kernels/core/config.hpp"

namespace rotorsweep::kernels {

/// Table entries read where they are used: the pointer itself.
struct direct_reads {
  template <int Blades, int Phase, class S>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static const S* stage(const S* t) {
    return t;
  }
  template <int Blades, class S>
  ROTORSWEEP_HD ROTORSWEEP_INLINE static const S* screen(const S* entry) {
    return entry;
  }
};

/// Every step of a revolution in order, by the lane group alone (a scalar, a SIMD batch).
/// A schedule with takes_revolutions = true supplies revolution() and revolutions() itself,
/// and takes them wherever active() holds; elsewhere the lane group walks them alone.
struct lane_schedule {
  static constexpr bool takes_revolutions = false;
  using reads = direct_reads;
  ROTORSWEEP_HD ROTORSWEEP_INLINE constexpr bool active() const { return false; }
};

}  // namespace rotorsweep::kernels
