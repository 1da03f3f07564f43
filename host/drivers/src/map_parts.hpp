// The parts of a map that its units share: the job's Lyapunov settings, a row's pixels,
// the tile layout and files, the folder's manifest. Internal to the drivers.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rotorsweep/map.hpp"
#include "rotorsweep/observables.hpp"

namespace rotorsweep::detail {

namespace fs = std::filesystem;

/// The map's Lyapunov settings: on exactly when mle is observed.
lyapunov_settings map_lyapunov(const map_spec& s);
/// Lanes integrated per pixel-start in the recorded revolutions: a twin counts as a lane.
double recorded_lanes(const map_spec& s);
/// The pixels of row r (the y value set first, then every x value), resolved and validated.
std::vector<model_params> row_params(const map_spec& s, std::int64_t r);

// 02: the observables' columns in the table's order.
inline constexpr char tile_magic[8] = {'R', 'S', 'T', 'I', 'L', 'E', '0', '4'};

struct tile_header {
  char magic[8];
  std::uint64_t job;
  std::int32_t tile, row0, rows, nx, starts;
  std::int32_t has_mle, has_spectrum, has_period, has_attractors;
  std::int32_t has_signature;
};

/// One tile's results, [rows][NX][K] (attractors [rows][NX]).
struct tile_data {
  int tile = 0, row0 = 0, rows = 0;
  observable_columns values;
  std::vector<double> spectrum, initial;
  std::vector<std::int32_t> attractors;
  std::vector<double> signature;  // basin maps: [rows][NX][signature_values]
};

/// Per pixel of a basin map: canonical point, mean and spread of its sections (scaled).
inline constexpr int signature_values = basin_signature_values;

/// Which rows a tile holds and which results a tile file carries.
struct layout {
  const map_spec& s;
  int rows_per_tile, tiles;
  bool mle, spectrum, period, attractors, basin;
  explicit layout(const map_spec& spec)
      : s(spec),
        rows_per_tile(spec.rows_per_tile()),
        tiles(spec.tile_count()),
        mle(spec.observes(observable::mle)),
        spectrum(mle && spec.lyapunov.method == lyapunov_method::variational),
        period(spec.keeps_sections()),
        attractors(spec.start.starts > 1),
        basin(spec.basin()) {}
  int row0(int t) const { return t * rows_per_tile; }
  int rows(int t) const {
    return static_cast<int>(std::min<std::int64_t>(rows_per_tile, s.y.count - row0(t)));
  }
  std::size_t pixels(int t) const { return std::size_t(rows(t)) * std::size_t(s.x.count); }
  std::size_t lanes(int t) const { return pixels(t) * s.start.starts; }
  /// Whether the map computes (and its tiles carry) observable o.
  bool computes(observable o) const;
  void allocate(tile_data& d, int t) const;
  std::size_t file_bytes(int t) const;
};

/// The job's hash that tile files carry.
std::uint64_t job_hash(const std::string& job_json);
void write_tile(const fs::path& dir, const layout& L, std::uint64_t job, const tile_data& d);
/// A tile file that belongs to this job and has every byte; anything else is not a tile.
/// What a tile file holds: nothing, this job's tile, or something else (another job's,
/// another build's format, or bytes that fail the tile's checksum: say which in `why`).
enum class tile_state { missing, valid, damaged };
tile_state check_tile(const fs::path& dir, const layout& L, std::uint64_t job, int t,
                      std::string* why = nullptr);
inline bool tile_valid(const fs::path& dir, const layout& L, std::uint64_t job, int t) {
  return check_tile(dir, L, job, t) == tile_state::valid;
}
/// The tile's file, for messages.
fs::path tile_path(const fs::path& dir, int t);
/// Reads a tile that check_tile found valid.
tile_data read_tile(const fs::path& dir, const layout& L, int t);
/// The map's result from its saved tiles, whichever process wrote them (basins labelled).
void assemble_from_tiles(const map_spec& spec, const layout& L, const fs::path& dir, std::uint64_t hash,
                         map_result& r);

}  // namespace rotorsweep::detail
