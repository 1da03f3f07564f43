/// \file
/// The CPU backends: the scalar double/float reference, one lane at a time, and the same
/// kernels on xsimd batches, one translation unit per instruction set, the best one the CPU
/// supports chosen at run time. Each registers itself with the backend registry.
#pragma once

namespace rotorsweep {

void register_scalar_backend();
void register_simd_backend();

}  // namespace rotorsweep
