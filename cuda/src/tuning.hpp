// The CUDA kernels' tuning: what only a maintainer changes, measured on an H100
// (docs/performance.md has the figures and the variants that lost).
#pragma once

#include "rotorsweep/kernels/rotor/trig.hpp"

namespace rotorsweep::cuda {

/// When a batched warp's waiting threads take the stages, and how far a moving thread goes
/// per turn (warp_batch.hpp).
struct batch_schedule {
  int batch;  // go once this many threads wait (or every thread still in the revolution does)
  int wait;   // go once a thread has waited this many of the warp's turns
  int run;    // cleared windows a moving thread takes in one turn (at least 1)
};

struct kernel_tuning {
  int block_size = 128;
  // Steps per screened window, as on the CPU: a thread whose window clears takes its four
  // matrix steps unscreened.
  int window = kernels::window_steps;
  // Batches of 4 ran 2-8 % faster than 8 and 16, and 1.17-1.48x lockstep.
  batch_schedule batch{4, 4, 4};
  // Blocks per SM that a kernel must fit, so that ptxas caps its registers at
  // 65536 / (blocks x block_size). Double plain and twin are latency-bound at the 3 blocks
  // their 150-170 registers allow: at 4 they ran 1.13-1.15x faster. Float keeps 6 (at most
  // 80 registers); one tangent vector gets 4 (1.30x in double); four tangent vectors are
  // left to ptxas (230 registers do not fit 128 without heavy spills).
  int min_blocks_double = 4;
  int min_blocks_float = 6;
  int min_blocks_tangent = 4;
  int min_blocks_variational = 1;
};

inline constexpr kernel_tuning tuning{};

}  // namespace rotorsweep::cuda
