#include "rotorsweep/observables.hpp"

#include <algorithm>

#include "rotorsweep/error.hpp"

namespace rotorsweep {

namespace {

using N = observable_needs;
using T = observable_type;
using L = observable_look;

constexpr std::array<observable_info, observable_count> table{{
    {observable::mle, "mle", "1/s", "largest Lyapunov exponent over the recorded revolutions", N::lyapunov,
     T::precision_real, L::diverging, "lambda_max [1/s]", "largest Lyapunov exponent", ""},
    {observable::period, "period", "rev",
     "smallest period p of the recorded sections within the period tolerance; 0 = not periodic", N::sections,
     T::int32, L::categorical, "period [rev]", "period of the Poincare sections", "not periodic"},
    {observable::amplitude, "amplitude", "m", "maximum sqrt(x^2 + y^2) over the recorded revolutions",
     N::nothing, T::precision_real, L::magnitude, "max amplitude [m]", "max amplitude sqrt(x^2+y^2)", ""},
    {observable::max_force, "max_force", "N", "maximum total contact force over the recorded revolutions",
     N::nothing, T::precision_real, L::magnitude, "max contact force [N]", "max contact force", ""},
    {observable::contact_fraction, "contact_fraction", "", "fraction of recorded steps that start in contact",
     N::nothing, T::real64, L::magnitude, "fraction of steps in contact", "contact fraction", ""},
    {observable::flag, "flag", "", "1 where the lane turned non-finite or ran away", N::nothing, T::uint8,
     L::flag, "flag", "non-finite or runaway lanes", "finite"},
}};

}  // namespace

const std::array<observable_info, observable_count>& observable_table() { return table; }

const observable_info& info_of(observable o) { return table[static_cast<std::size_t>(o)]; }

std::string to_string(observable o) { return info_of(o).name; }

std::string observable_names() {
  std::string known;
  for (const auto& i : table) known += (known.empty() ? "" : ", ") + std::string(i.name);
  return known;
}

std::vector<observable> parse_observables(std::string_view list) {
  std::vector<observable> out;
  const std::string known = observable_names();
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const auto comma = std::min(list.find(',', pos), list.size());
    const std::string item(list.substr(pos, comma - pos));
    pos = comma + 1;
    if (item.empty())
      throw input_error(field("observables") + ": empty name in '" + std::string(list) +
                        "' (known: " + known + ")");
    const auto it =
        std::find_if(table.begin(), table.end(), [&](const observable_info& i) { return item == i.name; });
    if (it == table.end())
      throw input_error(field("observables") + ": unknown observable '" + item + "' (known: " + known + ")");
    if (std::find(out.begin(), out.end(), it->id) != out.end())
      throw input_error(field("observables") + ": '" + item + "' is listed twice");
    out.push_back(it->id);
  }
  return out;
}

bool needs_contact_force(observable o) {
  return o == observable::max_force || o == observable::contact_fraction;
}

bool computed(observable o, bool lyapunov, bool sections) {
  switch (info_of(o).needs) {
    case observable_needs::lyapunov:
      return lyapunov;
    case observable_needs::sections:
      return sections;
    case observable_needs::nothing:
      return true;
  }
  return false;
}

npy_dtype npy_type_of(observable o, bool float32) {
  switch (info_of(o).type) {
    case observable_type::precision_real:
      return float32 ? npy_dtype::f4 : npy_dtype::f8;
    case observable_type::real64:
      return npy_dtype::f8;
    case observable_type::int32:
      return npy_dtype::i4;
    case observable_type::uint8:
      return npy_dtype::u1;
  }
  return npy_dtype::f8;
}

}  // namespace rotorsweep
