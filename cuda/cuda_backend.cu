// The CUDA backend: kernels/ compiled unchanged by nvcc, one thread per lane with the state,
// coefficients and observers in registers for a whole chunk of revolutions, the stage
// trigonometry read from one table that every thread of a warp reads at the same address
// (a broadcast). Lanes are split over the GPUs and go through each in chunks that fit its
// memory. Every CUDA call and launch is checked and a failure names the call.
#include <cuda_runtime.h>

#include <algorithm>
#include <atomic>
#if defined(ROTORSWEEP_CUDA_PINNED)
#include <chrono>
#include <cstdio>
#endif
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/kernels/integrate.hpp"
#include "rotorsweep/kernels/lane_pool.hpp"

namespace rotorsweep {

namespace {

void check(cudaError_t e, const char* what, const char* file, int line) {
  if (e != cudaSuccess)
    throw std::runtime_error(std::string("CUDA: ") + what + " failed: " + cudaGetErrorString(e) + " (" +
                             file + ":" + std::to_string(line) + ")");
}
#define ROTORSWEEP_CUDA(call) check((call), #call, __FILE__, __LINE__)

constexpr int block_size = 128;
// Steps per screened window on the GPU: kernels::window_steps, as on the CPU (a thread whose
// window clears takes its four matrix steps unscreened). On an H100 against one screen per
// step: plain 1.04x (double) and 1.02x (float), twin 1.09x and 1.07x, the 1024 x 1024 map
// 37.0 s -> 33.9 s with the same bytes. 1 screens every step by itself (for A/B builds).
#ifndef ROTORSWEEP_CUDA_WINDOW
#define ROTORSWEEP_CUDA_WINDOW 4
#endif
constexpr int gpu_window = ROTORSWEEP_CUDA_WINDOW;
// Blocks of block_size threads per SM that a kernel must fit, so ptxas caps its registers
// at 65536 / (blocks x block_size). The plain and twin double kernels are latency-bound at
// the 3 blocks their 150-170 registers allow: capped at 128 (4 blocks, a few spills to L1)
// they ran 1.15x and 1.13x faster on an H100 and the 1024 x 1024 map 40.9 s -> 37.3 s. The
// float ones keep 6 blocks (at most 80 registers; 76 and 80 with no spill worth the name):
// at 5 blocks (84 registers) the plain one ran 5 % slower than at 6 (79); 5 blocks for
// double ran 3 % slower than 4. The one-tangent kernels get 4 blocks too (double: 198 -> 128
// registers, 1.30x; float already fits 4); the four-tangent (variational) ones are left to
// ptxas (at 4 blocks double ran 0.85x: 230 registers do not fit 128 without heavy spills).
// Set at configure time for occupancy A/B builds (bench/RESULTS.md).
#ifndef ROTORSWEEP_CUDA_MIN_BLOCKS_DOUBLE
#define ROTORSWEEP_CUDA_MIN_BLOCKS_DOUBLE 4
#endif
#ifndef ROTORSWEEP_CUDA_MIN_BLOCKS_FLOAT
#define ROTORSWEEP_CUDA_MIN_BLOCKS_FLOAT 6
#endif
#ifndef ROTORSWEEP_CUDA_MIN_BLOCKS_TANGENT
#define ROTORSWEEP_CUDA_MIN_BLOCKS_TANGENT 4
#endif
#ifndef ROTORSWEEP_CUDA_MIN_BLOCKS_VARIATIONAL
#define ROTORSWEEP_CUDA_MIN_BLOCKS_VARIATIONAL 1
#endif
// Pipelined pieces (bench/RESULTS.md): a call's lanes go through the GPU in at most
// gpu_max_pieces pieces, each of at least gpu_piece_wave of a full wave of threads
// (ROTORSWEEP_CUDA_PIECES=0: whole). With ROTORSWEEP_CUDA_PIECE_STREAMS (0: two streams take
// turns) every piece gets its own stream, the first piece the highest priority, and all
// pieces go to the GPU at once, so that a free SM takes the next block of the earliest piece
// that has one; with ROTORSWEEP_CUDA_REV_CHUNK = r > 0 (0: all of a call's) a piece's
// revolutions go in launches of r. A launch's last blocks leave SMs idle until they end (at
// 1M lanes the kernel ran 7 % slower a lane-step than at 4M); shorter launches of several
// pieces side by side fill that drain, but each launch's end makes a warp wait for its
// slowest thread, which the revolutions back to back avoid: on an H100 at 1M lanes launches
// of 4 ran 1.04x kernel-only, of 2 1.02x, of 1 1.00x (bench/RESULTS.md).
#ifndef ROTORSWEEP_CUDA_PIECES
#define ROTORSWEEP_CUDA_PIECES 1
#endif
#ifndef ROTORSWEEP_CUDA_MAX_PIECES
#define ROTORSWEEP_CUDA_MAX_PIECES 8
#endif
#ifndef ROTORSWEEP_CUDA_PIECE_WAVE
#define ROTORSWEEP_CUDA_PIECE_WAVE 0.5
#endif
#ifndef ROTORSWEEP_CUDA_PIECE_STREAMS
#define ROTORSWEEP_CUDA_PIECE_STREAMS 1
#endif
#ifndef ROTORSWEEP_CUDA_REV_CHUNK
#define ROTORSWEEP_CUDA_REV_CHUNK 4
#endif
constexpr bool gpu_pieces = ROTORSWEEP_CUDA_PIECES != 0;
constexpr bool gpu_piece_streams = ROTORSWEEP_CUDA_PIECE_STREAMS != 0;
constexpr std::size_t gpu_max_pieces = ROTORSWEEP_CUDA_MAX_PIECES;
constexpr int gpu_rev_chunk = ROTORSWEEP_CUDA_REV_CHUNK;
constexpr double gpu_piece_wave = ROTORSWEEP_CUDA_PIECE_WAVE;
template <class T, kernels::lyapunov_mode Mode>
constexpr int min_blocks = kernels::tangents_of(Mode) == 4   ? ROTORSWEEP_CUDA_MIN_BLOCKS_VARIATIONAL
                           : kernels::tangents_of(Mode) == 1 ? ROTORSWEEP_CUDA_MIN_BLOCKS_TANGENT
                           : sizeof(T) == 8                  ? ROTORSWEEP_CUDA_MIN_BLOCKS_DOUBLE
                                                             : ROTORSWEEP_CUDA_MIN_BLOCKS_FLOAT;

#if defined(ROTORSWEEP_CUDA_PINNED)
// Host ranges page-locked for one call and unlocked when it ends (after its copies: the
// destructor waits for the device). A range whose pages another range already locked is
// left to the driver's staging path.
struct pinned_ranges {
  std::vector<void*> ptrs;
  double bytes = 0;
  void add(void* p, std::size_t size) {
    if (size == 0) return;
    const cudaError_t r = cudaHostRegister(p, size, cudaHostRegisterPortable);
    if (r == cudaErrorHostMemoryAlreadyRegistered) {
      cudaGetLastError();
      return;
    }
    check(r, "cudaHostRegister", __FILE__, __LINE__);
    ptrs.push_back(p);
    bytes += double(size);
  }
  ~pinned_ranges() {
    cudaDeviceSynchronize();
    for (void* p : ptrs) cudaHostUnregister(p);
    cudaGetLastError();
  }
};
#endif

template <class T>
struct device_lanes {
  kernels::soa_lanes<T> soa;
  kernels::lane_outputs<T> out;
  long long lanes;
};

template <kernels::contact_law Law, int Blades, kernels::lyapunov_mode Mode, class T>
__global__ void __launch_bounds__(block_size, min_blocks<T, Mode>)
    advance_kernel(device_lanes<T> d, const T* __restrict__ table, int blades, int N, int revs, T eps) {
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  // The warp's threads with a lane take their steps in batches (kernels::warp_revolution).
  const unsigned warp = __ballot_sync(0xffffffffu, i < d.lanes);
  if (i < d.lanes)
    kernels::advance_lane<Law, Blades, Mode, gpu_window>(d.soa, i, table, blades, N, revs, d.out, eps, warp);
}

#if defined(ROTORSWEEP_CUDA_TURNS)
// An A/B build's (bench/RESULTS.md): the plain mode's warps in turns of one probe
// (kernels/warp_turns.hpp), the table's parts as offsets in the parameters.
template <kernels::contact_law Law, int Blades, class T>
__global__ void __launch_bounds__(block_size, min_blocks<T, kernels::lyapunov_mode::none>)
    turns_kernel(device_lanes<T> d, kernels::turn_tables<T> tb, int blades, int N, int revs) {
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i < d.lanes)
    kernels::advance_lane_in_turns<Law, Blades, gpu_window>(d.soa, i, tb, blades, N, revs, d.out);
}
#endif

// The twin method with pixel i's base in thread 2i and its twin in thread 2i + 1: both run
// the base revolution on their own state (the twin is just another trajectory), and at a
// section the twin takes its base's state with one shuffle and renormalises. A warp holds 16
// pixels instead of 32, and a pixel's base and twin meet the ring at the same steps, so fewer
// of a warp's steps diverge into the stages: on an H100 the twin method ran 1.39x (double) and
// 1.28x (float) faster than with one thread stepping the base and then the twin, and the
// 1024 x 1024 map took 42.9 s instead of 63.8 s. Per trajectory the arithmetic is
// advance_lane's.
template <kernels::contact_law Law, int Blades, class T>
__global__ void __launch_bounds__(block_size, min_blocks<T, kernels::lyapunov_mode::twin>)
    twin_pairs_kernel(device_lanes<T> d, const T* __restrict__ table, int blades, int N, int revs, T eps) {
  const long long t = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  const long long i = t >> 1;
  const bool twin = (t & 1) != 0;
  // A pair is active or idle as a whole; the shuffles name only the active threads.
  const unsigned active = __ballot_sync(0xffffffffu, i < d.lanes);
  if (i >= d.lanes) return;
  const auto& s0 = d.soa;
  const kernels::lane_coeffs<T> p = kernels::load_lane_coeffs(s0, i);
  kernels::state4<T> s = twin ? kernels::state4<T>{s0.tx[i], s0.ty[i], s0.tvx[i], s0.tvy[i]}
                              : kernels::state4<T>{s0.x[i], s0.y[i], s0.vx[i], s0.vy[i]};
  kernels::step_observers<T> ob{s0.max_force_h[i], s0.max_r2[i], T(0)};
  const auto lin = kernels::make_linear_rk4(p);
  T logs(0);
  for (int r = 0; r < revs; ++r) {
    kernels::base_revolution<Law, Blades, gpu_window>(s, ob, p, lin, table, blades, N, active);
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
    s0.log_sum[i] += static_cast<double>(logs);
  } else {
    kernels::store_lane(s0, i, s, ob);
  }
}

// Pooled lanes (kernels/lane_pool.hpp), for the plain kernels where the build asks for them
// (ROTORSWEEP_ENABLE_CUDA_POOL): a block's pool_lanes lanes live in shared memory; every round
// each lane still in its revolutions is one item, those that wait for the stages on the first
// threads, the others behind them from the next whole warp on (one warp more than lanes, so
// that an item never waits for a thread). Three barriers a round: the lists are built, the
// items taken, the lanes written back. On an H100 it ran 21 of 32 threads per warp against the
// batched warps' 13 and 15 % fewer instructions, but its warps waited at the barriers (36 % of
// their stall samples) and it was slower, kernel only 1.44e11 against 1.55e11 in float and
// 7.1e10 against 8.7e10 in double (one barrier a round, with appends by atomics, was slower
// still; bench/RESULTS.md). Off by default.
#ifndef ROTORSWEEP_CUDA_POOL
#define ROTORSWEEP_CUDA_POOL 0
#endif
#if ROTORSWEEP_CUDA_POOL
constexpr int pool_lanes = 128;
constexpr int pool_threads = pool_lanes + 32;
constexpr int pool_warps = pool_threads / 32;
template <class T>
constexpr int pool_min_blocks = sizeof(T) == 8 ? 3 : 5;

// The lanes of a pool, [field][lane]: state, observers, coefficients, the matrix step.
template <class T>
struct pool_storage {
  T s[4][pool_lanes];
  T ob[3][pool_lanes];
  T coeffs[kernels::coeff_count][pool_lanes];
  T lin[9][pool_lanes];
  int n[pool_lanes];
  int meta[pool_lanes];         // dirty | wants << 3 | revolution << 4
  short list[2][pool_threads];  // lanes that wait for the stages, lanes that move
  int count[2][pool_warps];
};

template <kernels::contact_law Law, int Blades, class T>
__global__ void __launch_bounds__(pool_threads, pool_min_blocks<T>)
    pool_kernel(device_lanes<T> d, const T* __restrict__ table, int blades, int N, int revs) {
  __shared__ pool_storage<T> m;
  constexpr kernels::pool_schedule b = kernels::cuda_pool_schedule;
  const int t = threadIdx.x;
  const long long base = static_cast<long long>(blockIdx.x) * pool_lanes;
  const int nl = static_cast<int>(d.lanes - base < pool_lanes ? d.lanes - base : pool_lanes);
  const auto tb = kernels::make_batch_tables<Blades>(table, blades, N);
  if (t < pool_lanes) {
    if (t < nl) {
      const long long i = base + t;
      const kernels::lane_coeffs<T> p = kernels::load_lane_coeffs(d.soa, i);
      int f = 0;
#define ROTORSWEEP_POOL_STORE(name) m.coeffs[f++][t] = p.name;
      ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_POOL_STORE)
#undef ROTORSWEEP_POOL_STORE
      const auto l = kernels::make_linear_rk4(p);
      const T lv[9] = {l.dxx, l.dxv, l.dvx, l.dvv, l.sx, l.sv, l.sm, l.wx, l.wv};
      for (int k = 0; k < 9; ++k) m.lin[k][t] = lv[k];
      m.s[0][t] = d.soa.x[i];
      m.s[1][t] = d.soa.y[i];
      m.s[2][t] = d.soa.vx[i];
      m.s[3][t] = d.soa.vy[i];
      m.ob[0][t] = d.soa.max_force_h[i];
      m.ob[1][t] = d.soa.max_r2[i];
      m.ob[2][t] = T(0);
      m.meta[t] = 0;
    } else {
      m.meta[t] = revs << 4;  // no lane: never in its revolutions
    }
    m.n[t] = 0;
  }
  const int warp = t / 32, bit = t % 32;
  const unsigned below = (1u << bit) - 1u;
  for (;;) {
    __syncthreads();  // the last round's items are written back
    bool stage = false, move = false;
    if (t < pool_lanes && (m.meta[t] >> 4) < revs) (((m.meta[t] >> 3) & 1) ? stage : move) = true;
    const unsigned bs = __ballot_sync(~0u, stage), bm = __ballot_sync(~0u, move);
    if (bit == 0) {
      m.count[0][warp] = __popc(bs);
      m.count[1][warp] = __popc(bm);
    }
    __syncthreads();
    int S = 0, M = 0, so = 0, mo = 0;
    for (int w = 0; w < pool_warps; ++w) {
      const int cs = m.count[0][w], cm = m.count[1][w];
      if (w < warp) so += cs, mo += cm;
      S += cs;
      M += cm;
    }
    if (stage) m.list[0][so + __popc(bs & below)] = static_cast<short>(t);
    if (move) m.list[1][mo + __popc(bm & below)] = static_cast<short>(t);
    __syncthreads();
    if (S + M == 0) break;
    const int first_move = (S + 31) / 32 * 32;  // the movers start at a whole warp
    int j = -1;
    if (t < S)
      j = m.list[0][t];
    else if (t >= first_move && t - first_move < M)
      j = m.list[1][t - first_move];
    if (j < 0) continue;
    const long long i = base + j;
    kernels::lane_coeffs<T> p;
    int f = 0;
#define ROTORSWEEP_POOL_LOAD(name) p.name = m.coeffs[f++][j];
    ROTORSWEEP_COEFF_FIELDS(ROTORSWEEP_POOL_LOAD)
#undef ROTORSWEEP_POOL_LOAD
    const kernels::linear_rk4<T> l{m.lin[0][j], m.lin[1][j], m.lin[2][j], m.lin[3][j], m.lin[4][j],
                                   m.lin[5][j], m.lin[6][j], m.lin[7][j], m.lin[8][j]};
    kernels::state4<T> s{m.s[0][j], m.s[1][j], m.s[2][j], m.s[3][j]};
    kernels::step_observers<T> ob{m.ob[0][j], m.ob[1][j], m.ob[2][j]};
    const int meta = m.meta[j];
    kernels::batch_place q;
    q.n = m.n[j];
    q.dirty = meta & 7;
    q.wants = ((meta >> 3) & 1) != 0;
    int rev = meta >> 4;
    if (kernels::pool_item<Blades, gpu_window>(
            q, s, ob, p, l, tb, blades, N, b, [&] { kernels::linear_update(s, l); },
            [&](const T* t0, const T* th, const T* t1, T& f0) {
              kernels::rk4_stages<Law, Blades>(s, p, t0, th, t1, blades, f0);
            }))
      kernels::pool_next_revolution(
          q, rev, s, ob, p,
          [&](int r, const kernels::state4<T>& st, const kernels::step_observers<T>& o, bool ok) {
            d.out.record(i, r, st.x, st.y, st.vx, st.vy, o.contact, ok);
          });
    m.s[0][j] = s.x;
    m.s[1][j] = s.y;
    m.s[2][j] = s.vx;
    m.s[3][j] = s.vy;
    m.ob[0][j] = ob.max_force_h;
    m.ob[1][j] = ob.max_r2;
    m.ob[2][j] = ob.contact;
    m.n[j] = q.n;
    m.meta[j] = q.dirty | (q.wants ? 8 : 0) | (rev << 4);
  }
  if (t < nl) {
    const long long i = base + t;
    d.soa.x[i] = m.s[0][t];
    d.soa.y[i] = m.s[1][t];
    d.soa.vx[i] = m.s[2][t];
    d.soa.vy[i] = m.s[3][t];
    d.soa.max_force_h[i] = m.ob[0][t];
    d.soa.max_r2[i] = m.ob[1][t];
  }
}
#endif

