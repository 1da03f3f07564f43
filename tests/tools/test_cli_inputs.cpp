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

// The job file of docs/cli.md, as printed there, with its booleans; the command line still
// overrides it (a smaller sweep here).
TEST(cli_inputs, the_documented_job_file_runs_and_booleans_work) {
  const auto doc = slurp(fs::path(ROTORSWEEP_DOCS_DIR) / "cli.md");
  const auto a = doc.find("```toml\n"), b = doc.find("```", a + 8);
  ASSERT_NE(a, std::string::npos);
  const auto job = work() / "documented.toml";
  std::ofstream(job) << doc.substr(a + 8, b - a - 8);
  const auto dir = work() / "documented";
  fs::remove_all(dir);
  const std::string shrink = " --sweep omega=0.6:0.8:3 --steps-per-rev 256 --transient 2 --sections 3";
  auto r = run("bifurcation --config " + job.string() + shrink + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "meta.json").find("\"mode\": \"continuation\""), std::string::npos);
  EXPECT_NE(slurp(dir / "meta.json").find("\"y0\": 0.01000002"), std::string::npos);

  std::ofstream(job) << "continuation = false\n";
  fs::remove_all(dir);
  r = run("bifurcation --config " + job.string() + shrink + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "meta.json").find("\"mode\": \"independent\""), std::string::npos);

  std::ofstream(job) << "continuation = true\n";
  fs::remove_all(dir);
  r = run("bifurcation --config " + job.string() + shrink + " --continuation=false --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "meta.json").find("\"mode\": \"independent\""), std::string::npos);

  std::ofstream(job) << "continuation = 3\n";
  expect_refused({{"a number for a flag", "bifurcation --config " + job.string() + shrink}}, "job-bool-");
  std::ofstream(job) << "[map]\nresume = \"yes\"\n";
  expect_refused({{"a string for a flag",
                   "map --config " + job.string() + " --x omega=0.3:0.9:4 --y y0=0.01:0.0100002:3"}},
                 "job-bool-map-");
}

// Everything but the integration is linear in the map's size: 131072 rows of almost no work
// set up, run and write in seconds (rows once cost time in their square: minutes here).
TEST(cli_inputs, a_map_of_many_rows_sets_up_in_linear_time) {
  const auto dir = work() / "many-rows";
  fs::remove_all(dir);
  const auto [code, killed] = run_within(
      "map --x omega=0.3:0.9:2 --y y0=0.0100000048:0.0100002:131072 --steps-per-rev 4 --transient 0 "
      "--sections 1 --observables amplitude --out " +
          dir.string(),
      90);
  EXPECT_FALSE(killed) << "131072 rows took more than 90 s";
  EXPECT_EQ(code, 0);
}

// Into a log (stderr not a terminal) a sweep says what it runs, then a progress line every
// --log-every seconds (10 by default), then its summary.
TEST(cli_inputs, sweeps_report_progress_into_a_log) {
  const auto dir = work() / "logged";
  fs::remove_all(dir);
  const auto r =
      run("bifurcation --sweep omega=0.3:0.6:64 --transient 400 --sections 300 --steps-per-rev 512 "
          "--log-every 0.001 --out " +
          dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("bifurcation omega: 64 samples x 1 start, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("% "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << "no carriage returns in a log";
  EXPECT_GE(lines(r.err), 3) << r.err;
  expect_refused({{"no interval", "bifurcation --sweep omega=0.3:0.6:4 --log-every 0"}}, "log-every-");
}

// Inputs once taken silently, or refused in a library's words: one line naming the option,
// exit 2, nothing written.
TEST(cli_inputs, contradictions_and_typos_get_a_clear_line) {
  const std::string s = "--sweep omega=0.3:0.6:4 --transient 1 --sections 2 --steps-per-rev 64";
  const std::string grid = "--x omega=0.3:0.9:4 --y c=1:2:3 --steps-per-rev 64 --transient 1 --sections 2";
  expect_refused({{"set on the swept parameter", "bifurcation " + s + " --set omega=0.5"},
                  {"pinned xi against a sweep of c", "map " + grid + " --set xi=0.1"},
                  {"a repeated --sweep", "bifurcation " + s + " --sweep omega=0.1:0.2:3"},
                  {"a repeated --x", "map " + grid + " --x k=1:2:3"},
                  {"a mistyped subcommand", "bifurcaton " + s},
                  {"a mistyped option", "bifurcation " + s + " --steps-per-revs 128"},
                  {"threads past any machine", "bifurcation " + s + " --threads 100000"},
                  {"a job file that is not there", "bifurcation " + s + " --config /no/such/job.toml"},
                  {"a float twin", "lyapunov " + s + " --precision float"},
                  {"a float twin on a map", "map " + grid + " --precision float"},
                  {"an unknown contact-steps", "bifurcation " + s + " --contact-steps exact"}},
                 "contradiction-");
  const auto r = run("bifurcaton " + s + " --out " + (work() / "typo").string());
  EXPECT_NE(r.err.find("did you mean 'bifurcation'"), std::string::npos) << r.err;
  const auto o = run("bifurcation " + s + " --steps-per-revs 128 --out " + (work() / "typo").string());
  EXPECT_NE(o.err.find("did you mean --steps-per-rev"), std::string::npos) << o.err;
  const auto empty = run("bifurcation " + s + " --out ''");
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("--out: an empty path"), std::string::npos) << empty.err;
  const auto b = run("bench --lanes -5");
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("--lanes must be in 1..2^40, got -5"), std::string::npos) << b.err;
  // A job file's value is still overridden by the command line's, once.
  const auto job = work() / "override.toml";
  std::ofstream(job) << "sweep = \"omega=0.3:0.6:9\"\n";
  const auto dir = work() / "override";
  fs::remove_all(dir);
  EXPECT_EQ(run("bifurcation --config " + job.string() + " " + s + " --out " + dir.string()).code, 0);
  // lyapunov takes --sections for --periods, as map does.
  const auto ly = work() / "ly-sections";
  fs::remove_all(ly);
  EXPECT_EQ(run("lyapunov " + s + " --out " + ly.string()).code, 0);
}

