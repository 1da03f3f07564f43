// One place for the host/device annotation and the scalar stand-ins for the SIMD vocabulary,
// so the model is written once for double, float, xsimd batches and CUDA threads.
#pragma once

#include <cmath>
#include <type_traits>

#if defined(__CUDACC__)
#define ROTORSWEEP_HD __host__ __device__
#define ROTORSWEEP_INLINE __forceinline__
#define ROTORSWEEP_COLD __forceinline__  // a device call costs a stack frame
// A path so rare that the common one must not carry its registers (split contact steps).
#define ROTORSWEEP_RARE __noinline__
#else
#define ROTORSWEEP_HD
#define ROTORSWEEP_INLINE inline __attribute__((always_inline))
// A rare path kept out of line on the CPU, so that the common path around it keeps its
// registers (inlined, the contact-free step lost half its speed to spills).
#define ROTORSWEEP_COLD inline __attribute__((noinline))
#define ROTORSWEEP_RARE inline __attribute__((noinline))
#endif

namespace rotorsweep::kernels {

// For T = float/double these are found by ordinary lookup; for xsimd batches the batch
// overloads are found by argument-dependent lookup. The kernels never include xsimd.
ROTORSWEEP_HD ROTORSWEEP_INLINE double select(bool m, double a, double b) { return m ? a : b; }
ROTORSWEEP_HD ROTORSWEEP_INLINE float select(bool m, float a, float b) { return m ? a : b; }
ROTORSWEEP_HD ROTORSWEEP_INLINE bool any(bool m) { return m; }
ROTORSWEEP_HD ROTORSWEEP_INLINE bool all(bool m) { return m; }

}  // namespace rotorsweep::kernels

namespace rotorsweep::kernels {
ROTORSWEEP_HD ROTORSWEEP_INLINE bool any(int m) { return m != 0; }
ROTORSWEEP_HD ROTORSWEEP_INLINE bool all(int m) { return m != 0; }

// The fused a * b + c of a SIMD batch: xsimd::fma by argument-dependent lookup. An
// instruction-set translation unit whose xsimd computes fma as a plain a * b + c (xsimd 8's
// AVX-512F does) specialises this with the fused intrinsic: a plain a * b + c is fused by the
// compiler at one place and not at another, and then mul_add no longer pins the bits.
template <class T>
struct fused_multiply_add {
  ROTORSWEEP_HD ROTORSWEEP_INLINE static T apply(const T& a, const T& b, const T& c) { return fma(a, b, c); }
};

// a * b + c, fused on a GPU and for FMA-capable SIMD batches, as written on the host. Where
// one value is computed at several places (the matrix step inside and outside a screened
// window), a sum of two products written with it leaves the compiler no choice of which
// product to fuse, so every place gives the same bits.
template <class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T mul_add(const T& a, const T& b, const T& c) {
#if defined(__CUDA_ARCH__)
  return fma(a, b, c);
#else
  if constexpr (std::is_floating_point_v<T>)
    return a * b + c;
  else
    return fused_multiply_add<T>::apply(a, b, c);
#endif
}
// x86 maxpd semantics (the second operand when either is NaN), as xsimd's max on x86.
ROTORSWEEP_HD ROTORSWEEP_INLINE double max(double a, double b) { return a > b ? a : b; }
#if defined(__CUDA_ARCH__)
// One FMNMX instead of a compare and a select. It differs from the above only where b is NaN
// and a is not, which no max of the kernels meets (the observers' running maxima start finite
// and keep a NaN first operand out either way; a screen's operands are NaN together).
ROTORSWEEP_HD ROTORSWEEP_INLINE float max(float a, float b) { return fmaxf(a, b); }
#else
ROTORSWEEP_HD ROTORSWEEP_INLINE float max(float a, float b) { return a > b ? a : b; }
#endif
ROTORSWEEP_HD ROTORSWEEP_INLINE double select(int m, double a, double b) { return m ? a : b; }
ROTORSWEEP_HD ROTORSWEEP_INLINE float select(int m, float a, float b) { return m ? a : b; }
}  // namespace rotorsweep::kernels
