#include "cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <sstream>

#include "cluster.hpp"
#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep::cli {

std::string invocation::text() const {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i) s += ' ';
    s += argv[i];
  }
  return s;
}

std::string human(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string clock_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

double progress_pace::log_interval_s = 10;

progress_pace::progress_pace() : tty(::isatty(STDERR_FILENO) != 0), last(std::chrono::steady_clock::now()) {}

bool progress_pace::due(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const auto wait = tty ? std::chrono::steady_clock::duration(std::chrono::milliseconds(200))
                        : std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(log_interval_s));
  if (!(force && tty) && now - last < wait) return false;
  last = now;
  return true;
}

progress_line::progress_line() : t0_(std::chrono::steady_clock::now()) {}

front_end& hooks() {
  static front_end h;
  return h;
}

void note(const char* format, ...) {
  if (hooks().quiet && !hooks().note) return;
  va_list args;
  va_start(args, format);
  char small[512];
  const int n = std::vsnprintf(small, sizeof small, format, args);
  va_end(args);
  std::string line = small;
  if (n >= static_cast<int>(sizeof small)) {
    line.resize(static_cast<std::size_t>(n) + 1);
    va_start(args, format);
    std::vsnprintf(line.data(), line.size(), format, args);
    va_end(args);
    line.resize(static_cast<std::size_t>(n));
  }
  if (!line.empty() && line.back() == '\n') line.pop_back();
  if (hooks().note)
    hooks().note(line);
  else
    std::fprintf(stderr, "%s: %s\n", prog, line.c_str());
}

void progress_line::operator()(double done, double total) {
  if (hooks().progress) hooks().progress(done, total);
  if (hooks().quiet) return;
  // The summary line follows the last call; a log needs no 100 % line before it.
  if (done >= total ? !pace_.tty : !pace_.due()) return;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double rate = el > 0 ? done / el : 0;
  const double eta = rate > 0 ? (total - done) / rate : NAN;
  std::fprintf(stderr, "%s%s: %5.1f%%  %s/%s lane-steps  %s lane-steps/s  ETA %s%s", pace_.tty ? "\r" : "",
               prog, total > 0 ? 100.0 * done / total : 100.0, human(done).c_str(), human(total).c_str(),
               human(rate).c_str(), clock_text(eta).c_str(), pace_.tty && done < total ? "   " : "\n");
  std::fflush(stderr);
}

void add_common(CLI::App* sc, common_opts& c, bool needs_out) {
  sc->add_option("--backend", c.backend, "auto | scalar | simd | cuda (auto: the fastest present)")
      ->capture_default_str();
  sc->add_option("--precision", c.precision, "double | float")->capture_default_str();
  sc->add_option("--threads", c.threads, "CPU threads (0 = all cores)")->capture_default_str();
  sc->add_option("--simd-arch", c.simd_arch,
                 "force the SIMD instruction set: sse4.2 | avx2 | avx512f | neon64");
  sc->add_option("--gpus", c.gpus,
                 "CUDA devices to use, e.g. 0,1 (default: all); lanes are split across them")
      ->delimiter(',')
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  sc->add_option("--model", c.model,
                 "the system: " + model_names() +
                     " (`rotorsweep params --model NAME` lists its parameters; docs/models.md)")
      ->capture_default_str();
  sc->add_option("--preset", c.preset, "parameter preset of the rotor: paper (linear law) | paper-exp")
      ->capture_default_str();
  sc->add_option("--set", c.sets, "model parameter NAME=VALUE (repeatable), e.g. --set y0=0.01000002")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sc->add_option("--config", c.config, "TOML job file; command-line options override it");
  sc->add_option("--log-every", progress_pace::log_interval_s,
                 "seconds between progress lines when stderr is not a terminal (a log, a batch job)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  if (needs_out) {
    sc->add_option(
          "--out", c.out,
          "output directory: new, empty, or rotorsweep's own outputs of this job (created if needed)")
        ->required()
        ->check(CLI::Validator(
            [](std::string& v) { return v.empty() ? std::string("an empty path") : std::string(); }, "DIR"));
    sc->add_flag("--overwrite", c.overwrite,
                 "replace rotorsweep's own outputs in --out (of any job); files it did not write stay");
  }
}

