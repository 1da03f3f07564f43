/// \file
/// The vectorised CPU backend: the same kernels on xsimd batches, one translation unit per
/// instruction set, the best one the CPU supports chosen at run time.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "rotorsweep/backend.hpp"

namespace rotorsweep {

/// One instruction set compiled into this build.
struct simd_arch_info {
  std::string name;         // value of --simd-arch: sse4.2, avx2, avx512f, neon64
  std::string description;  // e.g. "AVX2+FMA (256-bit)"
  std::size_t width_double, width_float;  // lanes per batch
  bool supported;           // by this CPU
};

/// Instruction sets compiled in, best first.
std::vector<simd_arch_info> simd_archs();

/// The SIMD backend on `arch` (empty = the best the CPU supports). nullptr when no compiled
/// instruction set runs here and none was asked for; input_error for an unknown name or one
/// the CPU lacks.
std::unique_ptr<backend> make_simd_backend(int threads, const std::string& arch);

}  // namespace rotorsweep
