/// \file
/// Dense 2-D parameter maps (DESIGN 4 `map`): any two parameters, per-pixel observables that
/// share one integration, K starts per pixel with a count of distinct attractors, and tiles
/// persisted as they finish so that a killed run resumes where it stopped.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "rotorsweep/analysis.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/observables.hpp"
#include "rotorsweep/work_share.hpp"

namespace rotorsweep {

/// A map job. The grid is NY rows (y values) by NX columns (x values); row 0 is y.from.
struct map_spec {
  param_set params;
  axis_spec x, y;
  integrator_settings integ;    // sections = revolutions recorded after the transient (the
                                // averaging length of mle and of every observer)
  start_settings start;         // K = start.starts initial states per pixel
  bool continuation_x = false;  // each row is a chain along x (the paper's method)
  precision prec = precision::float64;
  lyapunov_settings lyapunov;  // method and eps; enabled when mle is observed
  period_settings period;
  adaptive_settings adaptive;   // settled lanes stop early (independent pixels only)
  int period_window = 0;        // M: last sections kept for periods and attractors (0 = automatic)
  double attractor_tol = 1e-3;  // scaled state: starts on the same periodic orbit
  std::vector<observable> observables;
  int tile_rows = 0;  // rows per tile (0 = automatic)

  bool observes(observable o) const;
  /// A basin map: an axis is a component of the initial state (`state.x`); every pixel is
  /// labelled with the attractor it reaches, matched across the whole map.
  bool basin() const;
  /// M after defaults: min(sections, max(2 max_period, 4 max_period)).
  int window() const;
  /// Whether sections must be kept (periods or attractors asked for).
  bool keeps_sections() const;
  int rows_per_tile() const;
  int tile_count() const;
};

/// Checks everything (grid, every pixel's parameters, settings, memory); input_error on the
/// first problem.
void check_map_spec(const map_spec& spec);

/// Lane-steps the whole map integrates; a Lyapunov twin counts as a lane of its own.
double map_lane_steps(const map_spec& spec);

/// An attractor of a basin map: its period (0: not periodic), a point of it (a periodic
/// orbit's section with the least first component; a cloud's mean), the pixels it attracts
/// and the first of them (row-major).
struct basin_attractor {
  int period = 0;
  std::array<double, 4> point{};
  std::int64_t pixels = 0, first_pixel = 0;
};

/// Values per pixel of a basin map's signature.
inline constexpr int basin_signature_values = 12;

/// A basin map pixel's signature from its last M sections ([M][4]) and period: the canonical
/// point (the orbit's section with the least scaled first component; NaN when not periodic),
/// then the mean and the spread of the sections, all scaled (section_scale).
void basin_signature(const double* sections, int M, int period, const model_params& p, double* out);

/// Labels every pixel with an attractor id, matched across the map (basin maps): `signature`
/// holds per pixel its canonical point, section mean and spread (scaled, 12 values), periods
/// and flags its period and flag; ids start at 1 in row-major order of first appearance, 0 is a
/// flagged pixel. Periodic pixels match by period and canonical point within tol; others by
/// their clouds' centre and spread, as count_attractors.
std::vector<std::int32_t> label_basins(const std::vector<double>& signature,
                                       const std::vector<double>& periods, const std::vector<double>& flags,
                                       double tol, const std::array<double, 4>& scale,
                                       std::vector<basin_attractor>& out);

/// Per-pixel results, [NY][NX][K] (attractors [NY][NX]); double whatever the precision.
struct map_result {
  std::int64_t nx = 0, ny = 0;
  int starts = 1;
  std::vector<double> x_values, y_values;
  // Every observable the map computed (observables.hpp): mle when observed, period when
  // sections are kept, the observers always.
  observable_columns values;
  std::vector<double> spectrum;          // [..][4], variational mle only
  std::vector<std::int32_t> attractors;  // [NY][NX]; K > 1: distinct ones; a basin map: the id
  std::vector<basin_attractor> basins;   // a basin map: attractor id k is basins[k - 1]
  std::vector<double> initial_states;    // [..][4]; K > 1 only
};

/// Progress of a running map.
struct map_progress {
  int tiles_done = 0, tiles_total = 0;
  double lane_steps_done = 0, lane_steps_total = 0;
  double lane_steps_per_second = 0;  // of this process's integration so far
  double eta_seconds = -1;
  bool batch_finished = false;  // true right after tiles were saved
};

/// Seconds left of a map with `lane_steps_left` to go, after this process integrated
/// `run_steps` lane-steps in `elapsed` seconds, given the start-up calibration's rate
/// (0: none). A map's rows differ in cost (contact grows along y0, say), so early on the
/// rate of the tiles done says little about the rest: the calibration, which sampled the
/// whole grid, and the observed rate are weighed by the fraction of this run's work done
/// (harmonic mean, i.e. time per lane-step). -1 when neither rate is known.
double map_eta_seconds(double lane_steps_left, double run_steps, double elapsed, double calibration_rate);

/// Rows of a batch that share one patch (see map_patch_order).
inline constexpr std::size_t map_patch_rows = 4;

/// Position of pixel (row, column) of a batch of `rows` x `columns` pixels in the order its
/// lanes are laid out: rows in groups of map_patch_rows (the last group may be shorter),
/// column by column within a group. A SIMD batch or a GPU warp so holds a patch of the map
/// a few pixels wide in both axes instead of a strip of one row: neighbours in either axis
/// meet the ring at nearly the same steps, so fewer batches take the contact stages for a
/// few of their lanes. The order changes no pixel's result (each lane's path is its own).
inline std::size_t map_patch_order(std::size_t row, std::size_t column, std::size_t rows,
                                   std::size_t columns) {
  const std::size_t r0 = row - row % map_patch_rows;
  const std::size_t height = rows - r0 < map_patch_rows ? rows - r0 : map_patch_rows;
  return r0 * columns + column * height + (row - r0);
}

/// How run_map treats the output folder and reports.
struct map_run_options {
  bool resume = false;
  bool overwrite = false;                   // replace rotorsweep's own outputs of another (or this) job
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT): stop after saving tiles
  std::function<void(const map_progress&)> progress;
  std::function<void(const std::string&)> log;  // one-line notes (resume, calibration)
  bool calibrate = true;
  std::size_t batch_lanes = 0;            // lanes per backend call (0 = the backend's preferred_lanes())
  work_share share;                       // a shard, or tiles claimed from a coordinator (MPI)
  bool compute = true;                    // false (merge): every tile must be saved already
  std::vector<std::string> import_tiles;  // folders whose saved tiles are taken in first (merge)
};

