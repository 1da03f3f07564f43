// The rotorsweep binary end to end: outputs, errors (one line, exit 2, nothing written),
// job files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_harness.hpp"

namespace fs = std::filesystem;

using namespace cli_harness;

namespace {

const std::string small = "--transient 2 --sections 3 --steps-per-rev 256";

}  // namespace

TEST(cli, bifurcation_writes_every_output) {
  const auto dir = work() / "ok";
  const auto r = run("bifurcation --sweep omega=0.3:0.6:6 " + small + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"poincare.npy", "axis.npy", "starts.npy", "max_force.npy", "amplitude.npy",
                        "contact_fraction.npy", "flag.npy", "bifurcation.png", "meta.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".part") << e.path();
  const auto npy = slurp(dir / "poincare.npy");
  EXPECT_NE(npy.find("'shape': (6, 3, 4)"), std::string::npos);
  EXPECT_EQ(npy.size() % 64, (6 * 3 * 4 * 8) % 64);
  const auto meta = slurp(dir / "meta.json");
  for (const char* key :
       {"\"steps_per_rev\": 256", "\"omega\"", "\"y0\"", "\"backend\"", "\"lane_steps_per_second\"",
        "\"precision\": \"double\"", "\"mode\": \"independent\""})
    EXPECT_NE(meta.find(key), std::string::npos) << key;
  EXPECT_EQ(lines(r.err), 2) << r.err;  // what it runs and the summary, when stderr is not a terminal
  EXPECT_NE(r.err.find("lane-steps/s"), std::string::npos);
}

TEST(cli, float_precision_and_multi_start_shapes) {
  const auto dir = work() / "float";
  const auto r = run("bifurcation --sweep y0=0.0100001:0.0100002:3 --starts 2 --precision float " + small +
                     " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto npy = slurp(dir / "poincare.npy");
  EXPECT_NE(npy.find("'descr': '<f4'"), std::string::npos);
  EXPECT_NE(npy.find("'shape': (3, 2, 3, 4)"), std::string::npos);
}

TEST(cli, bad_input_gets_one_line_and_exit_2_before_any_work) {
  const std::string sweep = "--sweep omega=0.3:0.6:4 " + small;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unknown parameter", "bifurcation " + sweep + " --set foo=1"},
      {"unknown sweep name", "bifurcation --sweep speed=0.3:0.6:4 " + small},
      {"NaN value", "bifurcation " + sweep + " --set mu=nan"},
      {"R <= L", "bifurcation " + sweep + " --set R=0.1"},
      {"m <= 0", "bifurcation " + sweep + " --set m=0"},
      {"COUNT < 1", "bifurcation --sweep omega=0.3:0.6:0 " + small},
      {"grid too big", "bifurcation --sweep omega=0.3:0.6:100000000000 " + small},
      {"bad precision", "bifurcation " + sweep + " --precision half"},
      {"bad backend", "bifurcation " + sweep + " --backend quantum"},
      {"bad initial", "bifurcation " + sweep + " --initial 1,2,3"},
      {"bad steps", "bifurcation --sweep omega=0.3:0.6:4 --steps-per-rev 2"},
      {"bad plot", "bifurcation " + sweep + " --plot z"},
      {"unknown option", "bifurcation " + sweep + " --frobnicate"},
      {"not a number", "bifurcation " + sweep + " --transient ten"},
      {"unknown simd arch", "bifurcation " + sweep + " --simd-arch mmx"},
      {"simd arch on scalar", "bifurcation " + sweep + " --backend scalar --simd-arch sse4.2"},
      {"gpus on simd", "bifurcation " + sweep + " --backend simd --gpus 0"},
      // Refused before the first run at N, not after it.
      {"convergence run beyond 2^24 steps",
       "bifurcation --sweep omega=0.3:0.6:4 --transient 2 --sections 3 --steps-per-rev 16777216 "
       "--check-convergence"},
  };
  expect_refused(cases, "bad-");
  // 2^24 steps with 32 blades: a table past the CUDA kernels' 32-bit offsets.
  if (run("info").out.find("backends: cuda") != std::string::npos)
    expect_refused({{"table beyond the GPU's offsets",
                     "bifurcation --sweep omega=0.3:0.6:4 --transient 2 --sections 3"
                     " --backend cuda --precision float --set blades=32 "
                     "--steps-per-rev 16777216"}},
                   "bad-gputable-");
  // Naming GPUs on a machine without one is refused, not run quietly on the CPU.
  if (run("info").out.find("GPUs: none") != std::string::npos) {
    expect_refused({{"gpus without a GPU", "bifurcation " + sweep + " --gpus 0"}}, "bad-nogpu-");
    EXPECT_NE(
        run("bifurcation " + sweep + " --gpus 0 --out " + (work() / "nogpu").string()).err.find("--gpus"),
        std::string::npos);
  }
  const auto r = run("bifurcation " + sweep + " --out /proc/rotorsweep-no/such");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  const auto missing = run("bifurcation " + sweep);
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(lines(missing.err), 1) << missing.err;
}

TEST(cli, job_file_with_command_line_override) {
  const auto dir = work() / "job";
  const auto job = work() / "job.toml";
  std::ofstream(job) << "sweep = \"omega=0.3:0.6:5\"\nsteps_per_rev = 256\ntransient = 2\nsections = 9\n"
                        "[model]\ny0 = 0.0100002\ncontact = \"exp0\"\n";
  const auto r = run("bifurcation --config " + job.string() + " --sections 3 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "poincare.npy").find("'shape': (5, 3, 4)"), std::string::npos);
  const auto meta = slurp(dir / "meta.json");
  EXPECT_NE(meta.find("\"y0\": 0.0100002"), std::string::npos);
  EXPECT_NE(meta.find("\"contact\": \"exp0\""), std::string::npos);
  std::ofstream(job) << "sweeep = \"omega=0.3:0.6:5\"\n";
  const auto bad = run("bifurcation --config " + job.string() + " --out " + (work() / "job2").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("sweeep"), std::string::npos);
}

TEST(cli, bench_prints_the_table_and_writes_json) {
  const auto json = work() / "bench.json";
  const auto r = run("bench --lanes 32,64 --steps-per-rev 64 --precision float --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("lane-steps/s"), std::string::npos);
  EXPECT_NE(r.out.find("scalar"), std::string::npos);
  EXPECT_NE(r.out.find("1.00x"), std::string::npos);
  const auto j = slurp(json);
  EXPECT_NE(j.find("\"lane_steps_per_s\""), std::string::npos);
  EXPECT_NE(j.find("\"lanes\": 64"), std::string::npos);
  const auto bad = run("bench --backends quantum");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 1) << bad.err;
  // A backend asked for by name that this machine lacks: one line, exit 2, no empty table.
  const auto info = run("info");
  const bool gpu = info.out.find("backends: cuda") != std::string::npos;
  const auto cuda = run("bench --backends cuda --lanes 32 --steps-per-rev 64 --precision double");
  if (gpu) {
    EXPECT_EQ(cuda.code, 0) << cuda.err;
    EXPECT_NE(cuda.out.find("cuda"), std::string::npos) << cuda.out;
  } else {
    EXPECT_EQ(cuda.code, 2) << cuda.out;
    EXPECT_EQ(lines(cuda.err), 1) << cuda.err;
    EXPECT_NE(cuda.err.find("no usable CUDA GPU"), std::string::npos) << cuda.err;
    EXPECT_EQ(cuda.out.find("lane-steps/s"), std::string::npos) << cuda.out;
  }
}

TEST(cli, bench_modes_add_a_block_of_rows_each_and_an_unknown_mode_is_exit_2) {
  const auto r =
      run("bench --lanes 32 --steps-per-rev 64 --precision double --backends scalar --modes plain,twin");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(" plain "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" twin "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(" tangent "), std::string::npos) << r.out;
  const auto bad = run("bench --modes plain,lyapunov");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("lyapunov"), std::string::npos) << bad.err;
}

TEST(cli, forced_simd_arch_is_recorded_in_meta) {
  const auto dir = work() / "sse";
  const auto r = run("bifurcation --sweep omega=0.3:0.6:4 " + small +
                     " --backend simd --simd-arch sse4.2 --out " + dir.string());
  if (r.code == 2 && r.err.find("sse4.2") != std::string::npos)
    GTEST_SKIP() << "no SSE4.2 build here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "meta.json").find("\"instruction_set\": \"sse4.2\""), std::string::npos);
}

