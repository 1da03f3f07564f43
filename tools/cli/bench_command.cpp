// `rotorsweep bench`: lane-steps/s of every backend and precision, speed-up over scalar.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "cluster.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/throughput.hpp"

namespace rotorsweep::cli {

namespace {

class bench_command final : public command {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* bench =
        app.add_subcommand("bench", "lane-steps/s of every backend and precision, speed-up over scalar");
    bench->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    bench->footer(
        "Examples:\n"
        "  rotorsweep bench\n"
        "  rotorsweep bench --lanes 4096,65536 --precision float --backends simd,cuda\n"
        "  rotorsweep bench --modes plain,twin,variational --json bench.json\n"
        "  rotorsweep bench --model lorenz --backends cuda   # the GPU ensemble solvers' protocol");
    bench
        ->add_option("--model", model_,
                     "time this model instead of the rotor's reference case (lorenz: rho 0..21, RK4 "
                     "steps of 0.01; defaults then 786432,8388608 lanes, 1000 steps)")
        ->capture_default_str();
    lanes_opt_ = bench->add_option("--lanes", lanes_, "lane counts (comma-separated)")
                     ->delimiter(',')
                     ->capture_default_str()
                     ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    steps_opt_ =
        bench->add_option("--steps-per-rev", steps_, "RK4 steps per revolution")->capture_default_str();
    bench->add_option("--revs", revs_, "timed revolutions per row")->capture_default_str();
    bench->add_option("--precision", precision_, "double | float | both")->capture_default_str();
    bench->add_option("--json", json_, "also write the table as JSON to FILE");
    bench->add_option("--backends", backends_, "only these backends, e.g. cuda,simd (default: all)")
        ->delimiter(',')
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    bench
        ->add_option("--modes", modes_,
                     "Lyapunov modes riding along: plain, twin, variational, tangent (comma-separated; "
                     "rates count the base lanes' steps)")
        ->delimiter(',')
        ->capture_default_str()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    return bench;
  }

  int run(const invocation&) override {
    const auto& m = model_named(model_);
    if (m.plain()) {
      if (lanes_opt_->count() == 0) lanes_ = {786432, 8388608};
      if (steps_opt_->count() == 0) steps_ = 1000;
    }
    std::vector<precision> precs;
    if (precision_ == "both")
      precs = {precision::float64, precision::float32};
    else
      precs = {parse_precision(precision_)};
    if (steps_ < 4 || steps_ > (1 << 24)) throw input_error("--steps-per-rev must be in 4..16777216");
    if (revs_ < 1) throw input_error("--revs must be >= 1");
    for (auto l : lanes_)
      if (l < 1 || l > (std::size_t(1) << 40))
        throw input_error("--lanes must be in 1..2^40, got " + std::to_string(static_cast<long long>(l)));
    for (auto l : lanes_)
      if (double(l) * (6 + 4 * 8) * 8 > 0.5 * available_memory_bytes())
        throw input_error("--lanes " + std::to_string(l) + " is out of range for this machine's memory");
    if (!json_.empty()) ensure_writable_dir(std::filesystem::absolute(json_).parent_path());
    const auto present = available_backends();
    const auto kinds = registered_backends();
    std::string known;
    for (const auto& k : kinds) known = k.name + (known.empty() ? "" : ", ") + known;
    for (const auto& b : backends_) {
      if (std::none_of(kinds.begin(), kinds.end(), [&](const backend_kind& k) { return k.name == b; }))
        throw input_error("--backends: unknown backend '" + b + "' (known: " + known + ")");
      // Asked for by name, a backend this machine lacks is an error, not an empty table.
      if (std::find(present.begin(), present.end(), b) == present.end())
        throw input_error("--backends " + b + ": not available on this machine" +
                          (b == "cuda" ? " (no usable CUDA GPU found)" : ""));
    }
    std::vector<kernels::lyapunov_mode> modes;
    for (const auto& name : modes_) modes.push_back(parse_bench_mode(name));
    const auto rows =
        throughput_table(lanes_, steps_, revs_, precs, ::isatty(STDERR_FILENO), backends_, modes, m.id);
    if (m.plain())
      std::printf("%s; %d section(s) per row, transfers included (kernel only beside)\n%s",
                  bench_case(m.id, steps_).c_str(), revs_, format_table(rows).c_str());
    else
      std::printf(
          "reference case, N = %d, %d revolution(s) per row, Omega spread 0.3..0.9, settled 20 "
          "revolutions\n%s",
          steps_, revs_, format_table(rows).c_str());
    if (!json_.empty()) write_file_atomic(json_, table_json(rows, steps_, revs_, m.id));
    return 0;
  }

 private:
  std::vector<std::size_t> lanes_{4096};
  int steps_ = 4096, revs_ = 1;
  std::string precision_ = "both", json_;
  std::vector<std::string> backends_;
  std::vector<std::string> modes_{"plain"};
  std::string model_ = "rotor";
  CLI::Option* lanes_opt_ = nullptr;
  CLI::Option* steps_opt_ = nullptr;
};

class info_command final : public command {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* info = app.add_subcommand("info", "version, backends, instruction set, GPUs");
    info->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    info->footer("Example:\n  rotorsweep info");
    return info;
  }
  int run(const invocation&) override {
    std::printf("rotorsweep %s\n", version().c_str());
    for (const auto& m : model_table())
      std::printf("model %s: %s%s\n", m.name.c_str(), m.title.c_str(), m.plain() ? "" : " (default)");
    std::string names;
    for (const auto& n : available_backends()) names += (names.empty() ? "" : ", ") + n;
    std::printf("backends: %s\n", names.c_str());
    auto be = make_backend({});
    std::printf("default backend: %s (instruction set: %s, %d threads)\n", be->name().c_str(),
                be->instruction_set().c_str(), be->threads());
    std::printf("precisions: double, float\n");
    const auto kinds = registered_backends();
    for (auto it = kinds.rbegin(); it != kinds.rend(); ++it)
      for (const auto& line : it->describe()) std::printf("%s\n", line.c_str());
    std::printf("%s\n", mpi_description().c_str());
    return 0;
  }
};

}  // namespace

std::unique_ptr<command> make_bench_command() { return std::make_unique<bench_command>(); }
std::unique_ptr<command> make_info_command() { return std::make_unique<info_command>(); }

}  // namespace rotorsweep::cli
