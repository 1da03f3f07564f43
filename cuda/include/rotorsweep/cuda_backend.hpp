/// \file
/// The CUDA backend: the kernels compiled by nvcc, one thread per lane, lanes split over GPUs.
/// It registers itself with the backend registry; without a CUDA build the registered kind
/// says so when asked for.
#pragma once

#include <string>
#include <vector>

namespace rotorsweep {

/// One visible CUDA device.
struct gpu_info {
  int index;
  std::string name;
  double memory_gib;
  int sm_count;
  int major, minor;  // compute capability
};

/// True when this build contains the CUDA backend.
bool cuda_built();

/// Visible CUDA devices (empty without a driver, a GPU or a CUDA build).
std::vector<gpu_info> cuda_devices();

/// Registers the `cuda` kind: usable where a GPU is present; make() takes the options' gpus
/// (empty = all; each entry one contiguous lane range, so a device listed twice gets two) and
/// gpu launch options, and throws input_error when a device is missing or none is usable.
void register_cuda_backend();

/// Kernel-only lane-steps/s of the comparison kernel (one thread per lane, physical time,
/// sincos per blade per stage) on GPU 0, reference case, after 5 settling revolutions.
/// 0 without a CUDA build or GPU.
double cuda_baseline_lane_steps_per_s(std::size_t lanes, int steps_per_rev, int revs, bool single);

}  // namespace rotorsweep
