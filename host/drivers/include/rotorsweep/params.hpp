/// \file
/// Model parameters by name: the one registry that the CLI, config files, sweeps and
/// metadata share (DESIGN 1).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotorsweep/kernels/rotor/model.hpp"

namespace rotorsweep {

using kernels::contact_law;
using kernels::model_params;

/// Base parameters plus the derived names that stay pinned until their base is set directly:
/// `xi` keeps c = xi * 2 sqrt(k m) while k or m vary, `k1_over_k` keeps k1 = ratio * k,
/// `delta` keeps R = L + delta.
struct param_set {
  model_params base;
  std::optional<double> xi, k1_over_k, delta;
};

/// One row of the parameter table (for --help, the README and meta.json).
struct param_info {
  std::string name;
  std::string unit;
  std::string description;
  bool derived;  // resolved into a base parameter before integration
};

/// Every sweepable (numeric) parameter of the rotor, base and derived.
const std::vector<param_info>& param_table();
/// Those of model `model` (models.hpp), then its initial state's components `state.NAME`
/// (derived: they set a lane's start, not a coefficient).
const std::vector<param_info>& param_table(int model);

/// True for a name that `--sweep`, `--x` and `--y` accept for model `model`.
bool is_sweepable(std::string_view name, int model = kernels::rotor_model);

/// The parameters of model `model` (`--model`) at its defaults: the rotor's are preset("paper").
param_set model_preset(std::string_view model);

/// The paper's reference case with the inferred damping and eccentricity.
param_set preset(std::string_view name);
/// Names accepted by preset().
std::vector<std::string> preset_names();

/// Sets a numeric parameter by name (base or derived). Throws input_error on an unknown name
/// or a non-finite value.
void set_param(param_set& ps, std::string_view name, double value);

/// Sets any parameter from text, including the discrete `contact` and `blades`.
void set_param_text(param_set& ps, std::string_view name, std::string_view value);

/// Parses "NAME=VALUE" and applies it.
void apply_assignment(param_set& ps, std::string_view assignment);

/// Value of a numeric parameter by name after resolution (derived names computed).
double get_param(const model_params& p, std::string_view name);

/// Resolves pinned derived names into base parameters.
model_params resolve(const param_set& ps);

/// Throws input_error when the parameters do not describe a valid rotor (m <= 0, R <= L,...).
void validate(const model_params& p);

std::string to_string(contact_law law);
contact_law parse_contact_law(std::string_view text);

/// Shortest readable form of a number for messages and labels (%.10g).
std::string format_number(double v);

/// Parses a finite double; throws input_error naming `what` otherwise.
double parse_double(std::string_view text, std::string_view what);
/// Parses an integer in [lo, hi]; throws input_error naming `what` otherwise.
long long parse_int(std::string_view text, std::string_view what, long long lo, long long hi);

}  // namespace rotorsweep
