// The rotorsweep command-line interface (DESIGN 4).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/config_file.hpp"
#include "rotorsweep/builtin_backends.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/plot.hpp"
#include "rotorsweep/throughput.hpp"

namespace rs = rotorsweep;

namespace {

constexpr const char* prog = "rotorsweep";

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

// Percent, ETA and lane-steps/s on a terminal; nothing (the summary line follows) otherwise.
class progress_line {
 public:
  progress_line() : tty_(::isatty(STDERR_FILENO) != 0), t0_(std::chrono::steady_clock::now()) {}
  void operator()(double done, double total) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double rate = el > 0 ? done / el : 0;
    const double eta = rate > 0 ? (total - done) / rate : NAN;
    std::fprintf(stderr, "\r%s: %5.1f%%  %s/%s lane-steps  %s lane-steps/s  ETA %s   ", prog,
                 total > 0 ? 100.0 * done / total : 100.0, human(done).c_str(), human(total).c_str(),
                 human(rate).c_str(), clock_text(eta).c_str());
    if (done >= total) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point t0_, last_{};
};

struct common_opts {
  std::string backend = "auto";
  std::string precision = "double";
  int threads = 0;
  std::string simd_arch;
  std::vector<int> gpus;
  std::string preset = "paper";
  std::vector<std::string> sets;
  std::string config;
  std::string out;
};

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
  sc->add_option("--preset", c.preset, "parameter preset: paper (linear law) | paper-exp")
      ->capture_default_str();
  sc->add_option("--set", c.sets, "model parameter NAME=VALUE (repeatable), e.g. --set y0=0.01000002")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sc->add_option("--config", c.config, "TOML job file; command-line options override it");
  if (needs_out) sc->add_option("--out", c.out, "output directory (created if needed)")->required();
}

std::array<double, 4> parse4(const std::string& text, const char* what) {
  std::array<double, 4> v{};
  std::stringstream ss(text);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n == 4)
      throw rs::input_error(std::string(what) + ": expected 4 comma-separated numbers, got '" + text + "'");
    v[n++] = rs::parse_double(item, what);
  }
  if (n != 4)
    throw rs::input_error(std::string(what) + ": expected 4 comma-separated numbers, got '" + text + "'");
  return v;
}

rs::param_set model_from(const common_opts& c) {
  rs::param_set ps = rs::preset(c.preset);
  for (const auto& s : c.sets) rs::apply_assignment(ps, s);
  return ps;
}

// The backend the common options name (input_error when it is unknown or unavailable).
std::unique_ptr<rs::backend> backend_from(const common_opts& c) {
  auto opts = rs::backend_named(c.backend, c.threads);
  opts.simd_arch = c.simd_arch;
  opts.gpus = c.gpus;
  return rs::make_backend(opts);
}

// --initial, --start-box and --seed into the start settings (K is set by its own option).
void parse_starts(const std::string& initial, const std::string& box, long long seed,
                  rs::start_settings& st) {
  if (!initial.empty()) st.initial = parse4(initial, "--initial");
  if (!box.empty()) st.box = parse4(box, "--start-box");
  if (seed < 0) throw rs::input_error("--seed must be >= 0");
  st.seed = static_cast<std::uint64_t>(seed);
}

std::string joined_command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i) s += ' ';
    s += argv[i];
  }
  return s;
}

double max_scaled_difference(const rs::bifurcation_result& a, const rs::bifurcation_result& b) {
  double worst = 0;
  const std::size_t per = std::size_t(a.starts) * a.sections * 4;
  for (std::int64_t i = 0; i < a.count; ++i) {
    const auto& p = a.samples[i];
    const double d = p.R - p.L, v = d * p.omega_n();
    for (std::size_t k = 0; k < per; ++k) {
      const double scale = (k % 4) < 2 ? d : v;
      const double diff = std::fabs(a.sections_data[i * per + k] - b.sections_data[i * per + k]) / scale;
      if (std::isfinite(diff)) worst = std::max(worst, diff);
    }
  }
  return worst;
}

