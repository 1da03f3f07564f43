#include "rotorsweep/backend.hpp"

#include <thread>

#include "rotorsweep/error.hpp"

namespace rotorsweep {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc == 0 ? 1 : static_cast<int>(hc);
}

std::vector<std::string> available_backends() { return {"scalar"}; }

std::unique_ptr<backend> make_backend(const backend_options& opts) {
  if (opts.threads < 0) throw input_error("--threads must be >= 0 (0 = all cores)");
  if (opts.name == "auto" || opts.name == "scalar") return make_scalar_backend(opts.threads);
  if (opts.name == "simd" || opts.name == "cuda")
    throw input_error("backend '" + opts.name + "' is not built into this rotorsweep (available: scalar)");
  throw input_error("unknown backend '" + opts.name + "' (known: auto, scalar, simd, cuda)");
}

}  // namespace rotorsweep
