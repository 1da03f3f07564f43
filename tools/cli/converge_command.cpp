// `rotorsweep converge JOB [the job's options]`: the job at N, 2N and 4N steps per revolution,
// each run a folder of its own under --out (resumable as the job is), then per sample or pixel
// the observed order and the estimated error of the 4N run (rotorsweep/convergence.hpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include "rotorsweep/convergence.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* converge_help =
    "Run a job at N, 2N and 4N steps per revolution and report, per sample or pixel, the observed\n"
    "order and the estimated error of the finest run (docs/accuracy.md).\n"
    "Usage: rotorsweep converge bifurcation|lyapunov|map [the job's options] --out DIR\n\n"
    "N is the job's --steps-per-rev. DIR/N<steps>/ holds each run's outputs (the finest is the answer),\n"
    "DIR/order.npy, error.npy and kind.npy (0 regular, 1 irregular: aperiodic or chaotic, 2 flagged)\n"
    "the report, shaped like the job's samples, and DIR/converge.json its summary. A stopped run\n"
    "continues when the same command is given again.\n"
    "Quantities: bifurcation: the Poincare sections, relative to each orbit's size (positions and\n"
    "velocities apart); lyapunov and maps with mle: lambda_max in 1/s; maps without mle: amplitude,\n"
    "relative. Irregular samples (period 0, or lambda_max > -0.01 /s) are reported apart: their\n"
    "sections do not converge pointwise and their lambda_max converges only as a finite-time average.\n\n"
    "Examples:\n"
    "  rotorsweep converge bifurcation --sweep omega=0.1:1.0:200 --steps-per-rev 1024 --out conv\n"
    "  rotorsweep converge lyapunov --sweep omega=0.6:0.8:50 --method tangent --periods 500 --out convly\n"
    "  rotorsweep converge map --x omega=0.3:0.9:64 --y y0=0.0100000048:0.0100002:64 --steps-per-rev 512 "
    "--out convmap\n";

// The value of the last `--name V` or `--name=V` in words, or "" where absent.
std::string last_value(const std::vector<std::string>& words, const std::string& name) {
  std::string v;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] == name && i + 1 < words.size()) v = words[i + 1];
    if (words[i].rfind(name + "=", 0) == 0) v = words[i].substr(name.size() + 1);
  }
  return v;
}

// words without `--name V` / `--name=V`.
std::vector<std::string> without(const std::vector<std::string>& words, const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] == name) {
      ++i;
      continue;
    }
    if (words[i].rfind(name + "=", 0) == 0) continue;
    out.push_back(words[i]);
  }
  return out;
}

bool has_word(const std::vector<std::string>& words, const std::string& w) {
  for (const auto& x : words)
    if (x == w) return true;
  return false;
}

npy_array read_of(const fs::path& dir, const std::string& name) { return read_npy(dir / (name + ".npy")); }

// The quantity of the job's three folders, with the samples' kinds.
struct quantity_runs {
  std::string name;
  convergence_runs runs;
  std::vector<std::int64_t> shape;
};

quantity_runs gather(const std::string& job, const std::string& observables,
                     const std::vector<fs::path>& dirs) {
  quantity_runs q;
  const bool map = job == "map";
  const bool sections = job == "bifurcation";
  const bool mle = job == "lyapunov" || (map && observables.find("mle") != std::string::npos);
  const std::string file = sections ? "poincare" : mle ? "mle" : "amplitude";
  q.name = sections ? "poincare sections (relative to the orbit's size)"
           : mle    ? "lambda_max [1/s]"
                    : "amplitude (relative)";
  std::vector<npy_array> a;
  for (const auto& d : dirs) a.push_back(read_of(d, file));
  q.shape = a[2].shape;
  if (sections) q.shape.resize(q.shape.size() - 2);
  std::size_t samples = 1;
  for (auto s : q.shape) samples *= std::size_t(s);
  q.runs.coarse = a[0].data, q.runs.mid = a[1].data, q.runs.fine = a[2].data;
  q.runs.per_sample = samples ? a[2].data.size() / samples : 1;
  q.runs.relative = !mle;
  // The rotor's positions and velocities are two groups; another model's components one each.
  if (sections) {
    const auto dim = a[2].shape.back();
    if (dim == 4)
      q.runs.group_of = {0, 0, 1, 1};
    else
      for (int c = 0; c < dim; ++c) q.runs.group_of.push_back(c);
  }
  q.runs.kinds.assign(samples, sample_kind::regular);
  const bool periods = fs::exists(dirs[2] / "period.npy");
  const npy_array period = periods ? read_of(dirs[2], "period") : npy_array{};
  for (std::size_t i = 0; i < samples; ++i) {
    bool irregular = periods && i < period.data.size() && period.data[i] == 0;
    if (mle) irregular = irregular || !(a[2].data[i] < -0.01);
    if (irregular) q.runs.kinds[i] = sample_kind::irregular;
  }
  for (const auto& d : dirs) {
    if (!fs::exists(d / "flag.npy")) continue;  // a map without the flag observable: NaN tells
    const auto flag = read_of(d, "flag");
    for (std::size_t i = 0; i < samples && i < flag.data.size(); ++i)
      if (flag.data[i] != 0) q.runs.kinds[i] = sample_kind::flagged;
  }
  return q;
}

