// Built when ROTORSWEEP_ENABLE_CUDA is off: the same interface, no devices.
#include <string>

#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"

namespace rotorsweep {

bool cuda_built() { return false; }
bool cuda_fast_float() { return false; }
int cuda_warp_batch() { return 0; }
bool cuda_lane_pool() { return false; }
cuda_launch_settings cuda_launches() { return {}; }
std::vector<gpu_info> cuda_devices() { return {}; }
std::unique_ptr<backend> make_cuda_backend(const std::vector<int>& gpus, std::size_t, std::size_t) {
  throw input_error(
      std::string(gpus.empty() ? "" : "--gpus: ") +
      "backend 'cuda' is not built into this rotorsweep (configure with -DROTORSWEEP_ENABLE_CUDA=ON)");
}

double cuda_baseline_lane_steps_per_s(std::size_t, int, int, bool) { return 0; }

}  // namespace rotorsweep
