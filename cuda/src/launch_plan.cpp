#include "launch_plan.hpp"

#include <algorithm>

namespace rotorsweep::cuda {

namespace {
// At most this many streams of pieces; more pieces (small test pieces of big ensembles) take
// turns on two.
constexpr std::size_t max_piece_streams = 64;
std::size_t whole_warps(std::size_t n) { return (n + 31) / 32 * 32; }
}  // namespace

launch_plan plan_launches(std::size_t lanes, std::size_t chunk, std::size_t wave_threads,
                          kernels::lyapunov_mode mode, int revs, const gpu_launch_options& o) {
  launch_plan p;
  p.lanes = lanes;
  p.chunk = chunk;
  p.single = chunk >= lanes;
  std::size_t piece = lanes;
  if (p.single && (o.piece_lanes > 0 || o.max_pieces > 0)) {
    const std::size_t lane_threads = mode == kernels::lyapunov_mode::twin ? 2 : 1;
    const auto least = static_cast<std::size_t>(double(wave_threads) * o.piece_wave);
    const auto most = static_cast<std::size_t>(std::max(o.max_pieces, 1));
    const std::size_t want =
        o.piece_lanes > 0 ? o.piece_lanes : std::max(least / lane_threads, (lanes + most - 1) / most);
    piece = std::min(lanes, whole_warps(want));
  }
  p.pieced = piece < lanes;
  p.part = p.pieced ? piece : chunk;
  p.parts = (lanes + p.part - 1) / p.part;
  p.own_streams = o.piece_streams && p.pieced && p.parts <= max_piece_streams;
  // The exponents' kernels sum a launch's logarithms in T before adding them to the double
  // counters, so only the plain mode's launches may be shorter than a call.
  p.launch_revs = p.pieced && o.launch_revolutions > 0 && mode == kernels::lyapunov_mode::none
                      ? o.launch_revolutions
                      : std::max(revs, 1);
  return p;
}

std::size_t chunk_for_memory(std::size_t wanted, std::size_t fit) {
  return fit < wanted ? std::max<std::size_t>(32, fit / 2 / 32 * 32) : wanted;
}

std::pair<std::size_t, std::size_t> gpu_range(std::size_t padded, std::size_t g, std::size_t G) {
  const std::size_t warps = (padded + 31) / 32;
  return {std::min(padded, warps * g / G * 32), std::min(padded, warps * (g + 1) / G * 32)};
}

int piece_rank(std::size_t k, std::size_t parts) {
  return std::min(static_cast<int>(k), std::max(0, static_cast<int>(parts) - 3));
}

}  // namespace rotorsweep::cuda
