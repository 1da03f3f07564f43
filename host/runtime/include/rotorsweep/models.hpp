/// \file
/// The models by name: the bladed rotor (id 0) and the plain models of
/// kernels/models/model_list.hpp, with what the host needs of each (parameter table, state
/// components, section time). The rotor's parameters are the drivers' own table (params.hpp).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotorsweep/kernels/core/plain_model.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"

namespace rotorsweep {

struct model_info {
  int id = 0;
  std::string name, title;
  int dim = 4;
  std::vector<kernels::plain_param> params;     // empty for the rotor (params.hpp has its table)
  std::vector<kernels::plain_component> state;  // dim components
  std::array<double, 4> initial{0, 0, 0, 0};    // default initial state
  bool has_force = true;                        // max_force and contact_fraction mean something
  double (*section_time)(const double*) = nullptr;
  std::string (*check)(const double*) = nullptr;
  double (*runaway_radius)(const double*) = nullptr;
  std::optional<kernels::plain_bench> bench;  // the bench's ensemble, where the model has one
  bool plain() const { return id != 0; }
};

/// Every model, the rotor first.
const std::vector<model_info>& model_table();
/// The model of id; the rotor's for 0.
const model_info& model_of(int id);
/// The model of p.
inline const model_info& model_of(const kernels::model_params& p) { return model_of(p.model); }
/// The model named `name`; input_error naming the known ones otherwise.
const model_info& model_named(std::string_view name);
/// "rotor, duffing, ...".
std::string model_names();
/// Time between two Poincare sections of p (a revolution 2 pi / w for the rotor) [s].
double section_time(const kernels::model_params& p);
/// The time of `sections` section intervals of p [s]: what the Lyapunov sums are divided by.
double recorded_time(const kernels::model_params& p, int sections);
/// A plain model's parameters at their defaults.
kernels::model_params default_params(const model_info& m);

}  // namespace rotorsweep
