/// \file
/// The backend interface: something that advances an ensemble by whole revolutions.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rotorsweep/ensemble.hpp"
#include "rotorsweep/kernels/core/lanes.hpp"

namespace rotorsweep {

/// What one advance() call does.
struct advance_request {
  int first_rev = 0;  // global index of the first revolution advanced by this call
  int revs = 1;       // revolutions to advance
  int transient = 0;  // sections are recorded for global revolutions >= transient
  // Also advance the Lyapunov twins (renormalised every section) or the tangent vectors
  // (re-orthonormalised every revolution).
  kernels::lyapunov_mode lyapunov = kernels::lyapunov_mode::none;
  double eps = 1e-9;  // twin distance in the scaled state
};

/// How a GPU backend sends a call's lanes through a GPU. The defaults are the fastest
/// measured (docs/performance.md); every setting gives the same bytes.
struct gpu_launch_options {
  std::size_t chunk_lanes = 0;  // lanes per transfer cap (0 = as many as fit)
  std::size_t piece_lanes = 0;  // lanes per pipelined piece of a chunk (0 = by the GPU's size)
  int max_pieces = 8;           // pieces a chunk that fits goes in, each at least piece_wave (0 = whole)
  double piece_wave = 0.5;      // the least piece, in full waves of the GPU's resident threads
  bool piece_streams = true;    // every piece on a stream of its own (false: two streams take turns)
  int launch_revolutions = 4;   // plain mode, in pieces: revolutions a launch (0 = all of a call's)
};

/// How to build a backend.
struct backend_options {
  std::string name = "auto";  // auto | scalar | simd | cuda
  int threads = 0;            // 0 = all hardware threads
  std::string simd_arch;      // empty = best the CPU supports
  std::vector<int> gpus;      // CUDA devices, one lane range each; empty = all
  gpu_launch_options gpu;
};

/// Options naming a backend, everything else at its default.
inline backend_options backend_named(std::string name, int threads = 0) {
  backend_options o;
  o.name = std::move(name);
  o.threads = threads;
  return o;
}

/// Advances ensembles. Lanes are independent: results never depend on the thread count or
/// on which other lanes share the call.
class backend {
 public:
  virtual ~backend() = default;
  /// "scalar", "simd", "cuda".
  virtual std::string name() const = 0;
  /// Instruction set or device in use ("none" for the scalar reference).
  virtual std::string instruction_set() const = 0;
  virtual int threads() const = 0;
  /// Advances every lane by req.revs revolutions, recording sections and observers.
  virtual void advance(ensemble<double>& e, const trig_table<double>& t, const advance_request& req) = 0;
  virtual void advance(ensemble<float>& e, const trig_table<float>& t, const advance_request& req) = 0;
  /// Seconds the last advance() spent in device kernels alone (transfers excluded); 0 for
  /// backends without a device.
  virtual double last_kernel_seconds() const { return 0; }
  /// Lanes one advance() call should carry to keep every core or GPU busy (a scheduling
  /// hint for drivers that batch work, such as maps).
  virtual std::size_t preferred_lanes() const { return 2048 * static_cast<std::size_t>(threads()); }
  /// Lane-steps one advance() call should carry: long enough to amortise the call's fixed
  /// cost (transfers on a GPU), short enough for progress and a prompt stop.
  virtual double lane_steps_per_call() const { return 2e8; }
  /// What makes results of this backend differ from another's by roundoff: the backend and
  /// its instruction set, never its thread or GPU count (results do not depend on those).
  virtual std::string result_identity() const { return name() + "/" + instruction_set(); }
  /// Largest trig table (kernels::table_values) advance() takes; the CUDA kernels address
  /// theirs with 32-bit offsets. check_table_fits tells a job before it starts.
  virtual std::int64_t max_table_values() const { return INT64_MAX; }
};

/// input_error, naming the options to change, when N steps per revolution with `blades`
/// blades need a larger trig table than the backend takes.
void check_table_fits(const backend& be, int steps_per_rev, int blades);

/// One configuration of a backend that tests and benchmarks iterate over.
struct backend_variant {
  std::string label;  // "scalar", "simd_avx2", ... (a valid identifier)
  backend_options options;
  bool test_only = false;  // a configuration for the tests (forced splits), not for timing
};

/// A kind of backend as it registers itself (backends point down to this; the drivers ask
/// the registry and never name a backend's own headers).
struct backend_kind {
  std::string name;                   // "scalar", "simd", "cuda"
  int rank = 0;                       // `auto` takes the usable kind of the highest rank
  bool cpu_threads = true;            // its thread count is the CPU's (a GPU backend's is its GPUs)
  std::function<bool()> usable = {};  // compiled in and runnable on this machine
  std::function<std::unique_ptr<backend>(const backend_options&)> make = {};
  std::function<std::vector<backend_variant>(int threads)> variants = {};  // usable configurations
  std::function<std::vector<std::string>()> describe = {};                 // lines for `info`
  // Kernel-only lane-steps/s of a straightforward comparison kernel of the reference case
  // (lanes, N, revolutions, single precision), where the kind has one.
  std::function<double(std::size_t, int, int, bool)> comparison_rate = {};
};

/// Adds a kind (replacing one of the same name).
void register_backend(backend_kind kind);
/// The registered kinds, highest rank first.
std::vector<backend_kind> registered_backends();

/// Builds the backend named in opts; input_error for an unknown or unavailable one.
std::unique_ptr<backend> make_backend(const backend_options& opts);

/// Names of the registered backends usable on this machine, best first.
std::vector<std::string> available_backends();

/// Every usable configuration of every registered backend.
std::vector<backend_variant> backend_variants(int threads = 0);

/// Hardware threads to use for a request of `threads` (0 = all).
int resolve_threads(int threads);

}  // namespace rotorsweep
