/// \file
/// One-parameter sweeps: independent or continuation, multi-start, transient and recorded
/// Poincare sections (DESIGN 2 "Sweeps").
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rotorsweep/analysis.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/observables.hpp"
#include "rotorsweep/params.hpp"
#include "rotorsweep/sweep.hpp"
#include "rotorsweep/work_share.hpp"

namespace rotorsweep {

enum class precision { float64, float32 };
std::string to_string(precision p);
precision parse_precision(std::string_view text);

/// Fixed-step RK4 settings.
struct integrator_settings {
  int steps_per_rev = 4096;  // N: RK4 steps per revolution, h = 2 pi / N in phase
  int transient = 100;       // revolutions integrated before recording
  int sections = 100;        // recorded Poincare sections (phase 2 pi)
  // Steps that cross the ring's edge or turn a friction: split at the crossings, or taken as
  // one RK4 step (docs/accuracy.md).
  kernels::contact_steps contact_steps = kernels::contact_steps::fixed;
};
std::string to_string(kernels::contact_steps c);
/// "fixed" | "split"; input_error otherwise.
kernels::contact_steps parse_contact_steps(std::string_view text);

/// Initial states: start 0 is `initial`; starts 1..K-1 are drawn uniformly from
/// initial +/- box, reproducibly from `seed` (the same draw for any thread count or backend).
struct start_settings {
  std::array<double, 4> initial{0, 0, 0, 0};  // x, y, vx, vy [m, m, m/s, m/s]
  int starts = 1;
  std::optional<std::array<double, 4>> box;  // half widths; default delta, delta, delta w_n x2
  std::uint64_t seed = 1;
};

/// Uniform in [0, 1): a pure function of (seed, sample, start, component).
double start_draw(std::uint64_t seed, std::uint64_t sample, std::uint64_t start, int component);
/// delta, delta, delta w_n, delta w_n of the rotor p; 1 in each component of a plain model.
std::array<double, 4> default_start_box(const model_params& p);
/// Start k of `sample`: k = 0 is s.initial, the others initial + box * (2 u - 1) with u from
/// start_draw (the same for any thread count or backend). Where p sets a component of the
/// initial state by name (state.x=...), that component's centre is p's.
std::array<double, 4> start_state(const start_settings& s, const std::array<double, 4>& box,
                                  std::uint64_t sample, int k, const model_params* p = nullptr);

/// Largest Lyapunov exponent by the paper's twin method: after the transient each lane gets
/// a twin eps away (scaled state), renormalised at every section of the recorded revolutions.
/// With variational, four tangent vectors ride along instead and are re-orthonormalised
/// every revolution: the full spectrum of 4 exponents. With tangent, only the first of them:
/// the same largest exponent as variational's first vector at about half the cost.
enum class lyapunov_method { twin, variational, tangent };
std::string to_string(lyapunov_method m);
/// "twin" | "variational" | "tangent"; input_error otherwise.
lyapunov_method parse_lyapunov_method(std::string_view text);

struct lyapunov_settings {
  bool enabled = false;
  lyapunov_method method = lyapunov_method::twin;
  double eps = 1e-9;
  bool twin() const { return enabled && method == lyapunov_method::twin; }
  bool spectrum() const { return enabled && method == lyapunov_method::variational; }
};

struct bifurcation_spec {
  param_set params;
  axis_spec axis;
  integrator_settings integ;
  start_settings start;
  bool continuation = false;  // the final state of sample i seeds sample i + 1
  precision prec = precision::float64;
  bool keep_sections = true;  // false: integrate the recorded revolutions without storing them
  lyapunov_settings lyapunov;
  period_settings period;  // periods of the kept sections
};

/// Everything a sweep produced, in double whatever the precision (float values are exact).
struct bifurcation_result {
  std::vector<double> axis_values;    // [count]
  std::vector<model_params> samples;  // [count], resolved
  std::int64_t count = 0;
  int starts = 1;
  int sections = 0;
  std::vector<double> sections_data;   // [count][starts][sections][4]
  std::vector<double> initial_states;  // [count][starts][4]
  // Every observable the run computed (observables.hpp), [count][starts]: mle with a
  // Lyapunov method, period where sections are kept, the observers always.
  observable_columns values;
  std::vector<double> spectrum;  // [count][starts][4], 1/s, descending (variational)
  double wall_seconds = 0;
  double lane_steps = 0;
  double lane_steps_run = 0;  // of them, integrated by this process (a resume reuses the rest)
};

/// Progress: lane-steps done and total.
using progress_fn = std::function<void(double done, double total)>;

/// Host bytes one ensemble lane takes: state, coefficients, observers, twins, tangents and
/// `kept_sections` recorded sections.
double ensemble_lane_bytes(precision p, int kept_sections);

/// Bytes of the trig table (kernels::table_values) of N steps per revolution.
double table_bytes(precision p, int steps_per_rev, int blades);

/// Checks the integrator, start and Lyapunov settings (eps only when enabled) that sweeps
/// and maps share; input_error naming the option on the first problem. A float twin is
/// refused: a separation that keeps the twin linear (1e-9 of the orbit) is below float's
/// rounding, and one that float resolves (1e-4) is no longer linear at grazing orbits.
void check_run_settings(const integrator_settings& integ, const start_settings& start,
                        const lyapunov_settings& lyapunov, precision prec);

/// Checks the whole spec (every sample's parameters, integrator settings, memory) and throws
/// input_error on the first problem. run_bifurcation calls it first.
void check_spec(const bifurcation_spec& spec);

/// Total lane-steps the spec will integrate; a Lyapunov twin counts as a lane of its own.
double planned_lane_steps(const bifurcation_spec& spec);

/// The start states of a sweep: [count][starts][4] (continuation: only sample 0's are used).
std::vector<double> start_states(const bifurcation_spec& spec, const std::vector<model_params>& samples);

/// The sweep's identity as canonical JSON, as map_job_json is a map's: what its folder's
/// manifest keeps.
std::string sweep_job_json(const bifurcation_spec& spec, const backend& be);

/// How a sweep runs: samples go in parts (about 4096 sample-starts, at least 16 where the
/// samples allow), kept in dir/parts as they finish when dir is given, and reused by resume
/// (a damaged or foreign part is named through log and recomputed). A stop (e.g. SIGINT)
/// ends the run after the current backend call. The caller holds dir's lock.
struct sweep_run_options {
  std::string dir;  // empty: no parts kept
  bool resume = false;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const std::string&)> log;
  work_share share;     // a shard, or parts claimed from a coordinator (MPI); independent samples only
  bool compute = true;  // false (merge): every part must be saved already
  std::vector<std::string> import_parts;  // folders whose saved parts are taken in first (merge)
};

/// The parts a sweep is saved in (the units of --shard and MPI).
int sweep_parts(const bifurcation_spec& spec);

struct sweep_outcome {
  bool complete = true;     // false: stopped; the result is partial and the parts are kept
  bool share_done = false;  // a worker's parts saved; the result is the coordinator's
  int parts = 0, parts_resumed = 0, parts_damaged = 0;
  double lane_steps_run = 0;  // integrated by this process (resumed parts excluded)
};

bifurcation_result run_bifurcation(const bifurcation_spec& spec, backend& be,
                                   const progress_fn& progress = {}, const sweep_run_options& opts = {},
                                   sweep_outcome* outcome = nullptr);

/// After the outputs are written: the sweep's parts are removed.
void remove_sweep_parts(const std::string& dir);

/// Bytes of memory available to this process (physical, from the OS).
double available_memory_bytes();

/// input_error when `bytes` exceed 80 % of the available memory: "the <what> needs about ...
/// GiB of memory, more than the ... GiB available: <advice>".
void check_memory(double bytes, const std::string& what, const std::string& advice);

}  // namespace rotorsweep
