// The command line, parsed and run: the subcommands, a job file's options before the command
// line's, and errors as one line with exit status 2 (input) or 1 (a failed run). The program
// (main.cpp) and the Python module run it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "job_file.hpp"
#include "rotorsweep/builtin_backends.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/meta.hpp"

namespace rs = rotorsweep;
using rs::cli::prog;

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

// A first word that is no subcommand: the nearest one suggested, or the list.
void check_subcommand(CLI::App& app, const std::string& sub) {
  std::string best, known;
  std::size_t best_d = 99;
  for (const auto* sc : app.get_subcommands({})) {
    known += (known.empty() ? "" : ", ") + sc->get_name();
    if (sc->get_name() == sub) return;
    const auto d = edit_distance(sub, sc->get_name());
    if (d < best_d) best_d = d, best = sc->get_name();
  }
  throw rs::input_error("unknown subcommand '" + sub + "' (" +
                        (best_d <= 3 ? "did you mean '" + best + "'?" : "known: " + known) + ")");
}

// An option given twice on the command line (a job file's value may be overridden once): the
// last would win silently. Repeatable options (--set) and flags may repeat.
void check_repeats(CLI::App* sc, const std::vector<std::string>& args) {
  std::vector<std::string> seen;
  for (const auto& a : args) {
    if (a.rfind("--", 0) != 0) continue;
    const std::string name = a.substr(0, a.find('='));
    const auto* op = sc->get_option_no_throw(name);
    if (!op || op->get_expected_max() == 0 ||
        op->get_multi_option_policy() == CLI::MultiOptionPolicy::TakeAll)
      continue;
    if (std::find(seen.begin(), seen.end(), name) != seen.end())
      throw rs::input_error(name + " is given twice; give it once");
    seen.push_back(name);
  }
}

// The options of `sc` nearest to an unknown one, for the error line.
std::string nearest_option(const CLI::App* sc, const std::string& given) {
  std::string best;
  std::size_t best_d = 4;
  for (const auto* op : sc->get_options()) {
    for (const auto& n : op->get_lnames()) {
      const auto d = edit_distance(given, "--" + n);
      if (d < best_d) best_d = d, best = "--" + n;
    }
  }
  return best;
}

// The job file's options go first so that the command line overrides them.
std::vector<std::string> with_job_file(CLI::App& app, std::vector<std::string> args) {
  std::string sub, cfg;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (sub.empty() && !args[i].empty() && args[i][0] != '-') sub = args[i];
    if (args[i] == "--config" && i + 1 < args.size()) cfg = args[i + 1];
    if (args[i].rfind("--config=", 0) == 0) cfg = args[i].substr(9);
  }
  if (sub.empty()) return args;
  check_subcommand(app, sub);
  CLI::App* sc = app.get_subcommand(sub);
  check_repeats(sc, args);
  if (cfg.empty()) return args;
  auto tokens = rs::config_tokens(
      cfg, sub, [&](const std::string& o) { return sc->get_option_no_throw("--" + o) != nullptr; },
      [&](const std::string& o) {
        auto* op = sc->get_option_no_throw("--" + o);
        return op && op->get_expected_max() == 0;
      });
  auto pos = std::find(args.begin(), args.end(), sub);
  args.insert(pos + 1, tokens.begin(), tokens.end());
  return args;
}

// An error line ("error: ..." or "failed: ..."): stderr, or the front end's.
void report(const std::string& line) {
  if (rs::cli::hooks().error)
    rs::cli::hooks().error(line);
  else
    std::fprintf(stderr, "%s: %s\n", prog, line.c_str());
}

// run(), its errors as one line: bad input exits 2, a failed run 1.
template <class Run>
int reporting_errors(Run&& run) {
  try {
    return run();
  } catch (const rs::input_error& e) {
    report("error: " + e.with_flags());
    return 2;
  } catch (const std::exception& e) {
    report(std::string("failed: ") + e.what());
    return 1;
  }
}

// One subcommand's command line, parsed and run.
int run_subcommand(const std::vector<std::string>& words) {
  std::vector<std::string> owned{prog};
  owned.insert(owned.end(), words.begin(), words.end());
  std::vector<char*> argv_words;
  for (auto& w : owned) argv_words.push_back(w.data());
  const int argc = static_cast<int>(argv_words.size());
  char** argv = argv_words.data();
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
      "  rotorsweep converge map --x omega=0.3:0.9:64 --y y0=0.0100000048:0.0100002:64 --steps-per-rev 512 "
      "--out conv\n"
      "  mpirun -np 4 rotorsweep map --x omega=0.3:0.9:1024 --y y0=0.0100000048:0.0100002:1024 --out omy0\n"
      "  rotorsweep map ... --shard 2/8 --out part2;  rotorsweep merge part1 ... part8 --out map\n"
      "  rotorsweep info\n"
      "Run 'rotorsweep SUBCOMMAND --help' for the options of each subcommand.");
  std::vector<std::unique_ptr<rs::cli::command>> commands;
  commands.push_back(rs::cli::make_sweep_command(false));
  commands.push_back(rs::cli::make_sweep_command(true));
  commands.push_back(rs::cli::make_map_command());
  commands.push_back(rs::cli::make_bench_command());
  commands.push_back(rs::cli::make_info_command());
  commands.push_back(rs::cli::make_params_command());
  commands.push_back(rs::cli::make_merge_command());
  std::vector<CLI::App*> subcommands;
  for (auto& c : commands) subcommands.push_back(c->add(app));
  // Listed for --help and for suggestions; run by run_converge before any parsing.
  app.add_subcommand("converge", "run a job at N, 2N and 4N steps per revolution and report its convergence")
      ->allow_extras();

  try {
    const auto args = with_job_file(app, std::vector<std::string>(argv + 1, argv + argc));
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
    const CLI::App* sc = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
    const std::string help =
        sc ? std::string(prog) + " " + sc->get_name() + " --help" : std::string(prog) + " --help";
    if (sc && dynamic_cast<const CLI::ExtrasError*>(&e)) {
      // The first unknown word, with the nearest option of the subcommand.
      for (const auto& a : sc->remaining()) {
        if (a.rfind("--", 0) != 0) continue;
        const auto near = nearest_option(sc, a.substr(0, a.find('=')));
        msg = "unknown option " + a + " for " + sc->get_name() +
              (near.empty() ? "" : " (did you mean " + near + "?)");
        break;
      }
    }
    report("error: " + msg + " (see '" + help + "')");
    return 2;
  } catch (const rs::input_error& e) {
    report("error: " + e.with_flags());
    return 2;
  }

  return reporting_errors([&] {
    for (std::size_t i = 0; i < commands.size(); ++i)
      if (subcommands[i]->parsed()) return commands[i]->run({argc, argv});
    return 2;
  });
}

}  // namespace

std::vector<std::string> rs::cli::expand_job(const std::vector<std::string>& words) {
  CLI::App app;
  std::vector<std::unique_ptr<rs::cli::command>> commands;
  commands.push_back(rs::cli::make_sweep_command(false));
  commands.push_back(rs::cli::make_sweep_command(true));
  commands.push_back(rs::cli::make_map_command());
  for (auto& c : commands) c->add(app);
  return with_job_file(app, words);
}

int rs::cli::run_command_line(const std::vector<std::string>& words) {
  if (words.empty() || words[0] != "converge") return run_subcommand(words);
  return reporting_errors([&] { return run_converge(words, run_subcommand, expand_job); });
}
