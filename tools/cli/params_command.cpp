// `rotorsweep params`: every model parameter with its unit, its value in a preset and its
// meaning, from the one parameter table that --set, --sweep and job files read.
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/params.hpp"

namespace rotorsweep::cli {

namespace {

class params_command final : public command {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* sc = app.add_subcommand("params", "every model parameter: unit, default and meaning");
    sc->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    sc->add_option("--model", model_, "the model whose parameters are shown: " + model_names())
        ->capture_default_str();
    sc->add_option("--preset", preset_, "the rotor's preset whose values are shown: paper | paper-exp")
        ->capture_default_str();
    sc->footer(
        "Examples:\n"
        "  rotorsweep params\n"
        "  rotorsweep params --preset paper-exp\n"
        "  rotorsweep params --model lorenz\n"
        "Set any of them with --set NAME=VALUE or in a job file's [model] table; sweep the numeric ones\n"
        "with --sweep, --x, --y. A derived name (xi, k1_over_k, delta) pins its base parameter.");
    return sc;
  }

  int run(const invocation&) override {
    const auto& m = model_named(model_);
    const auto p = resolve(model_defaults(model_, preset_));
    if (m.plain())
      std::printf("model %s: %s\n", m.name.c_str(), m.title.c_str());
    else
      std::printf("model parameters, preset '%s' (Thiery & Aidanpaa 2012):\n", preset_.c_str());
    std::printf("  %-10s %-6s %-22s %s\n", "name", "unit", "value", "meaning");
    for (const auto& info : param_table(m.id)) {
      if (info.name.rfind("state.", 0) == 0) continue;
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
    std::string state, initial;
    for (int c = 0; c < m.dim; ++c) {
      state += (c ? ", " : "") + std::string(m.state[c].name) + " [" + m.state[c].unit + "]";
      initial += (c ? "," : "") + format_number(m.initial[c]);
    }
    std::printf("state: %s; default --initial %s; state.NAME=VALUE sets a component (a basin's axes)\n",
                state.c_str(), initial.c_str());
    if (m.plain()) return 0;
    std::printf("  %-10s %-6s %-22s %s\n", "contact", "-", to_string(p.contact).c_str(),
                "contact law: linear (k1 spring) | exp | exp0 (exponential laws)");
    std::printf("  %-10s %-6s %-22d %s\n", "blades", "-", p.blades, "number of rigid blades, 1..64");
    return 0;
  }

 private:
  std::string model_ = "rotor";
  std::string preset_ = "paper";
};

}  // namespace

std::unique_ptr<command> make_params_command() { return std::make_unique<params_command>(); }

}  // namespace rotorsweep::cli