// Device memory of one GPU for one precision, grown on demand and kept between calls.
template <class T>
struct gpu_buffers {
  std::size_t lanes = 0;
  int sections = -1;
  std::size_t table_n = 0;
  // x, y, vx, vy, coeffs..., max_force_h, max_r2, tx, ty, tvx, tvy, tangent[16]: [nf][lanes]
  T* fields = nullptr;
  double* counts = nullptr;  // contact, observed, log_sum, log_r[4]: [nc][lanes]
  unsigned char* flag = nullptr;
  T* sections_data = nullptr;
  T* table = nullptr;
  // The coefficients on the device: whose (the ensemble's coeff_version tag) and which lanes.
  std::uint64_t coeff_tag = 0;
  std::size_t coeff_first = 0, coeff_lanes = 0;
  static constexpr int nf = 26 + kernels::coeff_count;
  static constexpr int nc = 7;

  void release() {
    cudaFree(fields);
    cudaFree(counts);
    cudaFree(flag);
    cudaFree(sections_data);
    cudaFree(table);
    fields = nullptr;
    counts = nullptr;
    flag = nullptr;
    sections_data = nullptr;
    table = nullptr;
    lanes = 0;
    sections = -1;
    table_n = 0;
    coeff_tag = 0;
  }
  // Keeps a buffer of at least n lanes with s sections; reallocates to exactly n otherwise.
  void ensure(std::size_t n, int s, std::size_t tn) {
    if (n > lanes || s != sections) {
      release();
      ROTORSWEEP_CUDA(cudaMalloc(&fields, sizeof(T) * nf * n));
      ROTORSWEEP_CUDA(cudaMalloc(&counts, sizeof(double) * nc * n));
      ROTORSWEEP_CUDA(cudaMalloc(&flag, n));
      ROTORSWEEP_CUDA(cudaMalloc(&sections_data, sizeof(T) * 4 * std::max(1, s) * n));
      lanes = n;
      sections = s;
    }
    if (tn > table_n) {
      cudaFree(table);
      table = nullptr;
      ROTORSWEEP_CUDA(cudaMalloc(&table, sizeof(T) * tn));
      table_n = tn;
    }
  }
  static std::size_t bytes_per_lane(int s) {
    return sizeof(T) * (nf + 4 * std::max(1, s)) + nc * sizeof(double) + 1;
  }
};

