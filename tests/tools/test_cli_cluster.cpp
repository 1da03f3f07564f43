// Beyond one process: shards merged, and MPI ranks (mpirun --oversubscribe -np 2 and 3, a
// rank killed and the job resumed with another rank count) give the bytes of one process.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "cli_harness.hpp"

using namespace cli_harness;

namespace {

// Sixteen tiles of two rows; every observable a map keeps.
const std::string grid =
    "map --x omega=0.3:0.9:10 --y y0=0.0100000048:0.0100002:32 --steps-per-rev 128 --transient 10 "
    "--observables mle,period,amplitude,max_force,contact_fraction,flag --starts 2 --tile-rows 2";
const std::string job = grid + " --sections 40";

fs::path reference() {
  const auto dir = work() / "reference";
  if (!fs::exists(dir / "meta.json")) {
    fs::remove_all(dir);
    const auto r = run(job + " --out " + dir.string());
    EXPECT_EQ(r.code, 0) << r.err;
  }
  return dir;
}

// A shell command's exit code and its stderr (stdout dropped).
result shell(const std::string& cmd) {
  const auto err = work() / "shell_stderr.txt";
  const int status = std::system((cmd + " >/dev/null 2>" + err.string()).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, "", slurp(err)};
}

// mpirun as a root user too (CI), oversubscribing this machine's cores.
std::string mpirun(int ranks) {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
         "mpirun --oversubscribe -np " +
         std::to_string(ranks) + " " + ROTORSWEEP_BIN + " ";
}

// Why MPI tests cannot run here, or empty.
std::string no_mpi() {
  if (shell("command -v mpirun").code != 0) return "no mpirun on PATH (apt-get install openmpi-bin)";
  if (run("info").out.find("MPI: yes") == std::string::npos)
    return "rotorsweep was built without MPI (ROTORSWEEP_ENABLE_MPI, libopenmpi-dev)";
  return "";
}

}  // namespace

TEST(cli_cluster, shards_merged_give_the_bytes_of_one_process) {
  const auto ref = reference();
  std::string dirs;
  for (int i = 1; i <= 3; ++i) {
    const auto dir = work() / ("shard" + std::to_string(i));
    fs::remove_all(dir);
    const auto r = run(job + " --shard " + std::to_string(i) + "/3 --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("shard " + std::to_string(i) + "/3 done"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "mle.npy")) << "a shard writes no outputs";
    dirs += " " + dir.string();
  }
  EXPECT_EQ(saved_tiles(work() / "shard1"), 6);  // tiles 0, 3, ..., 15
  // A shard run again finds its tiles and computes nothing.
  const auto again = run(job + " --shard 2/3 --resume --out " + (work() / "shard2").string());
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("5 of 16 tiles already saved"), std::string::npos) << again.err;
  const auto out = work() / "merged";
  fs::remove_all(out);
  const auto m = run("merge" + dirs + " --out " + out.string());
  ASSERT_EQ(m.code, 0) << m.err;
  expect_same_outputs(ref, out);
  EXPECT_FALSE(fs::exists(out / "tiles")) << "a finished map keeps no tiles";
  EXPECT_EQ(saved_tiles(work() / "shard3"), 5) << "merge takes the shards' tiles, it does not move them";
}

