// `rotorsweep params`: every model parameter with its unit, its value in a preset and its
// meaning, from the one parameter table that --set, --sweep and job files read.
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "rotorsweep/params.hpp"

namespace rotorsweep::cli {

namespace {

class params_command final : public command {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* sc = app.add_subcommand("params", "every model parameter: unit, default and meaning");
    sc->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    sc->add_option("--preset", preset_, "the preset whose values are shown: paper | paper-exp")
        ->capture_default_str();
    sc->footer(
        "Examples:\n"
        "  rotorsweep params\n"
        "  rotorsweep params --preset paper-exp\n"
        "Set any of them with --set NAME=VALUE or in a job file's [model] table; sweep the numeric ones\n"
        "with --sweep, --x, --y. A derived name (xi, k1_over_k, delta) pins its base parameter.");
    return sc;
  }

  int run(const invocation&) override {
    const auto ps = preset(preset_);
    const auto p = resolve(ps);
    std::printf("model parameters, preset '%s' (Thiery & Aidanpaa 2012):\n", preset_.c_str());
    std::printf("  %-10s %-6s %-22s %s\n", "name", "unit", "value", "meaning");
    for (const auto& info : param_table()) {
      // The shortest text that reads back as the value.
      const double v = get_param(p, info.name);
      char value[40];
      for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(value, sizeof value, "%.*g", digits, v);
        if (std::strtod(value, nullptr) == v) break;
      }
      std::printf("  %-10s %-6s %-22s %s%s\n", info.name.c_str(), info.unit.c_str(), value,
                  info.description.c_str(), info.derived ? " [derived]" : "");
    }
    std::printf("  %-10s %-6s %-22s %s\n", "contact", "-", to_string(p.contact).c_str(),
                "contact law: linear (k1 spring) | exp | exp0 (exponential laws)");
    std::printf("  %-10s %-6s %-22d %s\n", "blades", "-", p.blades, "number of rigid blades, 1..64");
    return 0;
  }

 private:
  std::string preset_ = "paper";
};

}  // namespace

std::unique_ptr<command> make_params_command() { return std::make_unique<params_command>(); }

}  // namespace rotorsweep::cli