// Where a chunk or piece goes: its stream and the events around its kernels.
struct lane_stream {
  cudaStream_t stream = nullptr;
  cudaEvent_t start = nullptr, stop = nullptr;
};

// Destroys what s holds; the first error, or success.
cudaError_t release(lane_stream& s) {
  cudaError_t first = cudaSuccess;
  auto keep = [&](cudaError_t e) {
    if (first == cudaSuccess) first = e;
  };
  if (s.stream) keep(cudaStreamDestroy(s.stream));
  if (s.start) keep(cudaEventDestroy(s.start));
  if (s.stop) keep(cudaEventDestroy(s.stop));
  s = {};
  return first;
}

// One stream with its own buffers. Several chunks alternate between two slots, so that one
// chunk's results come back while the next chunk's kernel runs.
struct slot : lane_stream {
  gpu_buffers<double> d;
  gpu_buffers<float> f;
  gpu_buffers<double>& buffers(double*) { return d; }
  gpu_buffers<float>& buffers(float*) { return f; }
};

struct gpu {
  int device;
  std::size_t wave_threads;     // threads resident at once at full occupancy (2048 an SM)
  cudaEvent_t first = nullptr;  // before a pieced chunk's first kernel
  slot slots[2];
  std::vector<lane_stream> piece_streams;  // one a piece (ROTORSWEEP_CUDA_PIECE_STREAMS)
#if defined(ROTORSWEEP_CUDA_COUNT_DELTA)
  std::vector<double> count_stage;  // a call's contact and observed counts, before the host adds them
#endif
};

