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
  register_backend({.name = "cuda",
                    .rank = 30,
                    .cpu_threads = false,
                    .usable = [] { return false; },
                    .make = [](const backend_options& o) -> std::unique_ptr<backend> {
                      throw input_error((o.gpus.empty() ? std::string() : field("gpus") + ": ") +
                                        "backend 'cuda' is not built into this rotorsweep (configure with "
                                        "-DROTORSWEEP_ENABLE_CUDA=ON)");
                    },
                    .variants = [](int) { return std::vector<backend_variant>{}; },
                    .describe = [] { return std::vector<std::string>{"GPUs: none (built without CUDA)"}; }});
}

}  // namespace rotorsweep