void print_summary(const std::string& job, const std::string& quantity, const std::vector<int>& steps,
                   const convergence_report& r) {
  std::printf("converge %s at N = %d, %d, %d: %s\n", job.c_str(), steps[0], steps[1], steps[2],
              quantity.c_str());
  std::printf(
      "  regular    %8zu  observed order median %.2f; error of the N = %d run: median %.2g, largest %.2g",
      r.regular, r.median_order, steps[2], r.median_error, r.max_error);
  if (r.pre_asymptotic)
    std::printf(" (%zu with order < 1: error there is the 2N-4N difference)", r.pre_asymptotic);
  std::printf(
      "\n  irregular  %8zu  (aperiodic or chaotic; reported apart) 2N-4N difference: median %.2g, largest "
      "%.2g\n",
      r.irregular, r.irregular_median_error, r.irregular_max_error);
  std::printf("  flagged    %8zu\n", r.flagged);
  std::fflush(stdout);
}

}  // namespace

int run_converge(const std::vector<std::string>& words, command_line_runner run,
                 command_line_expander expand) {
  if (words.size() < 2 || words[1] == "-h" || words[1] == "--help") {
    std::fputs(converge_help, stdout);
    return 0;
  }
  const std::string job = words[1];
  if (job != "bifurcation" && job != "lyapunov" && job != "map")
    throw input_error("converge runs a bifurcation, lyapunov or map job, not '" + job + "'");
  const std::vector<std::string> job_words(words.begin() + 1, words.end());
  if (has_word(job_words, "--help") || has_word(job_words, "-h")) {
    std::fputs(converge_help, stdout);
    return 0;
  }
  const auto expanded = expand(job_words);
  const std::string out = last_value(expanded, "--out");
  if (out.empty()) throw input_error("converge: --out DIR is required");
  const std::string n_text = last_value(expanded, "--steps-per-rev");
  long n = 4096;
  if (!n_text.empty()) {
    try {
      n = std::stol(n_text);
    } catch (const std::exception&) {
      throw input_error("--steps-per-rev: '" + n_text + "' is no whole number");
    }
  }
  if (n < 4 || 4 * n > (1L << 24))
    throw input_error("converge runs at 4 x --steps-per-rev, which must be in 4..2^24: --steps-per-rev " +
                      std::to_string(n) + " gives " + std::to_string(4 * n));
  const std::string observables = last_value(expanded, "--observables");
  if (job == "map" && !observables.empty() && observables.find("mle") == std::string::npos &&
      observables.find("amplitude") == std::string::npos)
    throw input_error(
        "converge map: --observables must include mle or amplitude, the quantities it compares");
  // The job's identity: its words without the ones converge sets itself.
  std::vector<std::string> base = without(without(job_words, "--out"), "--steps-per-rev");
  std::string identity = "[";
  for (std::size_t i = 0; i < base.size(); ++i) {
    std::string w;
    for (char c : base[i]) w += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    identity += (i ? ",\"" : "\"") + w + "\"";
  }
  identity += "]";
  check_convergence_folder(out, identity);
  const std::vector<int> steps{int(n), int(2 * n), int(4 * n)};
  begin_convergence_folder(out, identity, steps);
  std::vector<fs::path> dirs;
  for (int k = 0; k < 3; ++k) {
    dirs.push_back(fs::path(out) / ("N" + std::to_string(steps[k])));
    auto sub = base;
    sub.insert(sub.end(), {"--steps-per-rev", std::to_string(steps[k]), "--out", dirs.back().string()});
    // Continued where a run stopped; --overwrite instead recomputes every run.
    if (!has_word(sub, "--resume") && !has_word(sub, "--overwrite")) sub.push_back("--resume");
    note("converge: run %d of 3, N = %d -> %s\n", k + 1, steps[k], dirs.back().c_str());
    const int rc = run(sub);
    if (rc != 0) {
      if (rc == 130) note("converge: stopped; give the same command again to continue\n");
      return rc;
    }
  }
  const auto q = gather(job, observables.empty() && job == "map" ? "mle" : observables, dirs);
  const auto report = assess_convergence(q.runs);
  write_convergence_outputs(out, identity, steps, q.name, q.shape, report);
  print_summary(job, q.name, steps, report);
  return 0;
}

}  // namespace rotorsweep::cli
