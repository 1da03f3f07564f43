// The rotorsweep binary end to end: outputs, errors (one line, exit 2, nothing written),
// job files.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

struct result {
  int code;
  std::string out, err;
};

fs::path work() {
  fs::path d = fs::path(ROTORSWEEP_TEST_DIR) / std::to_string(::getpid());
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

result run(const std::string& args) {
  const auto err = work() / "stderr.txt";
  const std::string cmd = std::string(ROTORSWEEP_BIN) + " " + args + " 2>" + err.string();
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, slurp(err)};
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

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
  for (const char* key : {"\"steps_per_rev\": 256", "\"omega\"", "\"y0\"", "\"backend\"", "\"lane_steps_per_second\"",
                          "\"precision\": \"double\"", "\"mode\": \"independent\""})
    EXPECT_NE(meta.find(key), std::string::npos) << key;
  EXPECT_EQ(lines(r.err), 1) << r.err;  // the summary line when stderr is not a terminal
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
  };
  for (const auto& [what, args] : cases) {
    const auto dir = work() / ("bad-" + std::to_string(&what - &cases[0].first));
    const auto r = run(args + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << what << ": " << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << what;
    EXPECT_FALSE(fs::exists(dir)) << what << ": created the output folder before failing";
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
}

TEST(cli, forced_simd_arch_is_recorded_in_meta) {
  const auto dir = work() / "sse";
  const auto r = run("bifurcation --sweep omega=0.3:0.6:4 " + small + " --backend simd --simd-arch sse4.2 --out " +
                     dir.string());
  if (r.code == 2 && r.err.find("sse4.2") != std::string::npos) GTEST_SKIP() << "no SSE4.2 build here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "meta.json").find("\"instruction_set\": \"sse4.2\""), std::string::npos);
}

TEST(cli, convergence_check_reports_n_against_2n) {
  const auto dir = work() / "conv";
  const auto r = run("bifurcation --sweep omega=0.25:0.4:3 " + small + " --check-convergence --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("N vs 2N"), std::string::npos) << r.err;
  const auto meta = slurp(dir / "meta.json");
  EXPECT_NE(meta.find("\"compared_with_steps_per_rev\": 512"), std::string::npos);
  EXPECT_NE(meta.find("\"max_section_difference_scaled\""), std::string::npos);
}

TEST(cli, lyapunov_writes_mle_and_its_plot) {
  const auto dir = work() / "lyap";
  const auto r = run("lyapunov --sweep omega=0.3:0.8:4 --transient 5 --periods 20 --steps-per-rev 256 --out " +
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
    const auto b = run("lyapunov --sweep omega=0.3:0.8:4 " + std::string(bad) + " --out " + (work() / "lbad").string());
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
    EXPECT_EQ(lines(b.err), 1) << bad << ": " << b.err;
  }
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
  const auto none = run("");
  EXPECT_EQ(none.code, 2);
}
