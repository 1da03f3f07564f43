/// \file
/// Sweep axes (`NAME=FROM:TO:COUNT`, inclusive ends) and the per-sample parameter sets.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rotorsweep/params.hpp"

namespace rotorsweep {

/// One swept parameter with COUNT equally spaced values from FROM to TO inclusive.
struct axis_spec {
  std::string name;
  double from = 0;
  double to = 0;
  std::int64_t count = 1;

  /// The swept values; COUNT = 1 gives FROM alone.
  std::vector<double> values() const;
  /// The i-th of values(), computed alone (bit for bit the same).
  double value(std::int64_t i) const;
};

/// Parses `NAME=FROM:TO:COUNT`; throws input_error on an unknown name, a non-finite end or
/// COUNT < 1.
axis_spec parse_axis(std::string_view text, int model = 0);

/// Resolved and validated parameters for every value of the axis (input_error on the first
/// invalid sample, naming it).
std::vector<model_params> sample_params(const param_set& base, const axis_spec& axis);

}  // namespace rotorsweep
