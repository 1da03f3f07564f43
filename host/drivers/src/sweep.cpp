#include "rotorsweep/sweep.hpp"

#include <string>

#include "rotorsweep/error.hpp"

namespace rotorsweep {

double axis_spec::value(std::int64_t i) const {
  if (count == 1) return from;
  if (i == count - 1) return to;
  return from + (to - from) * static_cast<double>(i) / static_cast<double>(count - 1);
}

std::vector<double> axis_spec::values() const {
  std::vector<double> v(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) v[static_cast<std::size_t>(i)] = value(i);
  return v;
}

axis_spec parse_axis(std::string_view text, int model) {
  const std::string t(text);
  const auto eq = t.find('=');
  if (eq == std::string::npos) throw input_error("sweep '" + t + "': expected NAME=FROM:TO:COUNT");
  axis_spec a;
  a.name = t.substr(0, eq);
  if (!is_sweepable(a.name, model)) {
    std::string known;
    for (const auto& p : param_table(model)) known += (known.empty() ? "" : ", ") + p.name;
    throw input_error("sweep '" + t + "': unknown parameter '" + a.name + "' (sweepable: " + known + ")");
  }
  const std::string rest = t.substr(eq + 1);
  const auto c1 = rest.find(':');
  const auto c2 = c1 == std::string::npos ? std::string::npos : rest.find(':', c1 + 1);
  if (c1 == std::string::npos || c2 == std::string::npos || rest.find(':', c2 + 1) != std::string::npos)
    throw input_error("sweep '" + t + "': expected NAME=FROM:TO:COUNT");
  a.from = parse_double(rest.substr(0, c1), "sweep " + a.name + " FROM");
  a.to = parse_double(rest.substr(c1 + 1, c2 - c1 - 1), "sweep " + a.name + " TO");
  a.count = parse_int(rest.substr(c2 + 1), "sweep " + a.name + " COUNT", 1, 1LL << 40);
  return a;
}

std::vector<model_params> sample_params(const param_set& base, const axis_spec& axis) {
  std::vector<model_params> out;
  const auto vals = axis.values();
  out.reserve(vals.size());
  for (std::size_t i = 0; i < vals.size(); ++i) {
    param_set ps = base;
    set_param(ps, axis.name, vals[i]);
    model_params p = resolve(ps);
    try {
      validate(p);
    } catch (const input_error& e) {
      throw input_error(e.message() + " at " + axis.name + " = " + format_number(vals[i]));
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace rotorsweep
