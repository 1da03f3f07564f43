// The CUDA kernels: one thread per lane (or per base and twin), the lane's state,
// coefficients and observers in registers for a whole launch of revolutions, the stage
// trigonometry read from one table that every thread of a warp reads at the same address.
#pragma once

#include <cuda_runtime.h>

#include <type_traits>

#include "launch.hpp"
#include "rotorsweep/kernels/models/model_list.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"
#include "tuning.hpp"
#include "warp_batch.hpp"

namespace rotorsweep::cuda {

template <class T, kernels::lyapunov_mode Mode>
constexpr int min_blocks = kernels::tangents_of(Mode) == 4   ? tuning.min_blocks_variational
                           : kernels::tangents_of(Mode) == 1 ? tuning.min_blocks_tangent
                           : sizeof(T) == 8                  ? tuning.min_blocks_double
                                                             : tuning.min_blocks_float;

// Split: the kernel of --contact-steps split (its steps that cross are split).
template <bool Split>
using schedule_of = warp_schedule<std::conditional_t<Split, device_split_reads, device_reads>>;

template <kernels::contact_law Law, int Blades, kernels::lyapunov_mode Mode, bool Split, class T>
__global__ void __launch_bounds__(tuning.block_size, min_blocks<T, Mode>)
    advance_kernel(device_lanes<T> d, const T* __restrict__ table, int blades, int N, int revs, T eps) {
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  // The warp's threads with a lane take their steps in batches (warp_batch.hpp).
  const schedule_of<Split> warp{__ballot_sync(0xffffffffu, i < d.lanes)};
  if (i < d.lanes)
    kernels::advance_lane<Law, Blades, Mode, tuning.window>(d.soa, i, table, blades, N, revs, d.out, eps,
                                                            warp);
}

// The twin method with pixel i's base in thread 2i and its twin in thread 2i + 1: both run
// the base revolution on their own state (the twin is just another trajectory), and at a
// section the twin takes its base's state with one shuffle and renormalises. A warp holds 16
// pixels instead of 32, and a pixel's base and twin meet the ring at the same steps, so fewer
// of a warp's steps diverge into the stages (1.28-1.39x over one thread stepping the base and
// then the twin). Per trajectory the arithmetic is advance_lane's.
template <kernels::contact_law Law, int Blades, bool Split, class T>
__global__ void __launch_bounds__(tuning.block_size, min_blocks<T, kernels::lyapunov_mode::twin>)
    twin_pairs_kernel(device_lanes<T> d, const T* __restrict__ table, int blades, int N, int revs, T eps) {
  const long long t = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  const long long i = t >> 1;
  const bool twin = (t & 1) != 0;
  // A pair is active or idle as a whole; the shuffles name only the active threads.
  const unsigned active = __ballot_sync(0xffffffffu, i < d.lanes);
  if (i >= d.lanes) return;
  const schedule_of<Split> warp{active};
  const auto& s0 = d.soa;
  const kernels::lane_coeffs<T> p = kernels::load_lane_coeffs(s0, i);
  kernels::state4<T> s = twin ? kernels::state4<T>{s0.tx[i], s0.ty[i], s0.tvx[i], s0.tvy[i]}
                              : kernels::state4<T>{s0.x[i], s0.y[i], s0.vx[i], s0.vy[i]};
  kernels::step_observers<T> ob{s0.max_force_h[i], s0.max_r2[i], T(0)};
  const auto lin = kernels::make_linear_rk4(p);
  double logs = twin ? s0.log_sum[i] : 0.0;
  for (int r = 0; r < revs; ++r) {
    kernels::base_revolution<Law, Blades, tuning.window>(s, ob, p, lin, table, blades, N, warp);
    // close_revolution for the base only: a twin is judged by its distance.
    const bool ok = kernels::lane_ok(s, p);
    if (!twin) kernels::poison_lanes(s, ok);
    const kernels::state4<T> base{__shfl_xor_sync(active, s.x, 1), __shfl_xor_sync(active, s.y, 1),
                                  __shfl_xor_sync(active, s.vx, 1), __shfl_xor_sync(active, s.vy, 1)};
    if (twin)
      kernels::renormalise_twin(base, s, logs, p.inv_dl, p.inv_dv, eps);
    else
      d.out.record(i, r, s.x, s.y, s.vx, s.vy, ob.contact, ok);
  }
  if (twin) {
    s0.tx[i] = s.x;
    s0.ty[i] = s.y;
    s0.tvx[i] = s.vx;
    s0.tvy[i] = s.vy;
    s0.log_sum[i] = logs;
  } else {
    kernels::store_lane(s0, i, s, ob);
  }
}

// A plain model (kernels/core/plain_model.hpp): one thread per lane, its twin (twin mode) in
// the same thread, the state and coefficients in registers for the launch's sections.
template <class M, kernels::lyapunov_mode Mode, class T>
__global__ void __launch_bounds__(tuning.block_size) plain_kernel(device_lanes<T> d, int N, int revs, T eps) {
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i < d.lanes) kernels::advance_plain_lane<M, Mode>(d.soa, i, N, revs, d.out, eps);
}

// Every law and blade count of one precision and mode (launch.hpp), and every plain model;
// instantiated by the generated units of launch_kernels.cu.in.
template <class T, kernels::lyapunov_mode Mode>
void launch_kernels(const device_lanes<T>& d, const kernel_launch<T>& k) {
  if (k.model != kernels::rotor_model) {
    const auto blocks = static_cast<unsigned>((k.lanes + tuning.block_size - 1) / tuning.block_size);
    kernels::dispatch_plain_model(k.model, [&](auto m) {
      plain_kernel<decltype(m), Mode, T>
          <<<blocks, tuning.block_size, 0, k.stream>>>(d, k.steps_per_rev, k.revs, k.eps);
    });
    return;
  }
  const std::size_t threads = Mode == kernels::lyapunov_mode::twin ? 2 * k.lanes : k.lanes;
  const auto blocks = static_cast<unsigned>((threads + tuning.block_size - 1) / tuning.block_size);
  auto launch = [&](auto split) {
    constexpr bool S = decltype(split)::value;
    kernels::dispatch_model(k.law, k.blades, [&](auto law, auto blades) {
      constexpr auto L = decltype(law)::value;
      constexpr int B = decltype(blades)::value;
      if constexpr (Mode == kernels::lyapunov_mode::twin)
        twin_pairs_kernel<L, B, S, T><<<blocks, tuning.block_size, 0, k.stream>>>(
            d, k.table, k.blades, k.steps_per_rev, k.revs, k.eps);
      else
        advance_kernel<L, B, Mode, S, T><<<blocks, tuning.block_size, 0, k.stream>>>(
            d, k.table, k.blades, k.steps_per_rev, k.revs, k.eps);
    });
  };
  if (k.split)
    launch(std::true_type{});
  else
    launch(std::false_type{});
}

}  // namespace rotorsweep::cuda