class cuda_backend final : public backend {
 public:
  cuda_backend(std::vector<int> devices, std::size_t max_chunk, std::size_t piece_lanes)
      : max_chunk_(max_chunk), piece_lanes_(piece_lanes) {
    for (int dev : devices) {
      gpus_.push_back(std::make_unique<gpu>());
      gpus_.back()->device = dev;
      ROTORSWEEP_CUDA(cudaSetDevice(dev));
      ROTORSWEEP_CUDA(cudaEventCreate(&gpus_.back()->first));
      for (auto& sl : gpus_.back()->slots) {
        ROTORSWEEP_CUDA(cudaStreamCreateWithFlags(&sl.stream, cudaStreamNonBlocking));
        ROTORSWEEP_CUDA(cudaEventCreate(&sl.start));
        ROTORSWEEP_CUDA(cudaEventCreate(&sl.stop));
      }
      cudaDeviceProp prop{};
      ROTORSWEEP_CUDA(cudaGetDeviceProperties(&prop, dev));
      names_ += (names_.empty() ? "" : ", ") + std::to_string(dev) + ": " + prop.name;
      gpus_.back()->wave_threads = 2048 * static_cast<std::size_t>(prop.multiProcessorCount);
      preferred_lanes_ += 2 * gpus_.back()->wave_threads;
      const std::string arch = std::to_string(prop.major * 10 + prop.minor);
      if (arch_.empty() || arch_ == arch)
        arch_ = arch;
      else
        arch_ = "mixed";
    }
  }
  ~cuda_backend() override {
    for (auto& g : gpus_) {
      cudaSetDevice(g->device);
      if (g->first) cudaEventDestroy(g->first);
      for (auto& ps : g->piece_streams) release(ps);
      for (auto& sl : g->slots) {
        sl.d.release();
        sl.f.release();
        release(sl);
      }
    }
  }
  std::string name() const override { return "cuda"; }
  std::string instruction_set() const override { return names_; }
  int threads() const override { return static_cast<int>(gpus_.size()); }
  double last_kernel_seconds() const override { return kernel_seconds_; }
  // Every SM holds up to 2048 threads; twice that per GPU leaves no SM idle at the tail.
  std::size_t preferred_lanes() const override { return preferred_lanes_; }
  // About half a second of kernel time per call at the expected rates: transfers amortised.
  double lane_steps_per_call() const override { return 2.5e10 * double(gpus_.size()); }
  // The same binary gives the same bytes on any sm_90 card and any GPU count; the fast float
  // build's float bits are its own (with subnormals flushed since the farthest-first float
  // contact code came in: a map begun by an earlier build is not resumed by this one), and so
  // are the batched warps' (nvcc fuses a few multiply-adds differently there than in
  // lockstep; any batch size gives the same bytes), and since 2026-12-17 the float kernels'
  // FMNMX maxima and fused matrix steps (double's bytes stayed the same).
  std::string result_identity() const override {
    return "cuda/sm_" + arch_ + (cuda_fast_float() ? "/fast-float-ftz" : "") + "/farthest-first" +
           (cuda_warp_batch() > 0 ? "/batched" : "") + (cuda_lane_pool() ? "/pooled" : "") +
           "/fmax/fused-matrix-step" + ab_switches;
  }
  // The A/B builds' switches of kernels/ that give other bits (bench/RESULTS.md).
  static constexpr const char* ab_switches =
      ""
#if defined(ROTORSWEEP_CUDA_SCREEN_SQUARE)
      "/screen-square"
#endif
#if defined(ROTORSWEEP_CUDA_TURNS)
      "/turns"
#endif
      ;
  // The batched warps address the table with 32-bit offsets (kernels::batch_tables); the
  // warps in turns a third of that, the phase entries behind it included (they are fewer
  // than 2 table_values + a screen's stride).
#if defined(ROTORSWEEP_CUDA_TURNS)
  std::int64_t max_table_values() const override { return ((std::int64_t(1) << 32) - 1 - 64) / 3; }
#else
  std::int64_t max_table_values() const override { return (std::int64_t(1) << 32) - 1; }
#endif
  void advance(ensemble<double>& e, const trig_table<double>& t, const advance_request& req) override {
    run(e, t, req);
  }
  void advance(ensemble<float>& e, const trig_table<float>& t, const advance_request& req) override {
    run(e, t, req);
  }