TEST(cli, convergence_check_reports_n_against_2n) {
  const auto dir = work() / "conv";
  const auto r =
      run("bifurcation --sweep omega=0.25:0.4:3 " + small + " --check-convergence --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("N vs 2N"), std::string::npos) << r.err;
  const auto meta = slurp(dir / "meta.json");
  EXPECT_NE(meta.find("\"compared_with_steps_per_rev\": 512"), std::string::npos);
  EXPECT_NE(meta.find("\"max_section_difference_scaled\""), std::string::npos);
}

TEST(cli, lyapunov_writes_mle_and_its_plot) {
  const auto dir = work() / "lyap";
  const auto r =
      run("lyapunov --sweep omega=0.3:0.8:4 --transient 5 --periods 20 --steps-per-rev 256 --out " +
          dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"mle.npy", "axis.npy", "max_force.npy", "flag.npy", "lyapunov.png", "meta.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "poincare.npy"));
  EXPECT_NE(slurp(dir / "mle.npy").find("'shape': (4,)"), std::string::npos);
  const auto meta = slurp(dir / "meta.json");
  EXPECT_NE(meta.find("\"method\": \"twin\""), std::string::npos);
  EXPECT_NE(meta.find("\"command\": \"lyapunov\""), std::string::npos);
  for (const char* bad : {"--method qr", "--periods 0", "--eps 0", "--eps 2"}) {
    const auto b =
        run("lyapunov --sweep omega=0.3:0.8:4 " + std::string(bad) + " --out " + (work() / "lbad").string());
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
    EXPECT_EQ(lines(b.err), 1) << bad << ": " << b.err;
  }
}

TEST(cli, lyapunov_tangent_method_writes_mle_without_spectrum) {
  const auto dir = work() / "lyap_tangent";
  const auto r =
      run("lyapunov --sweep omega=0.3:0.8:4 --transient 5 --periods 20 --steps-per-rev 256 "
          "--method tangent --precision float --out " +
          dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "mle.npy"));
  EXPECT_FALSE(fs::exists(dir / "spectrum.npy"));
  EXPECT_EQ(r.err.find("twin's eps"), std::string::npos) << r.err;  // the float-twin note is for twins
  const auto meta = slurp(dir / "meta.json");
  EXPECT_NE(meta.find("\"method\": \"tangent\""), std::string::npos);
  EXPECT_NE(meta.find("normalised every revolution"), std::string::npos);
}

TEST(cli, help_and_info) {
  const auto h = run("bifurcation --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--sweep"), std::string::npos);
  EXPECT_NE(h.out.find("--continuation"), std::string::npos);
  const auto top = run("--help");
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.out.find("bifurcation"), std::string::npos);
  const auto i = run("info");
  EXPECT_EQ(i.code, 0);
  EXPECT_NE(i.out.find("scalar"), std::string::npos);
  EXPECT_NE(i.out.find("instruction set"), std::string::npos);
  // A CUDA build says how its float kernels divide (ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT), how
  // its warps take the stages and how it launches a call, and names no build switch.
  const bool cuda = i.out.find("built without CUDA") == std::string::npos;
  EXPECT_EQ(i.out.find("GPU float kernels: ") != std::string::npos, cuda) << i.out;
  EXPECT_EQ(i.out.find("GPU warps: ") != std::string::npos, cuda) << i.out;
  EXPECT_EQ(i.out.find("GPU launches: ") != std::string::npos, cuda) << i.out;
  EXPECT_EQ(i.out.find("-D"), std::string::npos) << i.out;
  const auto none = run("");
  EXPECT_EQ(none.code, 2);
}

