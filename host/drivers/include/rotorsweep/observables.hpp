/// \file
/// The per-lane observables: one table that the sweeps, the maps, their tile files, the
/// writers, meta.json and --help all read, and the columns that carry them.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "rotorsweep/output.hpp"

namespace rotorsweep {

/// What a sweep or a map can report per lane (and show per pixel).
enum class observable { mle, period, amplitude, max_force, contact_fraction, flag };
inline constexpr int observable_count = 6;

/// What a lane must have run for an observable to exist.
enum class observable_needs {
  nothing,   // the observers every run keeps
  lyapunov,  // a Lyapunov method riding along (mle)
  sections,  // kept Poincare sections (period)
};

/// How an observable's values are stored in files: floats follow --precision (float64, or
/// float32 with --precision float); the others have one type whatever the precision.
enum class observable_type { precision_real, real64, int32, uint8 };

/// How a map image colours an observable.
enum class observable_look { magnitude, diverging, categorical, flag };

struct observable_info {
  observable id;
  const char* name;     // file stem, --observables name, meta.json
  const char* unit;     // SI unit, "" when dimensionless
  const char* meaning;  // one line for --help, meta.json and the docs
  observable_needs needs;
  observable_type type;
  observable_look look;
  const char* image_label;  // colour bar
  const char* image_title;  // "... over <x> x <y>"
  const char* zero_label;   // categorical maps: what 0 means
};

/// Every observable, in the order of the enum.
const std::array<observable_info, observable_count>& observable_table();
const observable_info& info_of(observable o);
std::string to_string(observable o);
/// Names of every observable, comma-separated (for --help and messages).
std::string observable_names();
/// Parses a comma-separated list ("mle,period"); input_error on an unknown or repeated name.
std::vector<observable> parse_observables(std::string_view list);

/// Whether a run computes observable o: with a Lyapunov method riding along or not, with
/// Poincare sections kept or not.
bool computed(observable o, bool lyapunov, bool sections);

/// Whether observable o means something only for a model with a contact force (max_force,
/// contact_fraction; models.hpp: has_force).
bool needs_contact_force(observable o);

/// The NPY type of an observable's file at a run's precision (float32: true).
npy_dtype npy_type_of(observable o, bool float32);

/// One column of values per observable, [lane]; a column exists where it was computed.
/// Integers and flags are held exactly as doubles.
class observable_columns {
 public:
  /// Makes column o of n zeros.
  void allocate(observable o, std::size_t n) {
    at_[index(o)].assign(n, 0.0);
    present_[index(o)] = true;
  }
  bool has(observable o) const { return present_[index(o)]; }
  std::vector<double>& operator[](observable o) { return at_[index(o)]; }
  const std::vector<double>& operator[](observable o) const { return at_[index(o)]; }

 private:
  static std::size_t index(observable o) { return static_cast<std::size_t>(o); }
  std::array<std::vector<double>, observable_count> at_;
  std::array<bool, observable_count> present_{};
};

/// The values of every observable for one lane (those it has; NaN where flagged).
using lane_values = std::array<double, observable_count>;

}  // namespace rotorsweep
