// rotorsweep._rotorsweep: the command line run in-process, with the GIL released while it
// integrates, its progress handed to a Python callable and its errors raised as exceptions.
#include <nanobind/nanobind.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/builtin_backends.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/params.hpp"

namespace nb = nanobind;
namespace cli = rotorsweep::cli;

namespace {

// Runs `words` as `rotorsweep WORDS...`. progress(done, total) and note(line) (the run's
// header, summary and resumed parts) are called with the GIL held; an exception they raise
// stops the run. Exit 2 raises ValueError with the CLI's message, 130 KeyboardInterrupt, 1
// RuntimeError.
int run(const std::vector<std::string>& words, nb::object progress, bool quiet, nb::object note) {
  std::string error;
  // A callback's exception, kept as an object: the callback may run on a worker thread.
  std::optional<nb::python_error> failure;
  auto& h = cli::hooks();
  cli::stop_requested = false;
  h.quiet = quiet;
  h.error = [&](const std::string& line) { error = line; };
  h.progress = nullptr;
  h.note = nullptr;
  if (!note.is_none())
    h.note = [&](const std::string& line) {
      nb::gil_scoped_acquire gil;
      if (failure) return;
      try {
        note(line);
      } catch (nb::python_error& e) {
        failure.emplace(e);
        cli::stop_requested = true;
      }
    };
  if (!progress.is_none())
    h.progress = [&](double done, double total) {
      nb::gil_scoped_acquire gil;
      if (failure) return;
      try {
        progress(done, total);
      } catch (nb::python_error& e) {
        failure.emplace(e);
        cli::stop_requested = true;
      }
    };
  int rc;
  {
    nb::gil_scoped_release released;
    rc = cli::run_command_line(words);
  }
  h = cli::front_end{};
  cli::stop_requested = false;
  if (failure) throw nb::python_error(*failure);
  const std::string message = error.rfind("error: ", 0) == 0    ? error.substr(7)
                              : error.rfind("failed: ", 0) == 0 ? error.substr(8)
                                                                : error;
  if (rc == 2) throw nb::value_error(message.c_str());
  if (rc == 130) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw nb::python_error();
  }
  if (rc != 0) throw std::runtime_error(message.empty() ? "rotorsweep failed" : message);
  return rc;
}

// What `rotorsweep info` prints, as a dict.
nb::dict info() {
  nb::dict d;
  d["version"] = rotorsweep::version();
  nb::list names;
  for (const auto& n : rotorsweep::available_backends()) names.append(n);
  d["backends"] = names;
  const auto be = rotorsweep::make_backend({});
  d["default_backend"] = be->name();
  d["instruction_set"] = be->instruction_set();
  d["threads"] = be->threads();
  nb::list precisions;
  precisions.append("double");
  precisions.append("float");
  d["precisions"] = precisions;
  nb::list lines;
  const auto kinds = rotorsweep::registered_backends();
  for (auto it = kinds.rbegin(); it != kinds.rend(); ++it)
    for (const auto& line : it->describe()) lines.append(line);
  d["details"] = lines;
  return d;
}

// The parameter table with a preset's values: name -> (unit, value, meaning, derived).
nb::dict params(const std::string& preset_name, const std::string& model) {
  nb::dict d;
  try {
    const auto& m = rotorsweep::model_named(model);
    const auto p =
        rotorsweep::resolve(m.plain() ? rotorsweep::model_preset(model) : rotorsweep::preset(preset_name));
    for (const auto& row : rotorsweep::param_table(m.id)) {
      if (row.name.rfind("state.", 0) == 0) continue;
      nb::dict r;
      r["unit"] = row.unit;
      r["value"] = rotorsweep::get_param(p, row.name);
      r["meaning"] = row.description;
      r["derived"] = row.derived;
      d[row.name.c_str()] = r;
    }
  } catch (const rotorsweep::input_error& e) {
    throw nb::value_error(e.with_flags().c_str());
  }
  return d;
}

}  // namespace

NB_MODULE(_rotorsweep, m) {
  rotorsweep::register_builtin_backends();
  m.doc() = "rotorsweep's engine; use the functions of the rotorsweep package";
  m.def("run", &run, nb::arg("words"), nb::arg("progress") = nb::none(), nb::arg("quiet") = true,
        nb::arg("note") = nb::none(),
        "Runs `rotorsweep WORDS...` in this process; raises ValueError on bad input.");
  m.def("version", [] { return rotorsweep::version(); });
  m.def("info", &info, "Version, backends usable here, the default backend and its instruction set.");
  m.def("params", &params, nb::arg("preset") = "paper", nb::arg("model") = "rotor",
        "Every numeric model parameter: unit, the preset's value, meaning, derived.");
}
