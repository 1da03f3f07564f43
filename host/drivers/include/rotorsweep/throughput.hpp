/// \file
/// Throughput measurement shared by `rotorsweep bench` and bench/: the reference-case
/// ensemble and timed revolutions on a backend.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"

namespace rotorsweep {

/// `lanes` rotors of the reference case with Omega spread over 0.3..0.9, settled on their
/// attractors (settling is done once on at most 4096 lanes and tiled, so a million lanes cost
/// no more to prepare than four thousand).
/// With a plain model (models.hpp) instead: its bench ensemble (kernels::plain_bench), unsettled.
template <class T>
ensemble<T> reference_ensemble(std::size_t lanes, int steps_per_rev, int settle_revs = 20, int model = 0);

/// One line saying what a plain model's bench ensemble is.
std::string bench_case(int model, int steps_per_section);

/// Lane-steps per second of `revs` revolutions of e on be (wall clock), after one untimed
/// warm-up revolution; kernel_rate receives the kernel-only rate where the backend has one.
/// With a Lyapunov mode the twins or tangent vectors are seeded and ride along; the rate
/// still counts the base lanes' steps, so cost = plain rate / this rate.
template <class T>
double time_revolutions(backend& be, ensemble<T>& e, const trig_table<T>& t, int revs,
                        double* kernel_rate = nullptr,
                        kernels::lyapunov_mode mode = kernels::lyapunov_mode::none);

/// "plain", "twin", "variational" or "tangent" (the bench's names of the Lyapunov modes).
std::string bench_mode_name(kernels::lyapunov_mode m);
/// The inverse; an unknown name is an input_error.
kernels::lyapunov_mode parse_bench_mode(const std::string& name);

struct throughput_row {
  std::string backend, instruction_set, precision;
  std::string mode = "plain";  // Lyapunov mode riding along (bench_mode_name)
  int threads = 0;
  std::size_t lanes = 0;
  double lane_steps_per_s = 0;         // end to end (transfers included)
  double kernel_lane_steps_per_s = 0;  // device kernels alone; 0 on the CPU
  double speedup_vs_scalar = 0;        // same precision, mode, threads and lanes, same run
};

/// Every backend variant (or those whose backend name is in `only`) x precision x mode x
/// {1 thread, all threads} at each lane count; GPU rows once per precision, mode and lane
/// count, with the sincos baseline kernel beside the plain ones.
std::vector<throughput_row> throughput_table(
    const std::vector<std::size_t>& lane_counts, int steps_per_rev, int revs,
    const std::vector<precision>& precisions, bool verbose = false, const std::vector<std::string>& only = {},
    const std::vector<kernels::lyapunov_mode>& modes = {kernels::lyapunov_mode::none}, int model = 0);

/// The table as aligned text, and as JSON.
std::string format_table(const std::vector<throughput_row>& rows);
std::string table_json(const std::vector<throughput_row>& rows, int steps_per_rev, int revs, int model = 0);

}  // namespace rotorsweep
