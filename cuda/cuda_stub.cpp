// Built when ROTORSWEEP_ENABLE_CUDA is off: the same interface, no devices; asking for the
// backend names the option that builds it.
#include <string>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"

namespace rotorsweep {

bool cuda_built() { return false; }
std::vector<gpu_info> cuda_devices() { return {}; }
double cuda_baseline_lane_steps_per_s(std::size_t, int, int, bool) { return 0; }

void register_cuda_backend() {
  backend_kind k;
  k.name = "cuda";
  k.rank = 30;
  k.cpu_threads = false;
  k.usable = [] { return false; };
  k.make = [](const backend_options& o) -> std::unique_ptr<backend> {
    throw input_error(
        std::string(o.gpus.empty() ? "" : field("gpus") + ": ") +
        "backend 'cuda' is not built into this rotorsweep (configure with -DROTORSWEEP_ENABLE_CUDA=ON)");
  };
  k.variants = [](int) { return std::vector<backend_variant>{}; };
  k.describe = [] { return std::vector<std::string>{"GPUs: none (built without CUDA)"}; };
  register_backend(std::move(k));
}

}  // namespace rotorsweep
