// The rotorsweep program: its command line (command_line.cpp), run once.
#include <string>
#include <vector>

#include "cli.hpp"
#include "cluster.hpp"
#include "rotorsweep/builtin_backends.hpp"

int main(int argc, char** argv) {
  rotorsweep::register_builtin_backends();
  // MPI, when launched by mpirun or srun, for the whole run.
  const rotorsweep::cli::cluster_session mpi;
  return rotorsweep::cli::run_command_line(std::vector<std::string>(argv + 1, argv + argc));
}