TEST(cli_cluster, merge_refuses_shards_of_other_jobs_missing_or_unfinished_ones_by_name) {
  const auto a = work() / "m_a", b = work() / "m_b", c = work() / "m_c", other = work() / "m_other";
  for (const auto& d : {a, b, c, other}) fs::remove_all(d);
  ASSERT_EQ(run(job + " --shard 1/2 --out " + a.string()).code, 0);
  ASSERT_EQ(run(job + " --shard 2/2 --out " + b.string()).code, 0);
  ASSERT_EQ(run(job + " --shard 1/3 --out " + c.string()).code, 0);
  ASSERT_EQ(run(grid + " --sections 41 --shard 2/2 --out " + other.string()).code, 0);
  const auto out = work() / "m_out";
  const std::pair<std::string, std::string> cases[] = {
      {a.string(), "shard 2/2 is missing"},
      {a.string() + " " + a.string(), "given twice"},
      {a.string() + " " + other.string(), "another job"},
      {a.string() + " " + c.string(), "one N"},
      {reference().string() + " " + a.string(), "is not a shard"},
      {(work() / "nowhere").string(), "no rotorsweep job"},
  };
  for (const auto& [dirs, why] : cases) {
    const auto r = run("merge " + dirs + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << dirs << ": " << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << dirs << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << dirs;
  }
  // A tile gone from a shard: named, before anything is written.
  fs::remove(a / "tiles" / "tile_000002.bin");
  const auto r = run("merge " + a.string() + " " + b.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("lacks tiles 2"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  expect_refused({{"not I/N", job + " --shard 2"},
                  {"zero", job + " --shard 0/3"},
                  {"I > N", job + " --shard 4/3"},
                  {"more shards than tiles", job + " --shard 1/17"}},
                 "bad_shard");
}

TEST(cli_cluster, mpi_ranks_give_the_bytes_of_one_process) {
  if (const auto why = no_mpi(); !why.empty()) GTEST_SKIP() << why;
  const auto ref = reference();
  for (int ranks : {2, 3}) {
    const auto dir = work() / ("mpi" + std::to_string(ranks));
    fs::remove_all(dir);
    const auto r = shell(mpirun(ranks) + job + " --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("on " + std::to_string(ranks) + " MPI ranks"), std::string::npos) << r.err;
    expect_same_outputs(ref, dir);
  }
  // Shards are a one-process way; under mpirun the ranks share the tiles themselves.
  const auto r = shell(mpirun(2) + job + " --shard 1/2 --out " + (work() / "mpi_shard").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("give --shard without mpirun"), std::string::npos) << r.err;
}

TEST(cli_cluster, a_killed_rank_leaves_a_folder_that_resumes_with_any_rank_count) {
  if (const auto why = no_mpi(); !why.empty()) GTEST_SKIP() << why;
  // Long enough to be killed in the middle: 16 tiles of ~0.3 s each per rank.
  const std::string slow = grid + " --sections 2000";
  const auto ref = work() / "slow_reference";
  if (!fs::exists(ref / "meta.json")) {
    fs::remove_all(ref);
    ASSERT_EQ(run(slow + " --out " + ref.string()).code, 0);
  }
  const auto dir = work() / "mpi_killed";
  fs::remove_all(dir);
  std::thread killer([&] {
    // Rank 1 (a worker), once some tiles are saved.
    for (int i = 0; i < 400 && saved_tiles(dir) < 3; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    // The newest matching process is a rank ([r]: the pattern does not match this shell).
    std::system(("pkill -9 -f -n '[r]otorsweep " + slow.substr(0, 20) + ".*" + dir.filename().string() + "'")
                    .c_str());
  });
  const auto killed = shell(mpirun(3) + slow + " --out " + dir.string());
  killer.join();
  EXPECT_NE(killed.code, 0) << "the job ended although a rank was killed";
  EXPECT_FALSE(fs::exists(dir / "mle.npy"));
  const int saved = saved_tiles(dir);
  EXPECT_GT(saved, 0);
  const auto resumed = shell(mpirun(2) + slow + " --resume --out " + dir.string());
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("of 16 tiles already saved"), std::string::npos) << resumed.err;
  expect_same_outputs(ref, dir);
}

TEST(cli_cluster, mpi_sweeps_share_their_parts_and_a_continuation_runs_on_rank_0) {
  if (const auto why = no_mpi(); !why.empty()) GTEST_SKIP() << why;
  // Enough samples for several parts (about 4096 sample-starts each).
  const std::string sweeps[] = {
      "lyapunov --sweep omega=0.3:0.9:5000 --periods 20 --steps-per-rev 64 --transient 5 --starts 2 "
      "--method variational",
      "bifurcation --sweep omega=0.3:0.9:9000 --sections 8 --steps-per-rev 64 --transient 5",
      "bifurcation --sweep omega=0.3:0.9:300 --sections 8 --steps-per-rev 64 --transient 5 --continuation"};
  int i = 0;
  for (const auto& sweep : sweeps) {
    SCOPED_TRACE(sweep);
    const auto ref = work() / ("sweep_ref" + std::to_string(i)),
               dir = work() / ("sweep_mpi" + std::to_string(i));
    ++i;
    fs::remove_all(ref);
    fs::remove_all(dir);
    ASSERT_EQ(run(sweep + " --out " + ref.string()).code, 0);
    const auto r = shell(mpirun(3) + sweep + " --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const bool chain = sweep.find("--continuation") != std::string::npos;
    EXPECT_NE(r.err.find(chain ? "rank 0 alone" : "on 3 MPI ranks"), std::string::npos) << r.err;
    expect_same_outputs(ref, dir, 8);
  }
}

TEST(cli_cluster, sweep_shards_merged_give_the_bytes_of_one_process) {
  const std::string sweep =
      "lyapunov --sweep omega=0.3:0.9:200 --periods 20 --steps-per-rev 64 --transient 5 --starts 2 "
      "--method variational";
  const auto ref = work() / "sweep_shard_ref";
  fs::remove_all(ref);
  ASSERT_EQ(run(sweep + " --out " + ref.string()).code, 0);
  std::string dirs;
  for (int i = 1; i <= 3; ++i) {
    const auto dir = work() / ("sweep_shard" + std::to_string(i));
    fs::remove_all(dir);
    const auto r = run(sweep + " --shard " + std::to_string(i) + "/3 --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.err;
    dirs += " " + dir.string();
  }
  const auto out = work() / "sweep_merged";
  fs::remove_all(out);
  const auto m = run("merge" + dirs + " --out " + out.string());
  ASSERT_EQ(m.code, 0) << m.err;
  expect_same_outputs(ref, out, 8);
  expect_refused({{"a continuation", "bifurcation --sweep omega=0.3:0.9:50 --continuation --shard 1/2"},
                  {"more shards than parts", "bifurcation --sweep omega=0.3:0.9:50 --shard 1/17"}},
                 "bad_sweep_shard");
}
