// One call's lanes [begin, end) on one GPU: the buffers sized, the table uploaded, every part
// (piece or chunk) uploaded, launched and collected on its stream, following a launch_plan.
#pragma once

#include <cuda_runtime.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "cuda_check.hpp"
#include "device_buffers.hpp"
#include "launch.hpp"
#include "launch_plan.hpp"
#include "rotorsweep/backend.hpp"

namespace rotorsweep::cuda {

/// A stream with the events around its kernels.
struct lane_stream {
  cudaStream_t stream = nullptr;
  cudaEvent_t start = nullptr, stop = nullptr;
  void create(int priority) {
    check(cudaStreamCreateWithPriority(&stream, cudaStreamNonBlocking, priority),
          "cudaStreamCreateWithPriority");
    check(cudaEventCreate(&start), "cudaEventCreate");
    check(cudaEventCreate(&stop), "cudaEventCreate");
  }
  // Destroys what it holds; the first error, or success.
  cudaError_t release() {
    cudaError_t first = cudaSuccess;
    auto keep = [&](cudaError_t e) {
      if (first == cudaSuccess) first = e;
    };
    if (stream) keep(cudaStreamDestroy(stream));
    if (start) keep(cudaEventDestroy(start));
    if (stop) keep(cudaEventDestroy(stop));
    *this = {};
    return first;
  }
};

/// A stream with buffers of its own. Chunks alternate between two slots, so that one chunk's
/// results come back while the next chunk's kernel runs.
struct slot : lane_stream {
  device_buffers<double> d;
  device_buffers<float> f;
  device_buffers<double>& buffers(double*) { return d; }
  device_buffers<float>& buffers(float*) { return f; }
};

/// What the backend keeps per GPU between calls.
struct gpu_state {
  int device = 0;
  std::size_t wave_threads = 0;  // threads resident at once at full occupancy (2048 an SM)
  cudaEvent_t first = nullptr;   // before a pieced chunk's first kernel
  slot slots[2];
  std::vector<lane_stream> piece_streams;  // one a piece, made for a number of pieces
};

/// Runs one call's range; returns its kernel seconds.
template <class T>
double run_range(gpu_state& g, ensemble<T>& e, const trig_table<T>& t, const advance_request& req,
                 const gpu_launch_options& opts, std::size_t begin, std::size_t end);

extern template double run_range<double>(gpu_state&, ensemble<double>&, const trig_table<double>&,
                                         const advance_request&, const gpu_launch_options&, std::size_t,
                                         std::size_t);
extern template double run_range<float>(gpu_state&, ensemble<float>&, const trig_table<float>&,
                                        const advance_request&, const gpu_launch_options&, std::size_t,
                                        std::size_t);

}  // namespace rotorsweep::cuda
