#include <xsimd/xsimd.hpp>

#include "rotorsweep/kernels/core/config.hpp"

namespace rotorsweep::kernels {
// xsimd 8's AVX-512F has no fused fma (it computes a * b + c): without these, a lane's bits
// depended on whether its batch neighbours took the stages (the runaway and pixel-equals-
// sweep tests caught it on an AVX-512 machine).
template <>
struct fused_multiply_add<xsimd::batch<double, xsimd::avx512f>> {
  using B = xsimd::batch<double, xsimd::avx512f>;
  static B apply(const B& a, const B& b, const B& c) { return _mm512_fmadd_pd(a, b, c); }
};
template <>
struct fused_multiply_add<xsimd::batch<float, xsimd::avx512f>> {
  using B = xsimd::batch<float, xsimd::avx512f>;
  static B apply(const B& a, const B& b, const B& c) { return _mm512_fmadd_ps(a, b, c); }
};
}  // namespace rotorsweep::kernels

#include "simd_advance.hpp"

namespace rotorsweep::simd {
const kernel_table table_avx512f = make_table<xsimd::avx512f>("avx512f", "AVX-512F (512-bit)");
}