// share_done: this process's tiles are saved; the outputs are another's (a shard's merge, the
// coordinator's rank).
enum class map_status { complete, already_complete, interrupted, share_done };

struct map_outcome {
  map_status status = map_status::complete;
  map_result result;  // filled when complete
  int tiles_done = 0, tiles_total = 0, tiles_resumed = 0;
  int tiles_damaged = 0;      // saved tiles found damaged on resume and recomputed
  double wall_seconds = 0;    // this process's integration
  double lane_steps_run = 0;  // integrated by this process
  double estimate_seconds = -1, calibration_rate = 0;
  std::int64_t lanes_settled = 0;  // adaptive: lanes this process stopped early
};

/// The job's identity as canonical JSON: every setting that changes a result byte, plus
/// the backend's result_identity(). Resume compares it with the folder's manifest.
std::string map_job_json(const map_spec& spec, const backend& be);

/// Runs (or, with resume, continues) the map whose tiles live in dir/tiles and whose
/// identity is in dir's manifest (output_folder.hpp; the caller holds the folder's lock).
/// Input problems (check_folder's: another job, an unfinished map without resume, a folder
/// that is not rotorsweep's) throw input_error before any work. Finished tiles are written
/// atomically as they complete; with every tile present the result is assembled from the
/// tile files, so a resumed run gives the same bytes as an uninterrupted one.
map_outcome run_map(const map_spec& spec, backend& be, const std::string& dir, const map_run_options& opts);

/// After the outputs are written: marks the job complete and removes the tiles.
void finish_map_dir(const std::string& dir);

/// Removes the tiles of a map whose job is marked complete: a kill between marking it and
/// removing them leaves them behind, and the next --resume finishes the cleanup.
void remove_finished_tiles(const std::string& dir);

/// Counts distinct attractors among K starts from their kept sections ([K][M][4]), periods
/// and flags: flagged starts are not counted; periodic starts are the same attractor when
/// they share the period and one's last section lies within tol (scaled) of one of the
/// other's last p sections; non-periodic ones when their scaled section clouds have the same
/// centre and spread (means within 0.35 standard deviations, deviations within 1.4x).
int count_attractors(const double* sections, int M, const std::int32_t* periods, const std::uint8_t* flags,
                     int K, const model_params& p, double tol);

}  // namespace rotorsweep
