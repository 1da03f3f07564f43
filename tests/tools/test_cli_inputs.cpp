// The CLI against what users type: degenerate ranges, job files, errors before any work,
// parameters listed, help with examples.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_harness.hpp"

using namespace cli_harness;

namespace {

// Runs `args` and kills it if it has not ended after `limit_s`; returns the exit code and
// whether it had to be killed.
std::pair<int, bool> run_within(const std::string& args, double limit_s) {
  return run_and_signal(args, limit_s, SIGKILL);
}

}  // namespace

// A sweep a few ulps wide and a converged periodic orbit: plots whose ranges are narrower
// than their labels finish at once instead of filling memory with ticks.
TEST(cli_inputs, plots_of_ranges_a_few_ulps_wide_finish) {
  const std::vector<std::string> jobs = {
      "bifurcation --sweep c=2:2.0000000000000004:2 --transient 50 --sections 4 --steps-per-rev 64",
      "bifurcation --sweep omega=0.62:0.62:1 --transient 100 --sections 5 --steps-per-rev 1024",
      "lyapunov --sweep c=2:2.0000000000000004:2 --transient 20 --periods 20 --steps-per-rev 64",
      "map --x c=2:2.0000000000000004:2 --y y0=0.0100000048:0.0100000048000001:2 --transient 20 "
      "--sections 20 --steps-per-rev 64 --observables mle,amplitude",
  };
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto dir = work() / ("ulps-" + std::to_string(i));
    fs::remove_all(dir);
    const auto [code, killed] = run_within(jobs[i] + " --out " + dir.string(), 60);
    EXPECT_FALSE(killed) << jobs[i] << ": still running after 60 s";
    EXPECT_EQ(code, 0) << jobs[i];
  }
}