namespace {

const std::string map_job =
    "map --x omega=0.3:0.9:32 --y y0=0.0100000048:0.0100002:16 --steps-per-rev 256 --transient 20 "
    "--sections 150 --observables mle,period,amplitude,max_force --starts 2 --tile-rows 1 --batch-lanes 64 "
    "--threads 1";

}  // namespace

TEST(cli, map_writes_every_output) {
  const auto dir = work() / "map_ok";
  fs::remove_all(dir);
  const auto r =
      run("map --x omega=0.3:0.9:6 --y k1_over_k=100:200:4 --steps-per-rev 256 --transient 5 --sections 20 "
          "--observables mle,period,amplitude,max_force,contact_fraction,flag --starts 2 --log --out " +
          dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"x.npy", "y.npy", "mle.npy", "period.npy", "amplitude.npy", "max_force.npy", "contact_fraction.npy",
        "flag.npy", "attractors.npy", "starts.npy", "mle.png", "period.png", "amplitude.png", "max_force.png",
        "contact_fraction.png", "flag.png", "attractors.png", "meta.json", "job.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "tiles")) << "tiles are removed once the map is assembled";
  EXPECT_NE(slurp(dir / "mle.npy").find("'shape': (4, 6, 2)"), std::string::npos);
  EXPECT_NE(slurp(dir / "period.npy").find("'descr': '<i4'"), std::string::npos);
  EXPECT_NE(slurp(dir / "attractors.npy").find("'shape': (4, 6)"), std::string::npos);
  EXPECT_NE(slurp(dir / "starts.npy").find("'shape': (4, 6, 2, 4)"), std::string::npos);
  EXPECT_NE(slurp(dir / "x.npy").find("'shape': (6,)"), std::string::npos);
  const auto meta = slurp(dir / "meta.json");
  for (const char* key : {"\"command\": \"map\"", "\"k1_over_k\"", "\"lane_steps_per_second\"", "\"tiles\"",
                          "\"window_sections\": 20", "\"colour_scale\": \"log (magnitudes)\""})
    EXPECT_NE(meta.find(key), std::string::npos) << key;
  EXPECT_NE(slurp(dir / "job.json").find("\"complete\": true"), std::string::npos);
  EXPECT_NE(r.err.find("calibration:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("map done"), std::string::npos) << r.err;
  // Resuming a finished map does nothing and says so; tiles that a kill between marking the
  // job complete and removing them left behind are removed then.
  fs::create_directories(dir / "tiles");
  std::ofstream(dir / "tiles" / "tile_000000.bin") << "left behind";
  const auto again =
      run("map --x omega=0.3:0.9:6 --y k1_over_k=100:200:4 --steps-per-rev 256 --transient 5 "
          "--sections 20 --observables mle,period,amplitude,max_force,contact_fraction,flag --starts 2 "
          "--log --resume --out " +
          dir.string());
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("nothing to do"), std::string::npos) << again.err;
  EXPECT_FALSE(fs::exists(dir / "tiles"));
}

TEST(cli, map_bad_input_gets_one_line_and_exit_2) {
  const std::string grid =
      "--x omega=0.3:0.9:4 --y y0=0.01:0.0100002:3 --steps-per-rev 64 --transient 1 --sections 4";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"same parameter twice", "map --x omega=0.3:0.9:4 --y omega=0.1:0.2:3"},
      {"unknown observable", "map " + grid + " --observables mle,chaos"},
      {"continuation along y", "map " + grid + " --continuation y"},
      {"bad axis", "map --x omega=0.3:0.9 --y y0=0.01:0.0100002:3"},
      {"invalid pixels", "map --x omega=0.3:0.9:4 --y R=0.05:0.2:3"},
      {"no starts", "map " + grid + " --starts 0"},
      {"bad batch", "map " + grid + " --batch-lanes -1"},
      {"bad method", "map " + grid + " --method qr"},
      {"bad eps", "map " + grid + " --eps 0"},
      {"bad period window", "map " + grid + " --period-window -3"},
      {"missing --y", "map --x omega=0.3:0.9:4"},
  };
  expect_refused(cases, "map-bad-");
}

