// The comparison kernel of the CUDA benchmarks: what a straightforward port would do. One
// thread per lane, physical time, the paper's equations with sincos for every blade at every
// stage, hypot for the radius; no shared trigonometry, no pre-scaled coefficients.
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"

namespace rotorsweep {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess)
    throw std::runtime_error(std::string("CUDA: ") + what + " failed: " + cudaGetErrorString(e));
}

struct naive_params {
  double k, c, m, k1, mu, L, R, y0, wn;
};

template <class T>
__device__ void naive_rhs(const naive_params& p, T w, T t, const T* s, T* ds) {
  T fx = 0, fy = 0;
  for (int j = 0; j < 3; ++j) {
    T sn, cs;
    sincos(w * t + T(2.0943951023931954923) * j, &sn, &cs);
    const T rx = s[0] + T(p.L) * cs, ry = s[1] + T(p.y0) + T(p.L) * sn;
    const T rho = hypot(rx, ry);
    if (rho > T(p.R)) {
      const T P = T(p.k1) * (rho - T(p.R));
      const T vx = s[2] - T(p.L) * w * sn, vy = s[3] + T(p.L) * w * cs;
      const T vt = -ry * vx + rx * vy;
      const T sg = vt > T(0) ? T(1) : (vt < T(0) ? T(-1) : T(0));
      fx -= P / rho * (rx - T(p.mu) * sg * ry);
      fy -= P / rho * (T(p.mu) * sg * rx + ry);
    }
  }
  ds[0] = s[2];
  ds[1] = s[3];
  ds[2] = (fx - T(p.c) * s[2] - T(p.k) * s[0]) / T(p.m);
  ds[3] = (fy - T(p.c) * s[3] - T(p.k) * s[1]) / T(p.m);
}

template <class T>
__global__ void naive_kernel(naive_params p, const T* omega, T* state, long long lanes, int N, int revs) {
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i >= lanes) return;
  const T w = omega[i] * T(p.wn);
  const T h = T(6.283185307179586) / (T(N) * w);
  T s[4] = {state[4 * i], state[4 * i + 1], state[4 * i + 2], state[4 * i + 3]}, k1[4], k2[4], k3[4], k4[4],
    tmp[4];
  for (long long n = 0; n < static_cast<long long>(N) * revs; ++n) {
    const T t = T(n) * h;
    naive_rhs(p, w, t, s, k1);
    for (int c = 0; c < 4; ++c) tmp[c] = s[c] + T(0.5) * h * k1[c];
    naive_rhs(p, w, t + T(0.5) * h, tmp, k2);
    for (int c = 0; c < 4; ++c) tmp[c] = s[c] + T(0.5) * h * k2[c];
    naive_rhs(p, w, t + T(0.5) * h, tmp, k3);
    for (int c = 0; c < 4; ++c) tmp[c] = s[c] + h * k3[c];
    naive_rhs(p, w, t + h, tmp, k4);
    for (int c = 0; c < 4; ++c) s[c] += h / T(6) * (k1[c] + T(2) * k2[c] + T(2) * k3[c] + k4[c]);
  }
  for (int c = 0; c < 4; ++c) state[4 * i + c] = s[c];
}

template <class T>
double run_naive(std::size_t lanes, int N, int revs) {
  const kernels::model_params mp;  // the paper's reference case
  const naive_params p{mp.k, mp.c, mp.m, mp.k1, mp.mu, mp.L, mp.R, mp.y0, mp.omega_n()};
  std::vector<T> omega(lanes), state(4 * lanes, T(0));
  for (std::size_t i = 0; i < lanes; ++i)
    omega[i] = T(0.3 + 0.6 * double(i % 1024) / double(std::min<std::size_t>(lanes, 1024)));
  T *d_omega = nullptr, *d_state = nullptr;
  check(cudaMalloc(&d_omega, sizeof(T) * lanes), "cudaMalloc");
  check(cudaMalloc(&d_state, sizeof(T) * 4 * lanes), "cudaMalloc");
  check(cudaMemcpy(d_omega, omega.data(), sizeof(T) * lanes, cudaMemcpyHostToDevice), "cudaMemcpy");
  check(cudaMemcpy(d_state, state.data(), sizeof(T) * 4 * lanes, cudaMemcpyHostToDevice), "cudaMemcpy");
  const unsigned blocks = static_cast<unsigned>((lanes + 127) / 128);
  // Settle into contact (and warm up), then time with events.
  naive_kernel<T><<<blocks, 128>>>(p, d_omega, d_state, static_cast<long long>(lanes), N, 5);
  check(cudaGetLastError(), "naive_kernel launch");
  cudaEvent_t a, b;
  check(cudaEventCreate(&a), "cudaEventCreate");
  check(cudaEventCreate(&b), "cudaEventCreate");
  check(cudaEventRecord(a), "cudaEventRecord");
  naive_kernel<T><<<blocks, 128>>>(p, d_omega, d_state, static_cast<long long>(lanes), N, revs);
  check(cudaGetLastError(), "naive_kernel launch");
  check(cudaEventRecord(b), "cudaEventRecord");
  check(cudaEventSynchronize(b), "cudaEventSynchronize");
  float ms = 0;
  check(cudaEventElapsedTime(&ms, a, b), "cudaEventElapsedTime");
  cudaEventDestroy(a);
  cudaEventDestroy(b);
  cudaFree(d_omega);
  cudaFree(d_state);
  return double(lanes) * N * revs / (ms * 1e-3);
}

}  // namespace

double cuda_baseline_lane_steps_per_s(std::size_t lanes, int steps_per_rev, int revs, bool single) {
  check(cudaSetDevice(0), "cudaSetDevice");
  return single ? run_naive<float>(lanes, steps_per_rev, revs)
                : run_naive<double>(lanes, steps_per_rev, revs);
}

}  // namespace rotorsweep
