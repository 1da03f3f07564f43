// How a call's lanes go through one GPU: in chunks that fit its memory, a chunk that fits in
// pipelined pieces, and how many revolutions a launch takes. Pure host arithmetic, tested
// without a GPU.
#pragma once

#include <cstddef>
#include <utility>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/kernels/core/lanes.hpp"

namespace rotorsweep::cuda {

struct launch_plan {
  std::size_t lanes = 0;     // of this GPU's range
  std::size_t chunk = 0;     // lanes a buffer holds
  bool single = false;       // the range fits one buffer
  bool pieced = false;       // ... and goes through it in pieces
  std::size_t part = 0;      // lanes of a piece or chunk (the last one may be shorter)
  std::size_t parts = 0;     // pieces or chunks
  bool own_streams = false;  // every piece on a stream of its own, all queued at once
  int launch_revs = 1;       // revolutions a launch takes

  std::size_t part_begin(std::size_t i) const { return i * part; }
  std::size_t part_size(std::size_t i) const {
    return part < lanes - part_begin(i) ? part : lanes - part_begin(i);
  }
};

/// The plan for `lanes` lanes of which a buffer holds `chunk` (the caller has capped it by
/// the options and the GPU's memory) on a GPU that keeps `wave_threads` threads resident.
launch_plan plan_launches(std::size_t lanes, std::size_t chunk, std::size_t wave_threads,
                          kernels::lyapunov_mode mode, int revs, const gpu_launch_options& o);

/// Lanes a buffer holds when `fit` lanes fit the GPU's memory and `wanted` are asked for: all
/// of them, or half of what fits (two buffers take turns), in whole warps.
std::size_t chunk_for_memory(std::size_t wanted, std::size_t fit);

/// The lane range [begin, end) of GPU g of G over `padded` lanes, in whole warps.
std::pair<std::size_t, std::size_t> gpu_range(std::size_t padded, std::size_t g, std::size_t G);

/// The priority rank of piece k of `parts` (0 = the highest): the first piece the highest,
/// then down, the last three sharing the lowest (a piece left alone at the end would drain
/// after each of its launches with nothing beside it).
int piece_rank(std::size_t k, std::size_t parts);

}  // namespace rotorsweep::cuda
