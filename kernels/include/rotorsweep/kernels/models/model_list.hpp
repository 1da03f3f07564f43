// The models every backend is compiled for. Model 0 is the bladed rotor (kernels/rotor/);
// models 1, 2, ... are the plain models of this list in order (kernels/core/plain_model.hpp).
// Adding a model: its header, and its name in plain_models below (docs/models.md).
#pragma once

#include <cstddef>
#include <type_traits>
#include <utility>

#include "jeffcott_rub.hpp"  // examples/models/: the worked example of docs/models.md
#include "rotorsweep/kernels/core/plain_model.hpp"
#include "rotorsweep/kernels/models/duffing.hpp"
#include "rotorsweep/kernels/models/lorenz.hpp"
#include "rotorsweep/kernels/rotor/model.hpp"

namespace rotorsweep::kernels {

template <class... M>
struct model_list {
  static constexpr int size = sizeof...(M);
};

using plain_models = model_list<duffing, lorenz, jeffcott_rub>;

static_assert(coeff_count >= plain_first_param + max_plain_params,
              "a plain model's coefficient slots are the rotor's");

/// Calls f(M{}) for the plain model with id `model` (1-based), or nothing for another id.
template <class F, class... M>
inline void dispatch_plain_model(int model, F&& f, model_list<M...>) {
  int id = 0;
  ((++id == model ? (f(M{}), true) : false) || ...);
}
template <class F>
inline void dispatch_plain_model(int model, F&& f) {
  dispatch_plain_model(model, std::forward<F>(f), plain_models{});
}

/// Calls f(M{}, id) for every plain model.
template <class F, class... M>
inline void for_each_plain_model(F&& f, model_list<M...>) {
  int id = 0;
  (f(M{}, ++id), ...);
}
template <class F>
inline void for_each_plain_model(F&& f) {
  for_each_plain_model(std::forward<F>(f), plain_models{});
}

}  // namespace rotorsweep::kernels
