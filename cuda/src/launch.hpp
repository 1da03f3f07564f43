// What the host side of the CUDA backend hands a launch: the lanes' device storage and the
// launch's settings. The kernels themselves are compiled apart, one unit per precision and
// mode (launch_kernels.cu.in).
#pragma once

#include <cuda_runtime.h>

#include <cstddef>

#include "rotorsweep/kernels/rotor/advance_lane.hpp"

namespace rotorsweep::cuda {

template <class T>
struct device_lanes {
  kernels::soa_lanes<T> soa;
  kernels::lane_outputs<T> out;
  long long lanes;
};

template <class T>
struct kernel_launch {
  cudaStream_t stream;
  const T* table;
  kernels::contact_law law;
  int blades, steps_per_rev, revs;
  T eps;
  std::size_t lanes;
  bool split = false;  // --contact-steps split: the kernels that split crossing steps
  int model = 0;       // kernels/models/model_list.hpp: 0 the rotor, else a plain model
};

/// Launches the kernels of mode Mode for every lane of d (defined per precision and mode).
template <class T, kernels::lyapunov_mode Mode>
void launch_kernels(const device_lanes<T>& d, const kernel_launch<T>& k);

/// launch_kernels for the runtime mode.
template <class T>
void launch_kernels(kernels::lyapunov_mode mode, const device_lanes<T>& d, const kernel_launch<T>& k) {
  kernels::dispatch_lyapunov(mode, [&](auto m) { launch_kernels<T, decltype(m)::value>(d, k); });
}

}  // namespace rotorsweep::cuda