// The twin's offset (1e-9 of delta) is below float's resolution of the state; say so once.
void warn_float_twin(rs::precision p, bool twin) {
  if (p == rs::precision::float32 && twin)
    std::fprintf(
        stderr,
        "%s: note: in float the twin's eps offset is below the state's rounding, so lambda_max is noisier "
        "(about 3 %% of chaotic samples change sign); --method tangent or variational is as exact in float "
        "as in double\n",
        prog);
}

// Ctrl-C (or SIGTERM) asks a map to stop after saving its finished tiles; a second one
// kills at once (the handler puts the default back).
std::atomic<bool> stop_requested{false};
extern "C" void on_stop_signal(int sig) {
  stop_requested.store(true);
  std::signal(sig, SIG_DFL);
}

// on_stop_signal for SIGINT and SIGTERM while it lives, the default again after.
struct stop_signals {
  stop_signals() {
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
  }
  ~stop_signals() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  stop_signals(const stop_signals&) = delete;
  stop_signals& operator=(const stop_signals&) = delete;
};

std::string map_progress_text(const rs::map_progress& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "map: tiles %d/%d  %5.1f%%  %s/%s lane-steps  %s lane-steps/s  ETA %s",
                p.tiles_done, p.tiles_total,
                p.lane_steps_total > 0 ? 100.0 * p.lane_steps_done / p.lane_steps_total : 100.0,
                human(p.lane_steps_done).c_str(), human(p.lane_steps_total).c_str(),
                human(p.lane_steps_per_second).c_str(), clock_text(p.eta_seconds).c_str());
  return buf;
}

// On a terminal a refreshing line; otherwise one line per saved batch of tiles.
class map_progress_printer {
 public:
  map_progress_printer() : tty_(::isatty(STDERR_FILENO) != 0) {}
  void operator()(const rs::map_progress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty_) {
      if (p.batch_finished) std::fprintf(stderr, "%s: %s\n", prog, map_progress_text(p).c_str());
      return;
    }
    if (!p.batch_finished && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr, "\r%s   ", map_progress_text(p).c_str());
    open_ = true;
    std::fflush(stderr);
  }
  void end_line() {
    if (open_) std::fputc('\n', stderr);
    open_ = false;
  }

 private:
  bool tty_;
  bool open_ = false;
  std::chrono::steady_clock::time_point last_{};
};

