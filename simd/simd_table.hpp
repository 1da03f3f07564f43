// What each instruction-set translation unit exports to the dispatcher.
#pragma once

#include <cstddef>

#include "rotorsweep/backend.hpp"

namespace rotorsweep::simd {

struct kernel_table {
  const char* name;         // --simd-arch value
  const char* description;  // for info and meta.json
  std::size_t width_double, width_float;
  void (*advance_double)(ensemble<double>&, const trig_table<double>&, const advance_request&, int threads);
  void (*advance_float)(ensemble<float>&, const trig_table<float>&, const advance_request&, int threads);
};

// Defined in simd_<arch>.cpp, each compiled with its own instruction-set flags.
extern const kernel_table table_sse4_2;
extern const kernel_table table_avx2;
extern const kernel_table table_avx512f;
extern const kernel_table table_neon64;

}  // namespace rotorsweep::simd
