/// \file
/// How far a job's answers are from converged in the step count: one quantity of the same
/// job run at N, 2N and 4N steps per revolution, per sample (or pixel) the observed order
/// and the estimated error of the 4N run, with the samples whose orbit is not periodic (or
/// whose exponent is positive) kept apart: their sections do not converge pointwise.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rotorsweep {

/// A sample's standing: regular (periodic, or a negative exponent), irregular (aperiodic or
/// chaotic: pointwise differences mean nothing), flagged (a lane stopped in some run).
enum class sample_kind : std::uint8_t { regular = 0, irregular = 1, flagged = 2 };
std::string to_string(sample_kind k);

/// One quantity at the three step counts: `samples` entries of `per_sample` numbers each.
/// With `relative`, a sample's differences are divided by its size in the 4N run: numbers
/// k and k' with k % groups == k' % groups share a size (e.g. positions and velocities of
/// Poincare sections, groups = 4 with {0, 0, 1, 1}); without it they are absolute (an
/// exponent in 1/s).
struct convergence_runs {
  std::vector<double> coarse, mid, fine;
  std::size_t per_sample = 1;
  bool relative = true;
  std::vector<int> group_of;  // per number of a sample, modulo its size: which size it uses
  std::vector<sample_kind> kinds;
};

struct convergence_report {
  std::vector<double> order;  // log2(|q_N - q_2N| / |q_2N - q_4N|); NaN where undefined
  std::vector<double> error;  // the 4N run's estimated error (Richardson; relative or absolute)
  std::vector<sample_kind> kinds;
  std::size_t regular = 0, irregular = 0, flagged = 0;
  // Over the regular samples with a defined order: its median; over all regular samples:
  // the median and largest error. The same errors over the irregular samples.
  double median_order = 0, median_error = 0, max_error = 0;
  double irregular_median_error = 0, irregular_max_error = 0;
  std::size_t pre_asymptotic = 0;  // regular samples whose order is below 1 (error is then |q_2N - q_4N|)
};

/// The report of one quantity; throws std::invalid_argument when the runs' sizes differ.
convergence_report assess_convergence(const convergence_runs& runs);

/// A convergence folder holds the three runs' folders (N<steps>/), order.npy, error.npy,
/// kind.npy (sample_kind) shaped like the job's samples, and converge.json: the job's
/// identity (its command and options), the step counts and, once done, the summary.
/// Checks `dir` before any work: new, empty, or a convergence run of this same identity
/// (continued); input_error otherwise, naming what is there.
void check_convergence_folder(const std::string& dir, const std::string& identity);
/// Writes converge.json, not complete, for `identity` at `steps`.
void begin_convergence_folder(const std::string& dir, const std::string& identity,
                              const std::vector<int>& steps);
/// The arrays and the summary; converge.json marked complete last.
void write_convergence_outputs(const std::string& dir, const std::string& identity,
                               const std::vector<int>& steps, const std::string& quantity,
                               const std::vector<std::int64_t>& shape, const convergence_report& report);

}  // namespace rotorsweep