// Every parameter of the table, with its unit and the preset's value; every subcommand's
// help with examples of its own.
TEST(cli_inputs, params_lists_the_model_and_each_help_has_its_own_examples) {
  const auto p = run("params");
  ASSERT_EQ(p.code, 0) << p.err;
  for (const char* row :
       {"omega      -", "y0         m      0.0100001", "c          N s/m  2", "k1_over_k  -      150",
        "delta      m      0.00999999", "contact    -      linear", "blades     -      3"})
    EXPECT_NE(p.out.find(row), std::string::npos) << row << "\n" << p.out;
  EXPECT_NE(run("params --preset paper-exp").out.find("contact    -      exp"), std::string::npos);
  EXPECT_EQ(run("params --preset nope").code, 2);
  for (const std::string sub : {"bifurcation", "lyapunov", "map", "bench", "info", "params"}) {
    const auto h = run(sub + " --help");
    EXPECT_EQ(h.code, 0) << sub;
    const auto ex = h.out.find("Example");
    ASSERT_NE(ex, std::string::npos) << sub << "\n" << h.out;
    EXPECT_NE(h.out.find("rotorsweep " + sub, ex), std::string::npos) << sub << "\n" << h.out;
  }
}

// Another model: its name in a job file's [model] table, its parameters as --set and axes,
// and the mistakes a user makes with it told in one line, exit 2, before any work.
TEST(cli_inputs, other_models_run_and_their_mistakes_are_one_line) {
  const auto job = work() / "lorenz.toml";
  std::ofstream(job) << "[model]\nname = \"lorenz\"\nsigma = 10\n[lyapunov]\nmethod = \"variational\"\n";
  const auto dir = work() / "lorenz";
  fs::remove_all(dir);
  auto r = run("lyapunov --config " + job.string() +
               " --sweep rho=20:30:3 --steps-per-rev 100 --transient 10 --periods 50 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "meta.json").find("\"name\": \"lorenz\""), std::string::npos);
  EXPECT_NE(slurp(dir / "meta.json").find("\"rho\": 20"), std::string::npos);
  // A continuation, and a map with starts and their attractors, of plain models.
  for (const std::string plain_job :
       {"bifurcation --model duffing --sweep gamma=0.2:0.6:20 --continuation --starts 2 --steps-per-rev 64 "
        "--transient 20 --sections 8 --plot v",
        "map --model lorenz --x rho=10:30:6 --y sigma=8:12:4 --starts 2 --observables mle,period "
        "--steps-per-rev 50 "
        "--transient 5 --sections 20"}) {
    const auto d = work() / "plain-job";
    fs::remove_all(d);
    const auto j = run(plain_job + " --out " + d.string());
    EXPECT_EQ(j.code, 0) << plain_job << ": " << j.err;
    EXPECT_TRUE(fs::exists(d / "meta.json")) << plain_job;
  }
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"bifurcation --model pendulum --sweep omega=0.3:0.9:3", "unknown model 'pendulum'"},
      {"bifurcation --model lorenz --sweep omega=0.3:0.9:3", "unknown parameter 'omega'"},
      {"bifurcation --model lorenz --preset paper-exp --sweep rho=1:2:3", "--preset sets the rotor's"},
      {"bifurcation --model duffing --sweep gamma=0.1:0.5:3 --initial 1,2,3", "expected 2 comma-separated"},
      {"bifurcation --model duffing --sweep gamma=0.1:0.5:3 --contact-steps split", "--contact-steps is the"},
      {"bifurcation --model duffing --sweep gamma=0.1:0.5:3 --plot z", "unknown --plot coordinate 'z'"},
      {"map --model lorenz --x rho=20:30:3 --y sigma=9:11:3 --observables max_force",
       "needs a contact force"},
      {"map --model duffing --x state.x=-1:1:4 --y state.v=-1:1:4 --starts 3", "a basin map"},
  };
  for (const auto& [args, message] : bad) {
    const auto out = work() / "bad-model";
    fs::remove_all(out);
    const auto b = run(args + " --out " + out.string());
    EXPECT_EQ(b.code, 2) << args;
    EXPECT_NE(b.err.find(message), std::string::npos) << args << ": " << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << args << ": " << b.err;
    EXPECT_FALSE(fs::exists(out / "meta.json")) << args;
  }
}
