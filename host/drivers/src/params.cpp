#include "rotorsweep/params.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rotorsweep/error.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep {

namespace {

struct numeric_field {
  const char* name;
  double model_params::*member;
};

const numeric_field base_fields[] = {
    {"omega", &model_params::omega}, {"y0", &model_params::y0},       {"c", &model_params::c},
    {"k", &model_params::k},         {"k1", &model_params::k1},       {"mu", &model_params::mu},
    {"m", &model_params::m},         {"L", &model_params::L},         {"R", &model_params::R},
    {"exp_a", &model_params::exp_a}, {"exp_b", &model_params::exp_b}, {"exp_c", &model_params::exp_c},
    {"exp_d", &model_params::exp_d},
};

const numeric_field* find_base(std::string_view name) {
  for (const auto& f : base_fields)
    if (name == f.name) return &f;
  return nullptr;
}

std::string known_names(int model) {
  std::string s;
  for (const auto& p : param_table(model)) s += (s.empty() ? "" : ", ") + p.name;
  return model == kernels::rotor_model ? s + ", contact, blades" : s;
}

// The index of a plain model's parameter, or -1.
int plain_index(const model_info& m, std::string_view name) {
  for (std::size_t k = 0; k < m.params.size(); ++k)
    if (name == m.params[k].name) return static_cast<int>(k);
  return -1;
}

// The component of a `state.NAME` parameter, or -1.
int state_index(const model_info& m, std::string_view name) {
  if (name.substr(0, 6) != "state.") return -1;
  for (int c = 0; c < m.dim; ++c)
    if (name.substr(6) == m.state[c].name) return c;
  return -1;
}

std::vector<param_info> state_rows(const model_info& m) {
  std::vector<param_info> rows;
  for (int c = 0; c < m.dim; ++c)
    rows.push_back(
        {std::string("state.") + m.state[c].name, m.state[c].unit,
         std::string("initial ") + m.state[c].name + " (an axis of a basin map; default: --initial)", true});
  return rows;
}

}  // namespace

const std::vector<param_info>& param_table() {
  static const std::vector<param_info> table = {
      {"omega", "-", "rotation speed ratio Omega = w / w_n, w_n = sqrt(k/m)", false},
      {"y0", "m", "initial eccentricity of the ring centre along y (inferred default)", false},
      {"c", "N s/m", "external damping (inferred default)", false},
      {"xi", "-", "damping ratio, sets c = xi * 2 sqrt(k m)", true},
      {"k", "N/m", "shaft stiffness", false},
      {"k1", "N/m", "ring spring stiffness (linear contact law)", false},
      {"k1_over_k", "-", "stiffness ratio, sets k1 = ratio * k", true},
      {"mu", "-", "Coulomb friction coefficient at the blade tips", false},
      {"m", "kg", "rotor mass", false},
      {"L", "m", "blade length", false},
      {"R", "m", "ring radius", false},
      {"delta", "m", "clearance, sets R = L + delta", true},
      {"exp_a", "N", "exponential law coefficient a", false},
      {"exp_b", "1/m", "exponential law exponent b", false},
      {"exp_c", "N", "exponential law coefficient c' (not the damping)", false},
      {"exp_d", "1/m", "exponential law exponent d", false},
  };
  return table;
}

const std::vector<param_info>& param_table(int model) {
  static const std::vector<std::vector<param_info>> tables = [] {
    std::vector<std::vector<param_info>> t;
    for (const auto& m : model_table()) {
      std::vector<param_info> rows;
      if (m.plain())
        for (const auto& p : m.params) rows.push_back({p.name, p.unit, p.meaning, false});
      else
        rows = param_table();
      for (auto& r : state_rows(m)) rows.push_back(std::move(r));
      t.push_back(std::move(rows));
    }
    return t;
  }();
  return tables.at(static_cast<std::size_t>(model));
}

bool is_sweepable(std::string_view name, int model) {
  for (const auto& p : param_table(model))
    if (p.name == name) return true;
  return false;
}

param_set model_preset(std::string_view model) {
  const auto& m = model_named(model);
  param_set ps;
  if (m.plain()) ps.base = default_params(m);
  return ps;
}

param_set preset(std::string_view name) {
  if (name == "paper") return param_set{};
  if (name == "paper-exp") {
    param_set ps;
    ps.base.contact = contact_law::exp;
    return ps;
  }
  throw input_error("unknown preset '" + std::string(name) + "' (known: paper, paper-exp)");
}

std::vector<std::string> preset_names() { return {"paper", "paper-exp"}; }

void set_param(param_set& ps, std::string_view name, double value) {
  if (!std::isfinite(value))
    throw input_error("parameter " + std::string(name) + " must be finite, got " + format_number(value));
  const auto& m = model_of(ps.base);
  if (const int c = state_index(m, name); c >= 0) {
    ps.base.initial[c] = value;
  } else if (m.plain()) {
    const int k = plain_index(m, name);
    if (k < 0)
      throw input_error("unknown parameter '" + std::string(name) + "' of model " + m.name +
                        " (known: " + known_names(m.id) + ")");
    ps.base.values[k] = value;
  } else if (name == "xi") {
    ps.xi = value;
  } else if (name == "k1_over_k") {
    ps.k1_over_k = value;
  } else if (name == "delta") {
    ps.delta = value;
  } else if (const auto* f = find_base(name)) {
    ps.base.*(f->member) = value;
    if (name == "c") ps.xi.reset();
    if (name == "k1") ps.k1_over_k.reset();
    if (name == "R") ps.delta.reset();
  } else {
    throw input_error("unknown parameter '" + std::string(name) + "' (known: " + known_names(0) + ")");
  }
}

