#include "simd_advance.hpp"

namespace rotorsweep::simd {
const kernel_table table_sse4_2 = make_table<xsimd::sse4_2>("sse4.2", "SSE4.2 (128-bit)");
}