 private:
  template <class T>
  void run(ensemble<T>& e, const trig_table<T>& t, const advance_request& req) {
    // The CLI checks jobs up front (check_table_fits); this guards other callers.
    if (static_cast<std::int64_t>(t.data.size()) > max_table_values())
      throw std::runtime_error("CUDA: the trig table of " + std::to_string(t.data.size()) +
                               " values is too large for the GPU kernels (at most " +
                               std::to_string(max_table_values()) +
                               "); use fewer steps per revolution or blades");
    // Contiguous lane ranges, one per GPU, in whole warps.
    const std::size_t G = gpus_.size(), n = e.padded;
    const std::size_t warps = (n + 31) / 32;
    std::vector<std::exception_ptr> errors(G);
    std::vector<double> kernel_s(G, 0.0);
    static std::atomic<std::uint64_t> next_tag{1};
    if (e.coeff_version == 0) e.coeff_version = next_tag.fetch_add(1);
    std::vector<std::thread> pool;
    for (std::size_t g = 0; g < G; ++g) {
      const std::size_t b = std::min(n, warps * g / G * 32), en = std::min(n, warps * (g + 1) / G * 32);
      pool.emplace_back([&, g, b, en] {
        try {
          if (en > b) kernel_s[g] = run_range(*gpus_[g], e, t, req, b, en);
        } catch (...) {
          errors[g] = std::current_exception();
        }
      });
    }
    for (auto& th : pool) th.join();
    for (auto& ep : errors)
      if (ep) std::rethrow_exception(ep);
    // The GPUs run side by side: the call took as long as the slowest.
    kernel_seconds_ = *std::max_element(kernel_s.begin(), kernel_s.end());
  }