void set_param_text(param_set& ps, std::string_view name, std::string_view value) {
  const int model = ps.base.model;
  if (model != kernels::rotor_model) {
    if (!is_sweepable(name, model))
      throw input_error("unknown parameter '" + std::string(name) + "' of model " + model_of(model).name +
                        " (known: " + known_names(model) + ")");
    set_param(ps, name, parse_double(value, name));
  } else if (name == "contact") {
    ps.base.contact = parse_contact_law(value);
  } else if (name == "blades") {
    ps.base.blades = static_cast<int>(parse_int(value, "blades", 1, 64));
  } else {
    if (!is_sweepable(name))
      throw input_error("unknown parameter '" + std::string(name) + "' (known: " + known_names(0) + ")");
    set_param(ps, name, parse_double(value, name));
  }
}

void apply_assignment(param_set& ps, std::string_view a) {
  const auto eq = a.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw input_error("expected NAME=VALUE, got '" + std::string(a) + "'");
  set_param_text(ps, a.substr(0, eq), a.substr(eq + 1));
}

double get_param(const model_params& p, std::string_view name) {
  const auto& m = model_of(p);
  if (const int c = state_index(m, name); c >= 0) return p.initial[c];
  if (m.plain()) {
    const int k = plain_index(m, name);
    if (k < 0) throw input_error("unknown parameter '" + std::string(name) + "' of model " + m.name);
    return p.values[k];
  }
  if (name == "xi") return p.c / (2.0 * std::sqrt(p.k * p.m));
  if (name == "k1_over_k") return p.k1 / p.k;
  if (name == "delta") return p.R - p.L;
  if (const auto* f = find_base(name)) return p.*(f->member);
  throw input_error("unknown parameter '" + std::string(name) + "'");
}

model_params resolve(const param_set& ps) {
  model_params p = ps.base;
  if (ps.delta) p.R = p.L + *ps.delta;
  if (ps.k1_over_k) p.k1 = *ps.k1_over_k * p.k;
  if (ps.xi) p.c = *ps.xi * 2.0 * std::sqrt(p.k * p.m);
  return p;
}

void validate(const model_params& p) {
  if (p.model != kernels::rotor_model) {
    const auto& m = model_of(p);
    for (std::size_t k = 0; k < m.params.size(); ++k)
      if (!std::isfinite(p.values[k]))
        throw input_error(std::string("parameter ") + m.params[k].name + " must be finite");
    if (const std::string why = m.check(p.values.data()); !why.empty()) throw input_error(why);
    const double t = m.section_time(p.values.data());
    if (!(t > 0) || !std::isfinite(t))
      throw input_error("the time between sections must be finite and > 0, got " + format_number(t));
    return;
  }
  for (const auto& f : base_fields)
    if (!std::isfinite(p.*(f.member)))
      throw input_error(std::string("parameter ") + f.name + " must be finite");
  // Messages are built only for a failing check: validate runs once per pixel of a map.
  auto need = [](bool ok, auto&& msg) {
    if (!ok) throw input_error(msg());
  };
  need(p.m > 0, [&] { return "m must be > 0 (got " + format_number(p.m) + ")"; });
  need(p.k > 0, [&] { return "k must be > 0: it sets w_n = sqrt(k/m) (got " + format_number(p.k) + ")"; });
  need(p.omega > 0, [&] { return "omega must be > 0 (got " + format_number(p.omega) + ")"; });
  need(p.L > 0, [&] { return "L must be > 0 (got " + format_number(p.L) + ")"; });
  need(p.R > p.L, [&] {
    return "R must be greater than L (R = " + format_number(p.R) + ", L = " + format_number(p.L) + ")";
  });
  need(p.k1 >= 0, [&] { return "k1 must be >= 0 (got " + format_number(p.k1) + ")"; });
  need(p.mu >= 0, [&] { return "mu must be >= 0 (got " + format_number(p.mu) + ")"; });
  need(p.blades >= 1 && p.blades <= 64, [] { return std::string("blades must be in 1..64"); });
}

std::string to_string(contact_law law) {
  switch (law) {
    case contact_law::linear:
      return "linear";
    case contact_law::exp:
      return "exp";
    case contact_law::exp0:
      return "exp0";
  }
  return "?";
}

contact_law parse_contact_law(std::string_view t) {
  if (t == "linear") return contact_law::linear;
  if (t == "exp") return contact_law::exp;
  if (t == "exp0") return contact_law::exp0;
  throw input_error("unknown contact law '" + std::string(t) + "' (known: linear, exp, exp0)");
}

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

double parse_double(std::string_view text, std::string_view what) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size())
    throw input_error(std::string(what) + ": expected a number, got '" + s + "'");
  if (!std::isfinite(v)) throw input_error(std::string(what) + " must be finite, got '" + s + "'");
  return v;
}

long long parse_int(std::string_view text, std::string_view what, long long lo, long long hi) {
  long long v = 0;
  const auto* b = text.data();
  const auto* e = text.data() + text.size();
  const auto r = std::from_chars(b, e, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != e)
    throw input_error(std::string(what) + ": expected an integer, got '" + std::string(text) + "'");
  if (v < lo || v > hi)
    throw input_error(std::string(what) + " must be in " + std::to_string(lo) + ".." + std::to_string(hi) +
                      ", got " + std::to_string(v));
  return v;
}

}  // namespace rotorsweep
