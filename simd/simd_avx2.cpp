#include "simd_advance.hpp"

namespace rotorsweep::simd {
const kernel_table table_avx2 = make_table<xsimd::fma3<xsimd::avx2>>("avx2", "AVX2+FMA (256-bit)");
}
