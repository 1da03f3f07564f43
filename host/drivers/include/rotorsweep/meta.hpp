/// \file
/// meta.json: every base parameter, the grid, integrator settings, backend and timing.
#pragma once

#include <string>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/map.hpp"

namespace rotorsweep {

/// The version string of this build.
std::string version();

/// Extra facts the CLI knows and the driver does not.
struct run_context {
  std::string command;       // "bifurcation"
  std::string command_line;  // as typed
  std::string preset;
  std::string plot;
  double convergence_max_diff = -1;  // scaled state, < 0 = not checked
};

/// meta.json text for a finished sweep.
std::string bifurcation_meta_json(const bifurcation_spec& spec, const bifurcation_result& r,
                                  const backend& be, const run_context& ctx);

}  // namespace rotorsweep

namespace rotorsweep {

enum class plot_coord;

/// Writes poincare.npy, axis.npy, starts.npy, the observables, bifurcation.png and (last)
/// meta.json into dir, each atomically.
void write_bifurcation_outputs(const std::string& dir, const bifurcation_spec& spec,
                               const bifurcation_result& r, const backend& be, const run_context& ctx,
                               plot_coord coord);

/// Writes mle.npy, axis.npy, starts.npy, the observables, lyapunov.png and (last) meta.json.
void write_lyapunov_outputs(const std::string& dir, const bifurcation_spec& spec, const bifurcation_result& r,
                            const backend& be, const run_context& ctx);

/// Facts about a map run the CLI knows.
struct map_context {
  std::string command_line;
  std::string preset;
  bool log_scale = false;  // --log: magnitudes on a log colour scale
};

/// meta.json text for a finished map.
std::string map_meta_json(const map_spec& spec, const map_outcome& outcome, const backend& be,
                          const map_context& ctx);

/// Writes x.npy, y.npy, one <observable>.npy and .png each, attractors.npy/.png and
/// starts.npy (K > 1), spectrum.npy (variational mle) and (last) meta.json, each atomically.
void write_map_outputs(const std::string& dir, const map_spec& spec, const map_outcome& outcome,
                       const backend& be, const map_context& ctx);

}  // namespace rotorsweep
