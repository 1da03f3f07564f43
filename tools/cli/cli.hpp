// What the subcommands of the CLI share: the common options, the run options of sweeps and
// maps, progress lines and stop signals. The CLI is the one layer that speaks of flags.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/params.hpp"
#include "rotorsweep/work_share.hpp"

namespace rotorsweep::cli {

inline constexpr const char* prog = "rotorsweep";

/// The command line as typed, for meta.json.
struct invocation {
  int argc;
  char** argv;
  std::string text() const;
};

/// A subcommand: its options bound to its own fields, and what it does once parsed.
class command {
 public:
  virtual ~command() = default;
  virtual CLI::App* add(CLI::App& app) = 0;
  virtual int run(const invocation& inv) = 0;
};

std::unique_ptr<command> make_sweep_command(bool lyapunov);
std::unique_ptr<command> make_map_command();
std::unique_ptr<command> make_bench_command();
std::unique_ptr<command> make_info_command();
std::unique_ptr<command> make_params_command();
std::unique_ptr<command> make_merge_command();

/// What a front end other than the terminal (the Python module) takes from a run: its
/// progress as (lane-steps done, total), its error line and its notes (header, summary,
/// resumed parts); unset, they go to stderr. quiet drops the notes and progress lines.
struct front_end {
  std::function<void(double, double)> progress;
  std::function<void(const std::string&)> error;
  std::function<void(const std::string&)> note;
  bool quiet = false;
};
front_end& hooks();

/// A note of the run ("rotorsweep: " and the text on stderr), printf-formatted; a trailing
/// newline is the line's end.
void note(const char* format, ...) __attribute__((format(printf, 1, 2)));

/// One command line without the program's name: parsed, checked and run; the exit status
/// (0, 1 failed, 2 bad input, 130 stopped). Errors go to hooks().error or stderr.
int run_command_line(const std::vector<std::string>& words);
/// The job commands' options with a job file's (--config) put first, as the parser sees them.
std::vector<std::string> expand_job(const std::vector<std::string>& words);

/// `rotorsweep converge JOB ...`: the job at N, 2N and 4N through `run` (a command line without
/// the program's name, its exit status back), its options expanded by `expand` (a job file).
using command_line_runner = int (*)(const std::vector<std::string>&);
using command_line_expander = std::vector<std::string> (*)(const std::vector<std::string>&);
int run_converge(const std::vector<std::string>& words, command_line_runner run,
                 command_line_expander expand);

/// --shard I/N of a job with `units` tiles or parts (empty text: the whole job).
shard_spec parse_shard(const std::string& text, int units);

/// The words of a job's command line (subcommand first), the job file's options inlined and
/// the folder's own options (--out, --shard, --resume, --overwrite, --config) left out.
std::vector<std::string> job_words(const invocation& inv);

/// What `rotorsweep merge` asks of the map command it runs: the shards' folders, whose tiles
/// it takes in, the backend identity their tiles were computed with, and the shards' command.
struct merge_job {
  std::vector<std::string> dirs;
  std::string backend;
  std::string command_line;
  bool active() const { return !dirs.empty(); }
};
merge_job& merge_request();

/// A backend that stands for the one recorded in a job's identity ("simd/avx2"): it names it
/// for the outputs and never integrates.
std::unique_ptr<backend> recorded_backend(const std::string& identity);

std::string human(double v);       // %.3g
std::string clock_text(double s);  // m:ss or h:mm:ss, --:-- when unknown

/// How often progress is shown: a refreshing line on a terminal; otherwise (a log file, a
/// batch system) a whole line at least every log_interval, so that a long run is seen alive.
struct progress_pace {
  static double log_interval_s;  // --log-every
  bool tty;
  std::chrono::steady_clock::time_point last{};
  progress_pace();
  // Whether to show now; `force` for a line that must show (a finished batch on a terminal).
  bool due(bool force = false);
};

/// Percent, ETA and lane-steps/s: refreshed on a terminal, a line every 10 s otherwise.
class progress_line {
 public:
  progress_line();
  void operator()(double done, double total);

 private:
  progress_pace pace_;
  std::chrono::steady_clock::time_point t0_;
};

/// Options every running subcommand takes.
struct common_opts {
  std::string backend = "auto";
  std::string precision = "double";
  int threads = 0;
  std::string simd_arch;
  std::vector<int> gpus;
  std::string model = "rotor";
  std::string preset = "paper";
  std::vector<std::string> sets;
  std::string config;
  std::string out;
  bool overwrite = false;
};
void add_common(CLI::App* sc, common_opts& c, bool needs_out);

/// The integration and start options that sweeps and maps share (`what`: "sample", "pixel").
struct run_opts {
  std::string initial, box, contact_steps = "fixed";
  long long seed = 1;
};
void add_run_options(CLI::App* sc, integrator_settings& integ, start_settings& start, run_opts& r,
                     const std::string& what);
/// --initial, --start-box and --seed into the start settings (K is set by its own option),
/// --contact-steps into the integrator's; `params` says the model (its state's components,
/// its default initial state).
void apply_run_options(const run_opts& r, start_settings& st, integrator_settings& integ,
                       const param_set& params);

/// The parameters of --model at its defaults, or of the rotor's --preset (refused with another model).
param_set model_defaults(const std::string& model, const std::string& preset_name);
/// model_defaults, then the --sets.
param_set model_from(const common_opts& c);
/// input_error when a --set names a swept parameter (or pins the derived name of one: xi
/// against c, k1_over_k against k1), which the sweep would silently override or contradict.
void check_sets_not_swept(const common_opts& c, const std::vector<std::string>& swept);
/// The backend the common options name (input_error when it is unknown or unavailable).
std::unique_ptr<backend> backend_from(const common_opts& c);

/// The twin's offset (1e-9 of delta) is below float's resolution of the state; says so once.

/// Ctrl-C (or SIGTERM) sets stop_requested while a stop_signals lives; a second one kills at
/// once (the handler puts the default back). The handlers it found are put back when it ends,
/// so that a host process (Python's own SIGINT handler) keeps its own.
extern std::atomic<bool> stop_requested;
struct stop_signals {
  stop_signals();
  ~stop_signals();
  stop_signals(const stop_signals&) = delete;
  stop_signals& operator=(const stop_signals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace rotorsweep::cli
