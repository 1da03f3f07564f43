/// \file
/// The CUDA backend: kernels/ compiled by nvcc, one thread per lane, lanes split over GPUs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rotorsweep/backend.hpp"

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

/// True when the CUDA float kernels divide and take square roots with nvcc's fast,
/// within-2-ulp instructions (ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT) instead of correctly
/// rounded ones. Double kernels are correctly rounded either way.
bool cuda_fast_float();

/// The threads of a CUDA warp that wait for each other and take the RK4 stages together
/// (ROTORSWEEP_CUDA_BATCH; kernels/warp_batch.hpp), or 0 where the warps run in lockstep.
/// Each lane's bits depend on its own state alone either way; a batched and a lockstep build
/// differ at the rounding level (nvcc fuses a few multiply-adds differently in the two).
int cuda_warp_batch();

/// True when this build's plain CUDA kernels pool a block's lanes in shared memory and hand
/// them to its threads as work items (ROTORSWEEP_ENABLE_CUDA_POOL; kernels/lane_pool.hpp)
/// instead of running them as batched warps. Off by default: slower on an H100.
bool cuda_lane_pool();

/// How this build sends a call's lanes through a GPU (ROTORSWEEP_CUDA_PIECES and the
/// settings beside it): in up to max_pieces pipelined pieces of at least piece_wave of a full
/// wave of threads, each on its own stream when piece_streams, the plain mode's revolutions
/// rev_chunk a launch (0: all of a call's); max_pieces 0 sends a call in one launch.
struct cuda_launch_settings {
  int max_pieces = 0;
  double piece_wave = 0;
  bool piece_streams = false;
  int rev_chunk = 0;
};
cuda_launch_settings cuda_launches();

/// Visible CUDA devices (empty without a driver, a GPU or a CUDA build).
std::vector<gpu_info> cuda_devices();

/// The CUDA backend on the listed devices (empty = all); each entry takes one contiguous lane
/// range, so a device listed twice gets two. input_error when a device is missing or none is
/// usable.
/// max_chunk_lanes > 0 caps the lanes per transfer (tests use it to force several chunks).
/// piece_lanes > 0 sends a chunk through in pieces of that many lanes, so that one piece's
/// transfers overlap the others' kernels (the same bytes; tests use it); 0 chooses: pieces of
/// at least ROTORSWEEP_CUDA_PIECE_WAVE (0.5) of a full wave of the GPU's threads, at most
/// ROTORSWEEP_CUDA_MAX_PIECES (8), or the chunk whole in a build with ROTORSWEEP_CUDA_PIECES=0.
std::unique_ptr<backend> make_cuda_backend(const std::vector<int>& gpus, std::size_t max_chunk_lanes = 0,
                                           std::size_t piece_lanes = 0);

/// Kernel-only lane-steps/s of the comparison kernel (one thread per lane, physical time,
/// sincos per blade per stage) on GPU 0, reference case, after 5 settling revolutions.
/// 0 without a CUDA build or GPU.
double cuda_baseline_lane_steps_per_s(std::size_t lanes, int steps_per_rev, int revs, bool single);

}  // namespace rotorsweep