// The contract: a run killed with SIGKILL at any moment and resumed gives the same
// bytes as an uninterrupted run. Kills land at spread moments (during calibration, inside
// batches, between tile writes) of successive resumed runs until one completes.
TEST(cli, map_killed_at_any_moment_and_resumed_gives_the_same_bytes) {
  const auto ref = work() / "map_ref", dir = work() / "map_killed";
  fs::remove_all(ref);
  fs::remove_all(dir);
  const auto t0 = std::chrono::steady_clock::now();
  const auto whole = run(map_job + " --out " + ref.string());
  ASSERT_EQ(whole.code, 0) << whole.err;
  const double T = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double fractions[] = {0.08, 0.3, 0.23, 0.41, 0.17, 0.35, 0.29};
  const auto job = map_job + " --resume --out " + dir.string();
  int kills = 0, partial = 0;
  // A loaded machine can make the reference run slow and the later ones fast, so that the
  // kills come too late; then the whole sequence starts again on a shorter clock. The first
  // kill of each sequence waits for the first saved tile instead of a clock, so that one kill
  // lands between tiles however the machine's load goes.
  for (int attempt = 0; attempt < 4 && (kills < 2 || partial < 1); ++attempt) {
    const double clock = T * std::pow(0.5, attempt);
    fs::remove_all(dir);
    kills = partial = 0;
    bool done = false;
    for (int i = -1; i < int(std::size(fractions)); ++i) {
      const auto [code, sent] = i < 0 ? run_and_signal_when(
                                            job, [&](double) { return saved_tiles(dir) > 0; }, SIGKILL)
                                      : run_and_signal(job, fractions[i] * clock, SIGKILL);
      if (!sent || code == 0) {
        done = code == 0;
        if (done) break;
        continue;
      }
      EXPECT_EQ(code, 128 + SIGKILL);
      ++kills;
      const int tiles = saved_tiles(dir);
      partial += tiles > 0 && tiles < 16;
      // Nothing that looks finished: no output file, only job.json and tiles (and no
      // folder at all when the kill came before the job had checked its input).
      if (fs::exists(dir))
        for (const auto& e : fs::directory_iterator(dir)) {
          const auto name = e.path().filename().string();
          EXPECT_TRUE(name == "job.json" || name == "tiles" || e.path().extension() == ".part" ||
                      fs::exists(ref / name))
              << name;
        }
    }
    if (!done) {
      const auto last = run(job);
      ASSERT_EQ(last.code, 0) << last.err;
    }
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".part") << e.path();
    expect_same_outputs(ref, dir);
  }
  EXPECT_GE(kills, 2);
  EXPECT_GE(partial, 1) << "no kill landed between tiles; the map ran " << T << " s";
}

TEST(cli, map_ctrl_c_saves_finished_tiles_and_resumes) {
  const auto ref = work() / "map_ref_int", dir = work() / "map_int";
  fs::remove_all(ref);
  fs::remove_all(dir);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run(map_job + " --out " + ref.string()).code, 0);
  const double T = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string err;
  const auto [code, sent] = run_and_signal(map_job + " --out " + dir.string(), 0.5 * T, SIGINT, &err);
  if (sent && code != 0) {
    EXPECT_EQ(code, 130) << err;
    EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
    EXPECT_NE(err.find("--resume"), std::string::npos) << err;
    EXPECT_GT(saved_tiles(dir), 0);
    // Without --resume the folder is protected.
    const auto refused = run(map_job + " --out " + dir.string());
    EXPECT_EQ(refused.code, 2) << refused.err;
    EXPECT_EQ(lines(refused.err), 1) << refused.err;
    const auto resumed = run(map_job + " --resume --out " + dir.string());
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("resuming:"), std::string::npos) << resumed.err;
  } else {
    ASSERT_EQ(code, 0) << err;  // finished before the signal: nothing to interrupt
  }
  expect_same_outputs(ref, dir);
}
