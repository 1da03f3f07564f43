#include "rotorsweep/builtin_backends.hpp"

#include <mutex>

#include "rotorsweep/cpu_backends.hpp"
#include "rotorsweep/cuda_backend.hpp"

namespace rotorsweep {

void register_builtin_backends() {
  static std::once_flag once;
  std::call_once(once, [] {
    register_scalar_backend();
    register_simd_backend();
    register_cuda_backend();
  });
}

}  // namespace rotorsweep
