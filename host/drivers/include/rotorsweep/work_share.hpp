/// \file
/// How a job's units (a map's tiles) are shared among processes: every unit here (the
/// default); one fixed shard of them (--shard I/N, each shard in a folder of its own, merged
/// afterwards); or claimed batch by batch from a coordinator (MPI ranks writing into one shared
/// folder). A unit's bytes are the same whoever computes it, so every share gives the bytes
/// of a one-process run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rotorsweep {

/// Shard `index` (0-based) of `count`: the units u with u % count == index, interleaved so
/// that a costly region of the grid is spread over the shards.
struct shard_spec {
  int index = 0, count = 1;
  bool active() const { return count > 1; }
  bool owns(std::int64_t unit) const { return unit % count == index; }
  std::string text() const { return std::to_string(index + 1) + "/" + std::to_string(count); }
};

/// A dynamic share: the coordinator's process hears once which units are left (after the
/// resume scan), then every process claims batches until none are left.
struct unit_claims {
  /// The coordinator only: the units left to compute (ascending) and the lanes each takes.
  std::function<void(const std::vector<int>& pending, const std::vector<std::size_t>& lanes)> announce;
  /// The next units for this process, about `lanes_wanted` lanes; empty when none are left.
  std::function<std::vector<int>(std::size_t lanes_wanted)> claim;
  /// The coordinator only: the units other processes saved since the last call (for the
  /// progress and the ETA of the whole job).
  std::function<std::vector<int>()> saved_elsewhere;
  /// The coordinator only, before the outputs: waits until every claimed unit is saved.
  /// Throws (the failing process's message) when one failed.
  std::function<void()> wait_saved;
};

/// How run_map shares its tiles.
struct work_share {
  shard_spec shard;
  unit_claims claims;   // claims.claim set: tiles come from it
  bool worker = false;  // not the coordinator: no folder checks, no resume scan, no outputs
};

/// The manifest's identity of a job run as a shard: the job's identity with the shard added,
/// so that a shard's folder is resumed only by the same shard. Tiles keep the job's own.
std::string sharded_job(const std::string& job, const shard_spec& shard);

}  // namespace rotorsweep
