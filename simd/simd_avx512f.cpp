#include "simd_advance.hpp"

namespace rotorsweep::simd {
const kernel_table table_avx512f = make_table<xsimd::avx512f>("avx512f", "AVX-512F (512-bit)");
}