void add_run_options(CLI::App* sc, integrator_settings& integ, start_settings& start, run_opts& r,
                     const std::string& what) {
  sc->add_option("--transient", integ.transient, "revolutions before recording")->capture_default_str();
  sc->add_option("--steps-per-rev", integ.steps_per_rev, "RK4 steps per revolution (N)")
      ->capture_default_str();
  sc->add_option("--contact-steps", r.contact_steps,
                 "fixed: one RK4 step, first or second order where a blade meets the ring; split: "
                 "a step that crosses the ring's edge or turns a friction is split there, fourth "
                 "order, a map's time 1.7x on the CPU, 4.5x on a GPU (docs/accuracy.md)")
      ->capture_default_str();
  sc->add_option("--initial", r.initial,
                 "initial state, one number per component: x,y,vx,vy [m, m, m/s, m/s] of the rotor "
                 "(default 0,0,0,0); another model's own (default: its table's, `rotorsweep params`)");
  sc->add_option("--starts", start.starts,
                 "initial states per " + what +
                     ": the first is --initial, the rest are drawn from --start-box" +
                     (what == "pixel" ? "; attractors.npy counts distinct ones" : ""))
      ->capture_default_str();
  sc->add_option("--start-box", r.box,
                 "half widths of the start box, one per component (rotor default delta,delta,delta*w_n,"
                 "delta*w_n; another model's: 1 each)");
  sc->add_option("--seed", r.seed, "seed of the start draws")->capture_default_str();
}

namespace {
// `dim` comma-separated numbers, the rest of the four zero.
std::array<double, 4> parse_state(const std::string& text, const char* what, const model_info& m) {
  std::array<double, 4> v{};
  std::stringstream ss(text);
  std::string item;
  int n = 0;
  auto wrong = [&] {
    std::string names;
    for (const auto& c : m.state) names += (names.empty() ? "" : ",") + std::string(c.name);
    return input_error(std::string(what) + ": expected " + std::to_string(m.dim) +
                       " comma-separated numbers (" + names + ") for model " + m.name + ", got '" + text +
                       "'");
  };
  while (std::getline(ss, item, ',')) {
    if (n == m.dim) throw wrong();
    v[n++] = parse_double(item, what);
  }
  if (n != m.dim) throw wrong();
  return v;
}
}  // namespace

void apply_run_options(const run_opts& r, start_settings& st, integrator_settings& integ,
                       const param_set& params) {
  const auto& m = model_of(params.base);
  integ.contact_steps = parse_contact_steps(r.contact_steps);
  if (m.plain() && integ.contact_steps != kernels::contact_steps::fixed)
    throw input_error("--contact-steps is the bladed rotor's; model " + m.name + " takes plain RK4 steps");
  st.initial = m.initial;
  if (!r.initial.empty()) st.initial = parse_state(r.initial, "--initial", m);
  if (!r.box.empty()) st.box = parse_state(r.box, "--start-box", m);
  if (r.seed < 0) throw input_error("--seed must be >= 0");
  st.seed = static_cast<std::uint64_t>(r.seed);
}

param_set model_defaults(const std::string& model, const std::string& preset_name) {
  const auto& m = model_named(model);
  if (m.plain() && preset_name != "paper")
    throw input_error("--preset sets the rotor's parameters; model " + m.name +
                      " starts from its own defaults (`rotorsweep params --model " + m.name + "`)");
  return m.plain() ? model_preset(model) : preset(preset_name);
}

param_set model_from(const common_opts& c) {
  param_set ps = model_defaults(c.model, c.preset);
  for (const auto& s : c.sets) apply_assignment(ps, s);
  return ps;
}

void check_sets_not_swept(const common_opts& c, const std::vector<std::string>& swept) {
  auto clash = [](const std::string& set, const std::string& axis) {
    return set == axis || (set == "xi" && axis == "c") || (set == "k1_over_k" && axis == "k1");
  };
  for (const auto& s : c.sets) {
    const std::string name = s.substr(0, s.find('='));
    for (const auto& axis : swept)
      if (clash(name, axis))
        throw input_error(field("set") + " " + s + ": " +
                          (name == axis ? "'" + name + "' is swept"
                                        : "'" + name + "' pins what the sweep of '" + axis + "' varies") +
                          "; set it or sweep it, not both");
  }
}

std::unique_ptr<backend> backend_from(const common_opts& c) {
  auto opts = backend_named(c.backend, c.threads);
  opts.simd_arch = c.simd_arch;
  opts.gpus = c.gpus;
  // Ranks of an MPI job on one node share it: each takes its GPU by local rank, or its part
  // of the cores, unless told otherwise.
  const auto& mpi = cluster();
  if (mpi.active()) {
    const auto gpus = cuda_devices();
    if (opts.gpus.empty() && !gpus.empty() && (c.backend == "auto" || c.backend == "cuda"))
      opts.gpus = {gpus[std::size_t(mpi.local_rank) % gpus.size()].index};
    if (c.threads == 0) opts.threads = std::max(1, resolve_threads(0) / std::max(1, mpi.local_size));
  }
  return make_backend(opts);
}

std::atomic<bool> stop_requested{false};

namespace {
extern "C" void on_stop_signal(int sig) {
  stop_requested.store(true);
  std::signal(sig, SIG_DFL);
}
}  // namespace

stop_signals::stop_signals() {
  struct sigaction on_stop {};
  on_stop.sa_handler = on_stop_signal;
  sigemptyset(&on_stop.sa_mask);
  sigaction(SIGINT, &on_stop, &old_int_);
  sigaction(SIGTERM, &on_stop, &old_term_);
}

stop_signals::~stop_signals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

}  // namespace rotorsweep::cli