  // Returns the seconds spent in kernels.
  template <class T>
  double run_range(gpu& g, ensemble<T>& e, const trig_table<T>& t, const advance_request& req,
                   std::size_t begin, std::size_t end) {
    ROTORSWEEP_CUDA(cudaSetDevice(g.device));
    auto& b0 = g.slots[0].buffers(static_cast<T*>(nullptr));
    auto& b1 = g.slots[1].buffers(static_cast<T*>(nullptr));
    const int S = e.sections;
    const std::size_t n = end - begin;
    std::size_t chunk = n;
    if (max_chunk_ > 0) chunk = std::min(chunk, max_chunk_);
    if (b0.lanes < chunk || b0.sections != S) {
      // What fits in 80 % of the free memory plus what this GPU's buffers already hold; when
      // not everything does, two slots share it.
      std::size_t free_b = 0, total_b = 0;
      ROTORSWEEP_CUDA(cudaMemGetInfo(&free_b, &total_b));
      const double held = double(b0.lanes * b0.bytes_per_lane(b0.sections)) +
                          double(b1.lanes * b1.bytes_per_lane(b1.sections));
      const std::size_t fit =
          static_cast<std::size_t>(0.8 * (double(free_b) + held)) / gpu_buffers<T>::bytes_per_lane(S);
      if (fit < chunk) chunk = std::max<std::size_t>(32, fit / 2 / 32 * 32);
      b0.release();  // room for the new layout
      b1.release();
    }
    const bool single = chunk >= n;
    // A chunk that fits goes through in pieces over its buffer: a piece's transfers overlap
    // the other pieces' kernels, and the next piece's kernel fills the SMs that a piece's tail
    // frees; the coefficients stay on the device as for one piece. piece_lanes_ > 0 (tests)
    // sets the piece; by default it is at least gpu_piece_wave of a full wave of threads and
    // at most gpu_max_pieces pieces (ROTORSWEEP_CUDA_PIECES=0: one).
    std::size_t piece = n;
    if (single && (piece_lanes_ > 0 || gpu_pieces)) {
      const std::size_t lane_threads = req.lyapunov == kernels::lyapunov_mode::twin ? 2 : 1;
      const auto least = static_cast<std::size_t>(double(g.wave_threads) * gpu_piece_wave);
      const std::size_t want =
          piece_lanes_ > 0 ? piece_lanes_
                           : std::max(least / lane_threads, (n + gpu_max_pieces - 1) / gpu_max_pieces);
      piece = std::min(n, (want + 31) / 32 * 32);
    }
    const bool pieced = piece < n;
    const int used_slots = single ? 1 : 2;
#if defined(ROTORSWEEP_CUDA_TURNS)
    // The warps in turns read the stage entries again, padded, behind the table.
    std::vector<T> table = t.data;
    kernels::append_phase_entries(table, t.steps_per_rev, t.blades);
#else
    const std::vector<T>& table = t.data;
#endif
    b0.ensure(chunk, S, table.size());
    if (!single) b1.ensure(chunk, S, table.size());
    for (int k = 0; k < used_slots; ++k) {
      auto& buf = g.slots[k].buffers(static_cast<T*>(nullptr));
      ROTORSWEEP_CUDA(cudaMemcpyAsync(buf.table, table.data(), sizeof(T) * table.size(),
                                      cudaMemcpyHostToDevice, g.slots[k].stream));
    }
    // The second stream's pieces read the table that the first one uploads.
    if (pieced) ROTORSWEEP_CUDA(cudaStreamSynchronize(g.slots[0].stream));
    // Slot k's buffer and where lane c sits in it: every piece in b0 at its own lanes, every
    // chunk at the start of its slot's buffer.
    auto buffer_of = [&](int k) -> gpu_buffers<T>& {
      return pieced ? b0 : g.slots[k].buffers(static_cast<T*>(nullptr));
    };
    auto offset_of = [&](std::size_t c) { return pieced ? c - begin : std::size_t(0); };
    // Host arrays of the fields, in the device layout's order.
    std::vector<T*> host_fields{e.x.data(), e.y.data(), e.vx.data(), e.vy.data()};
    for (auto& c : e.coeffs) host_fields.push_back(c.data());
    host_fields.push_back(e.max_force_h.data());
    host_fields.push_back(e.max_r2.data());
    // The twins and then the tangents follow, moved only in their mode.
    const std::size_t plain_fields = host_fields.size();
    for (auto* v : {&e.tx, &e.ty, &e.tvx, &e.tvy}) host_fields.push_back(v->data());
    for (auto& v : e.tangent) host_fields.push_back(v.data());
    using kernels::lyapunov_mode;
    std::size_t moved_begin2 = 0, moved_end2 = 0;  // a second range of moved fields
    if (req.lyapunov == lyapunov_mode::twin) moved_begin2 = plain_fields, moved_end2 = plain_fields + 4;
    const int V = kernels::tangents_of(req.lyapunov);
    if (V > 0) moved_begin2 = plain_fields + 4, moved_end2 = plain_fields + 4 + 4 * V;
    auto moved = [&](std::size_t f) { return f < plain_fields || (f >= moved_begin2 && f < moved_end2); };
    auto is_coeff = [](std::size_t f) { return f >= 4 && f < 4 + kernels::coeff_count; };
    // Host arrays of the double counters beyond contact/observed, in device order: log_sum
    // for twins, log_r for tangents.
    std::vector<double*> host_counts{e.log_sum.data()};
    for (auto& v : e.log_r) host_counts.push_back(v.data());
    const std::size_t cb = req.lyapunov == lyapunov_mode::twin ? 0 : 1;
    const std::size_t ce = req.lyapunov == lyapunov_mode::twin ? 1 : 1 + V;
    const int k0 = std::max(req.first_rev, req.transient) - req.transient;
    const int k1 = std::min(req.first_rev + req.revs, req.transient + S) - req.transient;
    // Coefficients stay on the device between calls while the ensemble keeps the tag this
    // GPU gave it and the same lanes are in the buffer (a single chunk).
    const bool coeffs_there =
        single && b0.coeff_tag == e.coeff_version && b0.coeff_first == begin && b0.coeff_lanes == n;
    auto uploaded = [&](std::size_t f) { return moved(f) && !(coeffs_there && is_coeff(f)); };

#if defined(ROTORSWEEP_CUDA_COUNT_DELTA)
    // An A/B build's (bench/RESULTS.md): the device counts this call's steps from zero and the
    // host adds them, so the counters go to the device as a memset instead of 16 B a lane.
    if (g.count_stage.size() < 2 * n) g.count_stage.resize(2 * n);
#endif
#if defined(ROTORSWEEP_CUDA_PINNED)
    // An A/B build's (bench/RESULTS.md): the host ranges this call moves are page-locked for
    // the call, so that the copies run at the bus's rate instead of through the driver's
    // staging buffers; the cost of locking them is part of the call.
    pinned_ranges pinned;
    {
      const auto t0 = std::chrono::steady_clock::now();
      for (std::size_t f = 0; f < host_fields.size(); ++f)
        if (uploaded(f)) pinned.add(host_fields[f] + begin, sizeof(T) * n);
      for (std::size_t f = cb; f < ce; ++f) pinned.add(host_counts[f] + begin, sizeof(double) * n);
#if defined(ROTORSWEEP_CUDA_COUNT_DELTA)
      pinned.add(g.count_stage.data(), sizeof(double) * 2 * n);
#else
      pinned.add(e.contact_steps.data() + begin, sizeof(double) * n);
      pinned.add(e.observed_steps.data() + begin, sizeof(double) * n);
#endif
      pinned.add(e.flag.data() + begin, n);
      if (k1 > k0) pinned.add(e.section_data.data() + begin * S * 4, sizeof(T) * 4 * S * n);
      std::fprintf(stderr, "cuda pinned: %.1f MB in %zu ranges locked in %.2f ms\n", pinned.bytes * 1e-6,
                   pinned.ptrs.size(),
                   std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
#endif
    // Chunks or pieces, part i of them at begin + i * part.
    const std::size_t part = pieced ? piece : chunk;
    const std::size_t parts = (n + part - 1) / part;
    // Stream k: slot k's, or with ROTORSWEEP_CUDA_PIECE_STREAMS piece k's.
    const lane_stream slot_streams[2] = {g.slots[0], g.slots[1]};
    const lane_stream* streams = slot_streams;
    // At most 64 streams (the tests' 64-lane pieces of big ensembles take turns on two).
    const bool use_own = gpu_piece_streams && pieced && parts <= 64;
    if (use_own && g.piece_streams.size() != parts) {
      // Made for this many pieces: the priorities depend on it. The last call's work is done.
      for (auto& ps : g.piece_streams) ROTORSWEEP_CUDA(release(ps));
      g.piece_streams.clear();
      int least = 0, greatest = 0;
      ROTORSWEEP_CUDA(cudaDeviceGetStreamPriorityRange(&least, &greatest));
      while (g.piece_streams.size() < parts) {
        lane_stream ps;
        // Lower numbers are higher priorities: piece 0 the highest, then down to the least,
        // the last three pieces sharing the lowest (bench/drain_model.py: a piece left alone
        // at the end drains after each of its launches with nothing beside it).
        const int rank =
            std::min(static_cast<int>(g.piece_streams.size()), std::max(0, static_cast<int>(parts) - 3));
        const int prio = std::min(least, greatest + rank);
        ROTORSWEEP_CUDA(cudaStreamCreateWithPriority(&ps.stream, cudaStreamNonBlocking, prio));
        ROTORSWEEP_CUDA(cudaEventCreate(&ps.start));
        ROTORSWEEP_CUDA(cudaEventCreate(&ps.stop));
        g.piece_streams.push_back(ps);
      }
    }
    if (use_own) streams = g.piece_streams.data();
    // Revolutions a launch: all of the call's, or in pieces of the plain mode gpu_rev_chunk.
    // Not for the exponents: their kernels sum a call's logarithms in T before adding them to
    // the double counters, so shorter launches would round them differently.
    const int launch_revs = pieced && gpu_rev_chunk > 0 && req.lyapunov == lyapunov_mode::none
                                ? gpu_rev_chunk
                                : std::max(req.revs, 1);
    // Part i's first lane and its lane count.
    auto part_begin = [&](std::size_t i) { return begin + i * part; };
    auto part_size = [&](std::size_t i) { return std::min(part, end - part_begin(i)); };
    // Uploads part i into stream k's buffer and launches its kernels, all on the stream.
    auto launch = [&](int k, std::size_t i) {
      const std::size_t c = part_begin(i), m = part_size(i);
      const lane_stream& sl = streams[k];
      auto& buf = buffer_of(k);
      const std::size_t o = offset_of(c);
      const cudaStream_t st = sl.stream;
      T* dev = buf.fields + o;
      for (std::size_t f = 0; f < host_fields.size(); ++f)
        if (uploaded(f))
          ROTORSWEEP_CUDA(cudaMemcpyAsync(dev + f * buf.lanes, host_fields[f] + c, sizeof(T) * m,
                                          cudaMemcpyHostToDevice, st));
      double* counts = buf.counts + o;
      device_lanes<T> d{};
      d.soa.x = dev;
      d.soa.y = dev + buf.lanes;
      d.soa.vx = dev + 2 * buf.lanes;
      d.soa.vy = dev + 3 * buf.lanes;
      for (int f = 0; f < kernels::coeff_count; ++f) d.soa.coeffs[f] = dev + (4 + f) * buf.lanes;
      d.soa.max_force_h = dev + (4 + kernels::coeff_count) * buf.lanes;
      d.soa.max_r2 = dev + (5 + kernels::coeff_count) * buf.lanes;
      d.soa.tx = dev + (6 + kernels::coeff_count) * buf.lanes;
      d.soa.ty = dev + (7 + kernels::coeff_count) * buf.lanes;
      d.soa.tvx = dev + (8 + kernels::coeff_count) * buf.lanes;
      d.soa.tvy = dev + (9 + kernels::coeff_count) * buf.lanes;
      for (int f = 0; f < 16; ++f) d.soa.tangent[f] = dev + (10 + kernels::coeff_count + f) * buf.lanes;
      d.soa.log_sum = counts + 2 * buf.lanes;
      for (int f = 0; f < 4; ++f) d.soa.log_r[f] = counts + (3 + f) * buf.lanes;
      for (std::size_t f = cb; f < ce; ++f)
        ROTORSWEEP_CUDA(cudaMemcpyAsync(counts + (2 + f) * buf.lanes, host_counts[f] + c, sizeof(double) * m,
                                        cudaMemcpyHostToDevice, st));
#if defined(ROTORSWEEP_CUDA_COUNT_DELTA)
      ROTORSWEEP_CUDA(cudaMemsetAsync(counts, 0, sizeof(double) * m, st));
      ROTORSWEEP_CUDA(cudaMemsetAsync(counts + buf.lanes, 0, sizeof(double) * m, st));
#else
      ROTORSWEEP_CUDA(cudaMemcpyAsync(counts, e.contact_steps.data() + c, sizeof(double) * m,
                                      cudaMemcpyHostToDevice, st));
      ROTORSWEEP_CUDA(cudaMemcpyAsync(counts + buf.lanes, e.observed_steps.data() + c, sizeof(double) * m,
                                      cudaMemcpyHostToDevice, st));
#endif
      ROTORSWEEP_CUDA(cudaMemcpyAsync(buf.flag + o, e.flag.data() + c, m, cudaMemcpyHostToDevice, st));
      d.out = {buf.sections_data + o * 4 * S,
               counts,
               counts + buf.lanes,
               buf.flag + o,
               S,
               t.steps_per_rev,
               req.first_rev,
               req.transient};
      d.lanes = static_cast<long long>(m);
      const bool pairs = req.lyapunov == lyapunov_mode::twin;
      const std::size_t threads = pairs ? 2 * m : m;
      const unsigned blocks = static_cast<unsigned>((threads + block_size - 1) / block_size);
      if (pieced && c == begin) ROTORSWEEP_CUDA(cudaEventRecord(g.first, st));
      ROTORSWEEP_CUDA(cudaEventRecord(sl.start, st));
      // At least one launch, as before: a call of no revolutions still goes through its kernel.
      int r0 = 0;
      do {
        const int revs = std::min(launch_revs, req.revs - r0);
        d.out.first_rev = req.first_rev + r0;
        kernels::dispatch_model(e.law, e.blades, [&](auto law, auto blades) {
          constexpr auto L = decltype(law)::value;
          constexpr int B = decltype(blades)::value;
          if (pairs) {
            twin_pairs_kernel<L, B, T><<<blocks, block_size, 0, st>>>(d, buf.table, e.blades, t.steps_per_rev,
                                                                      revs, static_cast<T>(req.eps));
            return;
          }
#if defined(ROTORSWEEP_CUDA_TURNS)
          if (req.lyapunov == lyapunov_mode::none) {
            turns_kernel<L, B, T><<<blocks, block_size, 0, st>>>(
                d, kernels::make_turn_tables<0>(static_cast<const T*>(buf.table), e.blades, t.steps_per_rev),
                e.blades, t.steps_per_rev, revs);
            return;
          }
#endif
#if ROTORSWEEP_CUDA_POOL
          if (req.lyapunov == lyapunov_mode::none) {
            const auto pool_blocks = static_cast<unsigned>((m + pool_lanes - 1) / pool_lanes);
            pool_kernel<L, B, T>
                <<<pool_blocks, pool_threads, 0, st>>>(d, buf.table, e.blades, t.steps_per_rev, revs);
            return;
          }
#endif
          kernels::dispatch_lyapunov(req.lyapunov, [&](auto mode) {
            constexpr auto M = decltype(mode)::value;
            if constexpr (M != lyapunov_mode::twin)
              advance_kernel<L, B, M, T><<<blocks, block_size, 0, st>>>(
                  d, buf.table, e.blades, t.steps_per_rev, revs, static_cast<T>(req.eps));
          });
        });
        ROTORSWEEP_CUDA(cudaGetLastError());
        r0 += launch_revs;
      } while (r0 < req.revs);
      ROTORSWEEP_CUDA(cudaEventRecord(sl.stop, st));
    };
    // Copies part i back from stream k and waits for it; returns its kernel seconds, for a
    // piece those from the first piece's kernel to the end of its own.
    auto collect = [&](int k, std::size_t i) {
      const std::size_t c = part_begin(i), m = part_size(i);
      const lane_stream& sl = streams[k];
      auto& buf = buffer_of(k);
      const std::size_t o = offset_of(c);
      const cudaStream_t st = sl.stream;
      T* dev = buf.fields + o;
      const double* counts = buf.counts + o;
      for (std::size_t f = 0; f < host_fields.size(); ++f) {
        if (!moved(f) || is_coeff(f)) continue;  // coefficients are read-only
        ROTORSWEEP_CUDA(cudaMemcpyAsync(host_fields[f] + c, dev + f * buf.lanes, sizeof(T) * m,
                                        cudaMemcpyDeviceToHost, st));
      }
#if defined(ROTORSWEEP_CUDA_COUNT_DELTA)
      double* stage = g.count_stage.data() + 2 * (c - begin);
      ROTORSWEEP_CUDA(cudaMemcpyAsync(stage, counts, sizeof(double) * m, cudaMemcpyDeviceToHost, st));
      ROTORSWEEP_CUDA(
          cudaMemcpyAsync(stage + m, counts + buf.lanes, sizeof(double) * m, cudaMemcpyDeviceToHost, st));
#else
      ROTORSWEEP_CUDA(cudaMemcpyAsync(e.contact_steps.data() + c, counts, sizeof(double) * m,
                                      cudaMemcpyDeviceToHost, st));
      ROTORSWEEP_CUDA(cudaMemcpyAsync(e.observed_steps.data() + c, counts + buf.lanes, sizeof(double) * m,
                                      cudaMemcpyDeviceToHost, st));
#endif
      ROTORSWEEP_CUDA(cudaMemcpyAsync(e.flag.data() + c, buf.flag + o, m, cudaMemcpyDeviceToHost, st));
      for (std::size_t f = cb; f < ce; ++f)
        ROTORSWEEP_CUDA(cudaMemcpyAsync(host_counts[f] + c, counts + (2 + f) * buf.lanes, sizeof(double) * m,
                                        cudaMemcpyDeviceToHost, st));
      if (k1 > k0) {
        // Only the sections this call wrote; the pitch is a lane's whole section block.
        const std::size_t pitch = sizeof(T) * 4 * S;
        ROTORSWEEP_CUDA(cudaMemcpy2DAsync(e.section_data.data() + (c * S + k0) * 4, pitch,
                                          buf.sections_data + (o * S + k0) * 4, pitch,
                                          sizeof(T) * 4 * (k1 - k0), m, cudaMemcpyDeviceToHost, st));
      }
      ROTORSWEEP_CUDA(cudaStreamSynchronize(st));
#if defined(ROTORSWEEP_CUDA_COUNT_DELTA)
      // Whole numbers below 2^53: the sums are the bytes the device's own adds would give.
      for (std::size_t j = 0; j < m; ++j) {
        e.contact_steps[c + j] += stage[j];
        e.observed_steps[c + j] += stage[m + j];
      }
#endif
      float ms = 0;
      ROTORSWEEP_CUDA(cudaEventElapsedTime(&ms, pieced ? g.first : sl.start, sl.stop));
      return ms * 1e-3;
    };
    // Chunks' kernel seconds add up; pieces' overlap, so the last counts.
    double kernel_s = 0;
    auto add = [&](double s) { kernel_s = pieced ? std::max(kernel_s, s) : kernel_s + s; };
    if (use_own) {
      // Every piece queued on its own stream before any is collected, then collected in
      // order: the first pieces, ahead in priority, are copied back while the rest run.
      for (std::size_t i = 0; i < parts; ++i) launch(static_cast<int>(i), i);
      for (std::size_t i = 0; i < parts; ++i) add(collect(static_cast<int>(i), i));
    } else {
      // Part i runs in slot i % 2; part i - 1 is collected once part i is queued behind it.
      for (std::size_t i = 0; i < parts; ++i) {
        launch(static_cast<int>(i % 2), i);
        if (i > 0) add(collect(static_cast<int>((i - 1) % 2), i - 1));
      }
      add(collect(static_cast<int>((parts - 1) % 2), parts - 1));
    }
    if (single) {
      b0.coeff_first = begin;
      b0.coeff_lanes = n;
      b0.coeff_tag = e.coeff_version;
    } else {
      b0.coeff_tag = 0;
    }
    return kernel_s;
  }

  std::vector<std::unique_ptr<gpu>> gpus_;
  std::string names_;
  std::string arch_;
  std::size_t preferred_lanes_ = 0;
  std::size_t max_chunk_;
  std::size_t piece_lanes_;
  double kernel_seconds_ = 0;
};

}  // namespace

bool cuda_built() { return true; }

#ifdef ROTORSWEEP_CUDA_FAST_FLOAT
bool cuda_fast_float() { return true; }
#else
bool cuda_fast_float() { return false; }
#endif

int cuda_warp_batch() { return ROTORSWEEP_CUDA_BATCH; }

bool cuda_lane_pool() { return ROTORSWEEP_CUDA_POOL != 0; }

cuda_launch_settings cuda_launches() {
  if (!gpu_pieces) return {};
  return {static_cast<int>(gpu_max_pieces), gpu_piece_wave, gpu_piece_streams, gpu_rev_chunk};
}

std::vector<gpu_info> cuda_devices() {
  int n = 0;
  if (cudaGetDeviceCount(&n) != cudaSuccess) {
    cudaGetLastError();  // no driver or no device: clear the sticky error, report none
    return {};
  }
  std::vector<gpu_info> out;
  for (int i = 0; i < n; ++i) {
    cudaDeviceProp p{};
    if (cudaGetDeviceProperties(&p, i) != cudaSuccess) continue;
    out.push_back(
        {i, p.name, double(p.totalGlobalMem) / 1073741824.0, p.multiProcessorCount, p.major, p.minor});
  }
  return out;
}

std::unique_ptr<backend> make_cuda_backend(const std::vector<int>& gpus, std::size_t max_chunk_lanes,
                                           std::size_t piece_lanes) {
  const auto devs = cuda_devices();
  if (devs.empty())
    throw input_error(std::string(gpus.empty() ? "--backend cuda" : "--gpus") +
                      ": no usable CUDA GPU found on this machine");
  std::vector<int> use = gpus;
  if (use.empty())
    for (const auto& d : devs) use.push_back(d.index);
  for (int g : use)
    if (g < 0 || g >= static_cast<int>(devs.size()))
      throw input_error("--gpus: there is no GPU " + std::to_string(g) + " (this machine has " +
                        std::to_string(devs.size()) + ")");
  return std::make_unique<cuda_backend>(use, max_chunk_lanes, piece_lanes);
}

}  // namespace rotorsweep
