// Same job, same bytes: no output depends on threads, batch or tile sizes, or on how a run
// was interrupted and resumed, for every observable and Lyapunov method.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cli_harness.hpp"

using namespace cli_harness;

namespace {

// Runs `job` once per way of running it, each into its own folder, and compares every
// folder with the first.
void expect_same_bytes(const std::string& name, const std::string& job, const std::vector<std::string>& ways,
                       int at_least) {
  const auto ref = work() / (name + "-0");
  for (std::size_t i = 0; i < ways.size(); ++i) {
    const auto dir = work() / (name + "-" + std::to_string(i));
    fs::remove_all(dir);
    const auto r = run(job + " " + ways[i] + " --out " + dir.string());
    ASSERT_EQ(r.code, 0) << job << " " << ways[i] << ": " << r.err;
    if (i > 0) {
      SCOPED_TRACE(job + " " + ways[i]);
      expect_same_outputs(ref, dir, at_least);
    }
  }
}

const std::string grid =
    "--x omega=0.3:0.9:8 --y y0=0.0100000048:0.0100002:6 --steps-per-rev 128 --transient 10 --sections 30 "
    "--observables mle,period,amplitude,max_force,contact_fraction,flag --starts 2";

}  // namespace

TEST(cli_bytes, maps_do_not_depend_on_threads_batches_or_tiles) {
  // Every method once; the drivers' tests cut calls and batches for each precision and backend.
  for (const auto& [method, prec] : std::vector<std::pair<std::string, std::string>>{
           {"twin", "double"}, {"variational", "float"}, {"tangent", "double"}}) {
    const std::string job = "map " + grid + " --method " + method + " --precision " + prec;
    expect_same_bytes("map-" + method + "-" + prec, job,
                      {"--threads 1 --batch-lanes 16 --tile-rows 1", "--threads 2 --batch-lanes 40 --tile-rows 4"},
                      14);
  }
}

TEST(cli_bytes, continuation_maps_do_not_depend_on_threads_batches_or_tiles) {
  expect_same_bytes("map-chain", "map " + grid + " --continuation x",
                    {"--threads 1 --batch-lanes 16 --tile-rows 1", "--threads 2 --tile-rows 3"}, 14);
}

TEST(cli_bytes, sweeps_do_not_depend_on_threads) {
  const std::string sweep = "--sweep omega=0.3:0.9:24 --steps-per-rev 128 --transient 10 --starts 2";
  for (const char* method : {"twin", "variational", "tangent"})
    expect_same_bytes(std::string("lyapunov-") + method,
                      "lyapunov " + sweep + " --periods 40 --method " + method,
                      {"--threads 1", "--threads 2"}, 6);
  expect_same_bytes("bifurcation", "bifurcation " + sweep + " --sections 20", {"--threads 1", "--threads 2"},
                    6);
}

// A map interrupted and resumed with other threads and batch sizes gives the bytes of one
// uninterrupted run.
TEST(cli_bytes, a_map_resumed_with_other_batches_gives_the_same_bytes) {
  const std::string job = "map " + grid + " --tile-rows 1";
  const auto ref = work() / "resumed-ref", dir = work() / "resumed";
  fs::remove_all(ref);
  fs::remove_all(dir);
  ASSERT_EQ(run(job + " --out " + ref.string()).code, 0);
  // Ctrl-C once the first tiles are saved, then resume with other settings.
  const auto [code, sent] = run_and_signal_when(
      job + " --threads 1 --batch-lanes 24 --out " + dir.string(),
      [&](double) { return saved_tiles(dir) > 0; }, SIGINT);
  if (sent) {
    EXPECT_TRUE(code == 130 || code == 0) << code;
  }
  const auto r = run(job + " --threads 2 --batch-lanes 1000 --resume --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  expect_same_outputs(ref, dir, 14);
}
