#include "simd_advance.hpp"

namespace rotorsweep::simd {
const kernel_table table_neon64 = make_table<xsimd::neon64>("neon64", "NEON (AArch64, 128-bit)");
}
