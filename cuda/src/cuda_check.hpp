// Every CUDA call is checked; a failure names the call.
#pragma once

#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

namespace rotorsweep::cuda {

inline void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess)
    throw std::runtime_error(std::string("CUDA: ") + what + " failed: " + cudaGetErrorString(e));
}

}  // namespace rotorsweep::cuda