int run_info() {
  std::printf("rotorsweep %s\n", rs::version().c_str());
  std::printf("model: Jeffcott rotor with rigid blades rubbing an outer ring (Thiery & Aidanpaa 2012)\n");
  std::string names;
  for (const auto& n : rs::available_backends()) names += (names.empty() ? "" : ", ") + n;
  std::printf("backends: %s\n", names.c_str());
  auto be = rs::make_backend({});
  std::printf("default backend: %s (instruction set: %s, %d threads)\n", be->name().c_str(),
              be->instruction_set().c_str(), be->threads());
  std::printf("precisions: double, float\n");
  const auto kinds = rs::registered_backends();
  for (auto it = kinds.rbegin(); it != kinds.rend(); ++it)
    for (const auto& line : it->describe()) std::printf("%s\n", line.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  rs::register_builtin_backends();
  CLI::App app{
      "rotorsweep: massive parameter sweeps of a Jeffcott rotor whose rigid blades rub an outer ring\n"
      "(Thiery & Aidanpaa 2012). Every lane is an independent rotor; RK4 in phase; Poincare sections at 2 "
      "pi."};
  app.name("rotorsweep");
  app.require_subcommand(1);
  app.set_version_flag("--version", rs::version());
  app.footer(
      "Examples:\n"
      "  rotorsweep bifurcation --sweep omega=0.1:1.0:1000 --out fig2c\n"
      "  rotorsweep bifurcation --sweep omega=0.7:0.8:400 --continuation --set y0=0.01000002 --out zoom\n"
      "  rotorsweep lyapunov --sweep omega=0.1:1.0:500 --periods 2000 --out fig2d\n"
      "  rotorsweep map --x omega=0.3:0.9:256 --y y0=0.0100000048:0.0100002:256 --steps-per-rev 1024 --out "
      "omy0\n"
      "  rotorsweep info\n"
      "Run 'rotorsweep SUBCOMMAND --help' for the options of each subcommand.");

  common_opts common;
  rs::bifurcation_spec spec;
  std::string sweep, initial, box, plot = "y";
  long long seed = 1;
  bool check_convergence = false;
  double period_tol = 1e-6;
  int period_max = 32;

  // Options both sweep subcommands share, bound to the same variables (one subcommand runs).
  auto add_sweep = [&](CLI::App* sc, const char* sweep_help) {
    sc->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    sc->add_option("--sweep", sweep, sweep_help)->required();
    sc->add_flag("--continuation", spec.continuation,
                 "seed each sample with the final state of the previous one (the paper's method)");
    sc->add_option("--transient", spec.integ.transient, "revolutions before recording")
        ->capture_default_str();
    sc->add_option("--steps-per-rev", spec.integ.steps_per_rev, "RK4 steps per revolution (N)")
        ->capture_default_str();
    sc->add_option("--initial", initial, "initial state x,y,vx,vy [m, m, m/s, m/s] (default 0,0,0,0)");
    sc->add_option("--starts", spec.start.starts,
                   "initial states per sample: the first is --initial, the rest "
                   "are drawn from --start-box")
        ->capture_default_str();
    sc->add_option("--start-box", box,
                   "half widths dx,dy,dvx,dvy of the start box (default delta,delta,"
                   "delta*w_n,delta*w_n)");
    sc->add_option("--seed", seed, "seed of the start draws")->capture_default_str();
    add_common(sc, common, true);
  };

  auto* bif = app.add_subcommand("bifurcation", "Poincare sections along one swept parameter");
  add_sweep(bif, "NAME=FROM:TO:COUNT, inclusive ends, e.g. omega=0.1:1.0:5000");
  bif->add_option("--sections", spec.integ.sections, "recorded Poincare sections (phase 2 pi)")
      ->capture_default_str();
  bif->add_option("--plot", plot, "coordinate up the diagram: x | y | vx | vy | r")->capture_default_str();
  bif->add_option("--period-tol", period_tol,
                  "period detection tolerance in the scaled state (x/delta, v/(delta w_n))")
      ->capture_default_str();
  bif->add_option("--period-max", period_max, "largest period detected (period.npy: 0 = not periodic)")
      ->capture_default_str();
  bif->add_flag("--check-convergence", check_convergence,
                "also run at 2N steps per revolution and report the largest section difference");

  int periods = 10000;
  double eps = 1e-9;
  std::string method = "twin";
  auto* lya = app.add_subcommand("lyapunov", "largest Lyapunov exponent along one swept parameter");
  add_sweep(lya, "NAME=FROM:TO:COUNT, inclusive ends, e.g. omega=0.1:1.0:1000");
  lya->add_option("--periods", periods, "revolutions averaged after the transient")->capture_default_str();
  lya->add_option("--eps", eps, "twin distance in the scaled state (x/delta, v/(delta w_n))")
      ->capture_default_str();
  lya->add_option(
         "--method", method,
         "twin (the paper's renormalised twin) | variational (4 tangent vectors, QR every revolution: "
         "the full spectrum) | tangent (1 tangent vector: the largest exponent, the cheapest)")
      ->capture_default_str();

  rs::map_spec mspec;
  mspec.integ.sections = 1000;
  std::string map_x, map_y, map_observables = "mle,period", map_continuation;
  bool map_resume = false, map_log = false;
  auto* map = app.add_subcommand("map", "2-D parameter map of per-pixel observables (resumable)");
  map->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  map->add_option("--x", map_x, "NAME=FROM:TO:NX across, e.g. omega=0.1:1.0:256")->required();
  map->add_option("--y", map_y, "NAME=FROM:TO:NY up, e.g. y0=0.0100000048:0.0100002:256")->required();
  map->add_option(
         "--observables", map_observables,
         "comma-separated: mle, period, amplitude, max_force, contact_fraction, flag (one integration)")
      ->capture_default_str();
  map->add_option("--continuation", map_continuation, "x: each row is a chain along x (the paper's method)");
  map->add_option("--transient", mspec.integ.transient, "revolutions before recording")
      ->capture_default_str();
  map->add_option("--sections,--periods", mspec.integ.sections,
                  "revolutions recorded after the transient: the averaging length of mle and the observers")
      ->capture_default_str();
  map->add_option("--steps-per-rev", mspec.integ.steps_per_rev, "RK4 steps per revolution (N)")
      ->capture_default_str();
  map->add_option("--initial", initial, "initial state x,y,vx,vy [m, m, m/s, m/s] (default 0,0,0,0)");
  map->add_option("--starts", mspec.start.starts,
                  "initial states per pixel (K): the first is --initial, the rest "
                  "are drawn from --start-box; attractors.npy counts distinct ones")
      ->capture_default_str();
  map->add_option("--start-box", box,
                  "half widths dx,dy,dvx,dvy of the start box (default delta,delta,"
                  "delta*w_n,delta*w_n)");
  map->add_option("--seed", seed, "seed of the start draws")->capture_default_str();
  map->add_option("--eps", eps, "twin distance in the scaled state (x/delta, v/(delta w_n))")
      ->capture_default_str();
  map->add_option("--method", method,
                  "mle by twin (the paper's) | variational (also spectrum.npy) | tangent (1 tangent vector, "
                  "the cheapest)")
      ->capture_default_str();
  map->add_option("--period-tol", mspec.period.tol, "period detection tolerance in the scaled state")
      ->capture_default_str();
  map->add_option("--period-max", mspec.period.max_period,
                  "largest period detected (period.npy: 0 = not periodic)")
      ->capture_default_str();
  map->add_option("--period-window", mspec.period_window,
                  "last sections used for periods and attractors (0 = min(sections, 4 x period-max))")
      ->capture_default_str();
  map->add_option("--attractor-tol", mspec.attractor_tol,
                  "scaled distance below which two starts share an orbit")
      ->capture_default_str();
  map->add_option("--tile-rows", mspec.tile_rows, "grid rows per saved tile (0 = about 4096 pixel-starts)")
      ->capture_default_str();
  long long map_batch = 0;
  map->add_option("--batch-lanes", map_batch,
                  "lanes per backend call (0 = what the backend prefers: ~4096 on the "
                  "CPU, ~2 x 2048 per SM on a GPU); results do not depend on it")
      ->capture_default_str();
  map->add_flag("--resume", map_resume,
                "continue the map in --out, skipping its saved tiles (settings must match)");
  map->add_flag("--log", map_log, "log colour scale for amplitude, max_force and contact_fraction images");
  add_common(map, common, true);

  auto* bench =
      app.add_subcommand("bench", "lane-steps/s of every backend and precision, speed-up over scalar");
  bench->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::vector<std::size_t> bench_lanes{4096};
  int bench_steps = 4096, bench_revs = 1;
  std::string bench_precision = "both", bench_json;
  bench->add_option("--lanes", bench_lanes, "lane counts (comma-separated)")
      ->delimiter(',')
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  bench->add_option("--steps-per-rev", bench_steps, "RK4 steps per revolution")->capture_default_str();
  bench->add_option("--revs", bench_revs, "timed revolutions per row")->capture_default_str();
  bench->add_option("--precision", bench_precision, "double | float | both")->capture_default_str();
  bench->add_option("--json", bench_json, "also write the table as JSON to FILE");
  std::vector<std::string> bench_backends;
  bench->add_option("--backends", bench_backends, "only these backends, e.g. cuda,simd (default: all)")
      ->delimiter(',')
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::vector<std::string> bench_modes{"plain"};
  bench
      ->add_option("--modes", bench_modes,
                   "Lyapunov modes riding along: plain, twin, variational, tangent (comma-separated; "
                   "rates count the base lanes' steps)")
      ->delimiter(',')
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);

  auto* info = app.add_subcommand("info", "version, backends, instruction set, GPUs");
  info->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);

  // The job file's options go first so that the command line overrides them.
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    std::string sub, cfg;
    for (std::size_t i = 0; i < args.size(); ++i) {
      if (sub.empty() && !args[i].empty() && args[i][0] != '-') sub = args[i];
      if (args[i] == "--config" && i + 1 < args.size()) cfg = args[i + 1];
      if (args[i].rfind("--config=", 0) == 0) cfg = args[i].substr(9);
    }
    if (!cfg.empty() && !sub.empty()) {
      CLI::App* sc = nullptr;
      try {
        sc = app.get_subcommand(sub);
      } catch (const CLI::OptionNotFound&) {
      }
      if (sc) {
        auto tokens = rs::config_tokens(
            cfg, sub, [&](const std::string& o) { return sc->get_option_no_throw("--" + o) != nullptr; },
            [&](const std::string& o) {
              auto* op = sc->get_option_no_throw("--" + o);
              return op && op->get_type_size() == 0;
            });
        auto pos = std::find(args.begin(), args.end(), sub);
        args.insert(pos + 1, tokens.begin(), tokens.end());
      }
    }
    std::vector<std::string> rev(args.rbegin(), args.rend());
    app.parse(rev);
  } catch (const CLI::CallForHelp&) {
    std::cout << (app.get_subcommands().empty() ? app.help() : app.get_subcommands().front()->help());
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::cout << rs::version() << "\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (auto& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: error: %s (see '%s --help')\n", prog, msg.c_str(), prog);
    return 2;
  } catch (const rs::input_error& e) {
    std::fprintf(stderr, "%s: error: %s\n", prog, e.what());
    return 2;
  }

  try {
    if (info->parsed()) return run_info();
    if (bench->parsed()) {
      std::vector<rs::precision> precs;
      if (bench_precision == "both")
        precs = {rs::precision::float64, rs::precision::float32};
      else
        precs = {rs::parse_precision(bench_precision)};
      if (bench_steps < 4 || bench_steps > (1 << 24))
        throw rs::input_error("--steps-per-rev must be in 4..16777216");
      if (bench_revs < 1) throw rs::input_error("--revs must be >= 1");
      for (auto l : bench_lanes)
        if (l < 1 || double(l) * (6 + 4 * 8) * 8 > 0.5 * rs::available_memory_bytes())
          throw rs::input_error("--lanes " + std::to_string(l) +
                                " is out of range for this machine's memory");
      if (!bench_json.empty()) rs::ensure_writable_dir(std::filesystem::absolute(bench_json).parent_path());
      const auto present = rs::available_backends();
      for (const auto& b : bench_backends) {
        if (b != "scalar" && b != "simd" && b != "cuda")
          throw rs::input_error("--backends: unknown backend '" + b + "' (known: scalar, simd, cuda)");
        // Asked for by name, a backend this machine lacks is an error, not an empty table.
        if (std::find(present.begin(), present.end(), b) == present.end())
          throw rs::input_error("--backends " + b + ": not available on this machine" +
                                (b == "cuda" ? " (no usable CUDA GPU found)" : ""));
      }
      std::vector<rs::kernels::lyapunov_mode> modes;
      for (const auto& m : bench_modes) modes.push_back(rs::parse_bench_mode(m));
      const auto rows = rs::throughput_table(bench_lanes, bench_steps, bench_revs, precs,
                                             ::isatty(STDERR_FILENO), bench_backends, modes);
      std::printf(
          "reference case, N = %d, %d revolution(s) per row, Omega spread 0.3..0.9, settled 20 "
          "revolutions\n%s",
          bench_steps, bench_revs, rs::format_table(rows).c_str());
      if (!bench_json.empty())
        rs::write_file_atomic(bench_json, rs::table_json(rows, bench_steps, bench_revs));
      return 0;
    }

    if (map->parsed()) {
      if (map_batch < 0) throw rs::input_error("--batch-lanes must be >= 0 (0 = automatic)");
      mspec.params = model_from(common);
      mspec.x = rs::parse_axis(map_x);
      mspec.y = rs::parse_axis(map_y);
      mspec.observables = rs::parse_map_observables(map_observables);
      if (!map_continuation.empty() && map_continuation != "x")
        throw rs::input_error("--continuation: only x is supported (each row is a chain along x), got '" +
                              map_continuation + "'");
      mspec.continuation_x = map_continuation == "x";
      mspec.prec = rs::parse_precision(common.precision);
      mspec.lyapunov = {mspec.observes(rs::map_observable::mle), rs::parse_lyapunov_method(method), eps};
      parse_starts(initial, box, seed, mspec.start);
      rs::check_map_spec(mspec);
      auto be = backend_from(common);
      rs::check_table_fits(*be, mspec.integ.steps_per_rev, mspec.params.base.blades);
      rs::ensure_writable_dir(common.out);
      auto nothing_to_do = [&] {
        std::fprintf(stderr, "%s: %s already holds this finished map; nothing to do\n", prog,
                     common.out.c_str());
        return 0;
      };
      // The folder is checked here too, so that its errors come before the header line.
      if (rs::check_map_dir(mspec, *be, common.out, map_resume) == rs::map_dir_state::complete && map_resume)
        return nothing_to_do();

      map_progress_printer printer;
      rs::map_run_options ro;
      ro.resume = map_resume;
      ro.batch_lanes = static_cast<std::size_t>(map_batch);
      ro.stop = &stop_requested;
      ro.progress = std::ref(printer);
      ro.log = [&](const std::string& m) {
        printer.end_line();
        std::fprintf(stderr, "%s: %s\n", prog, m.c_str());
      };
      const double total = rs::map_lane_steps(mspec);
      std::fprintf(
          stderr,
          "%s: map %s x %s: %lld x %lld pixels x %d start%s, %d tiles, %s lane-steps on %s (%s, %d %s, %s)\n",
          prog, mspec.x.name.c_str(), mspec.y.name.c_str(), static_cast<long long>(mspec.x.count),
          static_cast<long long>(mspec.y.count), mspec.start.starts, mspec.start.starts > 1 ? "s" : "",
          mspec.tile_count(), human(total).c_str(), be->name().c_str(), be->instruction_set().c_str(),
          be->threads(), be->name() == "cuda" ? "GPU(s)" : "threads", rs::to_string(mspec.prec).c_str());
      warn_float_twin(mspec.prec, mspec.lyapunov.twin());
      // The handler stays until the outputs are written (the guard's scope): a stop asked for
      // after the last tile lets them be written (a second signal still stops at once), rather
      // than killing the process silently between its tiles and its files.
      const stop_signals guard;
      auto outcome = rs::run_map(mspec, *be, common.out, ro);
      printer.end_line();
      if (outcome.status == rs::map_status::already_complete) return nothing_to_do();
      if (outcome.status == rs::map_status::interrupted) {
        std::fprintf(stderr,
                     "%s: interrupted: %d of %d tiles saved in %s; run the same command with --resume to "
                     "continue\n",
                     prog, outcome.tiles_done, outcome.tiles_total, common.out.c_str());
        return 130;
      }
      rs::map_context ctx{joined_command_line(argc, argv), common.preset, map_log};
      rs::write_map_outputs(common.out, mspec, outcome, *be, ctx);
      rs::finish_map_dir(common.out);
      std::size_t flagged = 0;
      for (auto f : outcome.result.flag) flagged += f;
      std::fprintf(
          stderr, "%s: map done: %d tiles (%d resumed), %s lane-steps in %.2f s (%s lane-steps/s)%s -> %s\n",
          prog, outcome.tiles_total, outcome.tiles_resumed, human(outcome.lane_steps_run).c_str(),
          outcome.wall_seconds, human(outcome.lane_steps_run / std::max(outcome.wall_seconds, 1e-9)).c_str(),
          flagged ? (", " + std::to_string(flagged) + " lanes flagged").c_str() : "", common.out.c_str());
      return 0;
    }

    // Everything is checked before any integration starts.
    const bool lyapunov = lya->parsed();
    const std::string command = lyapunov ? "lyapunov" : "bifurcation";
    if (lyapunov) {
      const auto lyapunov_method = rs::parse_lyapunov_method(method);
      if (periods < 1) throw rs::input_error("--periods must be >= 1, got " + std::to_string(periods));
      spec.integ.sections = periods;
      spec.keep_sections = false;
      spec.lyapunov = {true, lyapunov_method, eps};
    }
    spec.params = model_from(common);
    spec.axis = rs::parse_axis(sweep);
    spec.prec = rs::parse_precision(common.precision);
    parse_starts(initial, box, seed, spec.start);
    const auto coord = rs::parse_plot_coord(plot);
    if (!(period_tol > 0) || !std::isfinite(period_tol))
      throw rs::input_error("--period-tol must be a positive number");
    if (period_max < 1) throw rs::input_error("--period-max must be >= 1");
    rs::check_spec(spec);
    // The convergence run at 2N is checked now, not after the first run has taken its time.
    auto fine = spec;
    fine.integ.steps_per_rev *= 2;
    if (check_convergence) {
      try {
        rs::check_spec(fine);
      } catch (const rs::input_error& e) {
        throw rs::input_error(std::string("--check-convergence runs again at N = ") +
                              std::to_string(fine.integ.steps_per_rev) + ": " + e.what());
      }
    }
    auto be = backend_from(common);
    rs::check_table_fits(*be, (check_convergence ? fine : spec).integ.steps_per_rev, spec.params.base.blades);
    rs::ensure_writable_dir(common.out);

    warn_float_twin(spec.prec, spec.lyapunov.twin());
    progress_line progress;
    auto result = rs::run_bifurcation(spec, *be, std::ref(progress));
    rs::run_context ctx{command, joined_command_line(argc, argv), common.preset, rs::to_string(coord)};
    ctx.period_tol = period_tol;
    ctx.period_max = period_max;
    if (check_convergence) {
      std::fprintf(stderr, "%s: convergence check at N = %d\n", prog, fine.integ.steps_per_rev);
      progress_line p2;
      const auto r2 = rs::run_bifurcation(fine, *be, std::ref(p2));
      ctx.convergence_max_diff = max_scaled_difference(result, r2);
      std::fprintf(stderr, "%s: largest section difference N vs 2N: %.3g (scaled state)\n", prog,
                   ctx.convergence_max_diff);
    }
    if (lyapunov)
      rs::write_lyapunov_outputs(common.out, spec, result, *be, ctx);
    else
      rs::write_bifurcation_outputs(common.out, spec, result, *be, ctx, coord);
    std::size_t flagged = 0;
    for (auto f : result.flag) flagged += f;
    std::fprintf(stderr,
                 "%s: %s %s: %lld samples x %d starts, %s lane-steps in %.2f s (%s lane-steps/s, %s %s, "
                 "%d threads)%s -> %s\n",
                 prog, command.c_str(), spec.axis.name.c_str(), static_cast<long long>(result.count),
                 result.starts, human(result.lane_steps).c_str(), result.wall_seconds,
                 human(result.lane_steps / std::max(result.wall_seconds, 1e-9)).c_str(), be->name().c_str(),
                 rs::to_string(spec.prec).c_str(), be->threads(),
                 flagged ? (", " + std::to_string(flagged) + " lanes flagged").c_str() : "",
                 common.out.c_str());
    return 0;
  } catch (const rs::input_error& e) {
    std::fprintf(stderr, "%s: error: %s\n", prog, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: failed: %s\n", prog, e.what());
    return 1;
  }
}
