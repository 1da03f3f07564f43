// The MPI job a process is a rank of, and the dynamic share of a map's tiles among ranks:
// rank 0 checks and owns the output folder, hands out tiles to every rank as it asks (itself
// included) and writes the outputs; every rank writes the tiles it computes into the shared
// folder. Without MPI (or not launched by mpirun) a process is rank 0 of 1.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "rotorsweep/work_share.hpp"

namespace rotorsweep::cli {

struct cluster_info {
  int rank = 0, size = 1;              // in the job
  int local_rank = 0, local_size = 1;  // on this node
  std::string host;
  bool active() const { return size > 1; }
};

/// MPI for the process's lifetime: initialised when launched by mpirun or srun (built with
/// MPI), finalised at the end. One per program (main.cpp).
class cluster_session {
 public:
  cluster_session();
  ~cluster_session();
  cluster_session(const cluster_session&) = delete;
  cluster_session& operator=(const cluster_session&) = delete;
};

const cluster_info& cluster();

/// The `info` line: the MPI library built in, or how to build with one.
std::string mpi_description();

/// Rank 0's verdict on the job before any work (0: go, else the exit status every rank
/// returns), sent to every rank; on rank 0 `status` is the verdict, elsewhere it is ignored.
int agree_to_start(int status);

/// Ends every rank of the job at once (a failed rank): the tiles saved so far stay.
[[noreturn]] void abort_job(int status);

/// One rank's side of the share of a map's tiles (work_share.claims).
class tile_share {
 public:
  virtual ~tile_share() = default;
  virtual unit_claims claims() = 0;
  /// After this rank's run_map returned (finished, stopped or failed): rank 0 waits for the
  /// others to leave; another rank tells rank 0 it leaves.
  virtual void leave() = 0;
  /// A worker's failure, for rank 0's message before it ends the job.
  virtual void fail(const std::string& message) = 0;
  /// Rank 0: the tiles each rank computed ("0:6 1:5 2:5"), the load balance.
  virtual std::string balance() const { return ""; }
};

/// The share for this rank of the units (`unit`: "tile" for maps, "part" for sweeps, saved as
/// DIR/<unit>s/<unit>_NNNNNN.bin); `stop` (a signal) makes rank 0 hand out no more. Null
/// without an MPI job.
std::unique_ptr<tile_share> make_tile_share(const std::string& dir, const std::atomic<bool>* stop,
                                            const std::string& unit = "tile");

}  // namespace rotorsweep::cli
