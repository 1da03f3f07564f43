// The CUDA backend: lanes split over the GPUs in contiguous ranges of whole warps, each range
// through its GPU in chunks that fit its memory (src/range_run.cpp), kernels compiled apart
// (src/device_kernels.cuh). Host code: it needs the CUDA runtime, not nvcc.
#include "rotorsweep/cuda_backend.hpp"

#include <cuda_runtime.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <thread>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/error.hpp"
#include "src/cuda_check.hpp"
#include "src/launch_plan.hpp"
#include "src/range_run.hpp"
#include "src/tuning.hpp"

namespace rotorsweep {

namespace {

using cuda::check;

#if defined(ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT)
constexpr bool fast_float = true;
#else
constexpr bool fast_float = false;
#endif

class cuda_backend final : public backend {
 public:
  cuda_backend(std::vector<int> devices, const gpu_launch_options& launch) : launch_(launch) {
    for (int dev : devices) {
      gpus_.push_back(std::make_unique<cuda::gpu_state>());
      auto& g = *gpus_.back();
      g.device = dev;
      check(cudaSetDevice(dev), "cudaSetDevice");
      check(cudaEventCreate(&g.first), "cudaEventCreate");
      for (auto& sl : g.slots) sl.create(0);
      cudaDeviceProp prop{};
      check(cudaGetDeviceProperties(&prop, dev), "cudaGetDeviceProperties");
      names_ += (names_.empty() ? "" : ", ") + std::to_string(dev) + ": " + prop.name;
      g.wave_threads = 2048 * static_cast<std::size_t>(prop.multiProcessorCount);
      preferred_lanes_ += 2 * g.wave_threads;
      const std::string arch = std::to_string(prop.major * 10 + prop.minor);
      arch_ = arch_.empty() || arch_ == arch ? arch : "mixed";
    }
  }
  ~cuda_backend() override {
    for (auto& g : gpus_) {
      cudaSetDevice(g->device);
      if (g->first) cudaEventDestroy(g->first);
      for (auto& ps : g->piece_streams) ps.release();
      for (auto& sl : g->slots) {
        sl.d.release();
        sl.f.release();
        sl.release();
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
  // The same binary gives the same bytes on any card of one architecture and any GPU count
  // or launch setting. The name keeps the parts that once told builds apart (fast float with
  // flushed subnormals, the farthest blade first, batched warps, FMNMX maxima and fused
  // matrix steps in float), so that maps begun by those builds resume here.
  std::string result_identity() const override {
    return "cuda/sm_" + arch_ + (fast_float ? "/fast-float-ftz" : "") +
           "/farthest-first/batched/fmax/fused-matrix-step";
  }
  // The batched warps address the table with 32-bit offsets.
  std::int64_t max_table_values() const override { return (std::int64_t(1) << 32) - 1; }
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
    const std::size_t G = gpus_.size();
    std::vector<std::exception_ptr> errors(G);
    std::vector<double> kernel_s(G, 0.0);
    static std::atomic<std::uint64_t> next_tag{1};
    if (e.coeff_version == 0) e.coeff_version = next_tag.fetch_add(1);
    std::vector<std::thread> pool;
    for (std::size_t g = 0; g < G; ++g) {
      const auto [b, en] = cuda::gpu_range(e.padded, g, G);
      pool.emplace_back([&, g, b = b, en = en] {
        try {
          if (en > b) kernel_s[g] = cuda::run_range(*gpus_[g], e, t, req, launch_, b, en);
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

  std::vector<std::unique_ptr<cuda::gpu_state>> gpus_;
  std::string names_;
  std::string arch_;
  std::size_t preferred_lanes_ = 0;
  gpu_launch_options launch_;
  double kernel_seconds_ = 0;
};

std::unique_ptr<backend> make_cuda_backend(const backend_options& opts) {
  const auto devs = cuda_devices();
  if (devs.empty())
    throw input_error(std::string(opts.gpus.empty() ? field("backend") + " cuda" : field("gpus")) +
                      ": no usable CUDA GPU found on this machine");
  std::vector<int> use = opts.gpus;
  if (use.empty())
    for (const auto& d : devs) use.push_back(d.index);
  for (int g : use)
    if (g < 0 || g >= static_cast<int>(devs.size()))
      throw input_error(field("gpus") + ": there is no GPU " + std::to_string(g) + " (this machine has " +
                        std::to_string(devs.size()) + ")");
  return std::make_unique<cuda_backend>(use, opts.gpu);
}

std::vector<backend_variant> cuda_variants(int threads) {
  std::vector<backend_variant> out;
  out.push_back({"cuda", backend_named("cuda", threads)});
  // The same GPU as two lane ranges, in chunks of 96 lanes: the split and the chunking must
  // not change a byte.
  auto o = backend_named("cuda", threads);
  o.gpus = {0, 0};
  o.gpu.chunk_lanes = 96;
  out.push_back({"cuda_split_chunked", o, true});
  // One chunk in pipelined pieces of 64 lanes, two streams taking turns over one buffer.
  auto p = backend_named("cuda", threads);
  p.gpu.piece_lanes = 64;
  out.push_back({"cuda_pieces", p, true});
  return out;
}

std::vector<std::string> cuda_description() {
  std::vector<std::string> out;
  const auto gpus = cuda_devices();
  if (gpus.empty()) out.push_back("GPUs: none found (CUDA backend built, no usable device or driver)");
  for (const auto& g : gpus) {
    char line[200];
    std::snprintf(line, sizeof line, "GPU %d: %s, %.1f GiB, %d SMs, compute capability %d.%d", g.index,
                  g.name.c_str(), g.memory_gib, g.sm_count, g.major, g.minor);
    out.push_back(line);
  }
  out.push_back(std::string("GPU float kernels: ") +
                (fast_float ? "fast division and square root (within 2 ulp, subnormals flushed)"
                            : "correctly rounded division and square root"));
  const auto& b = cuda::tuning.batch;
  out.push_back("GPU warps: batched, threads take the four RK4 stages " + std::to_string(b.batch) +
                " together (or after " + std::to_string(b.wait) + " turns of waiting)");
  const gpu_launch_options l;
  char wave[32];
  std::snprintf(wave, sizeof wave, "%g", l.piece_wave);
  out.push_back("GPU launches: a call in up to " + std::to_string(l.max_pieces) +
                " pipelined pieces of at least " + wave + " of a wave, each on its own stream, " +
                std::to_string(l.launch_revolutions) + " revolutions a launch in the plain mode");
  return out;
}

}  // namespace

bool cuda_built() { return true; }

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

void register_cuda_backend() {
  register_backend({.name = "cuda",
                    .rank = 30,
                    .cpu_threads = false,
                    .usable = [] { return !cuda_devices().empty(); },
                    .make = make_cuda_backend,
                    .variants = cuda_variants,
                    .describe = cuda_description,
                    .comparison_rate = cuda_baseline_lane_steps_per_s});
}

}  // namespace rotorsweep
