// A job's identity: the settings that change its bytes, for the manifests of sweeps and maps.
#include "job_identity.hpp"

#include <cmath>
#include <cstdio>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep {

namespace detail {

std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

nlohmann::ordered_json axis_json(const axis_spec& a) {
  return {{"name", a.name}, {"from", number_text(a.from)}, {"to", number_text(a.to)}, {"count", a.count}};
}

nlohmann::ordered_json params_identity(const param_set& s) {
  nlohmann::ordered_json p;
  const auto& m = model_of(s.base);
  for (int c = 0; c < m.dim; ++c)
    if (std::isfinite(s.base.initial[c]))
      p[std::string("state.") + m.state[c].name] = number_text(s.base.initial[c]);
  if (m.plain()) {
    p["model"] = m.name;
    for (const auto& info : param_table(m.id))
      if (!info.derived) p[info.name] = number_text(get_param(s.base, info.name));
    return p;
  }
  for (const auto& info : param_table())
    if (!info.derived) p[info.name] = number_text(get_param(s.base, info.name));
  p["contact"] = to_string(s.base.contact);
  p["blades"] = s.base.blades;
  if (s.xi) p["pinned_xi"] = number_text(*s.xi);
  if (s.k1_over_k) p["pinned_k1_over_k"] = number_text(*s.k1_over_k);
  if (s.delta) p["pinned_delta"] = number_text(*s.delta);
  return p;
}

nlohmann::ordered_json starts_identity(const start_settings& s) {
  nlohmann::ordered_json st;
  st["count"] = s.starts;
  st["initial"] = nlohmann::ordered_json::array();
  for (double v : s.initial) st["initial"].push_back(number_text(v));
  if (s.box) {
    st["box"] = nlohmann::ordered_json::array();
    for (double v : *s.box) st["box"].push_back(number_text(v));
  } else {
    st["box"] = "default";
  }
  st["seed"] = s.seed;
  return st;
}

}  // namespace detail

std::string sweep_job_json(const bifurcation_spec& s, const backend& be) {
  using detail::number_text;
  nlohmann::ordered_json j;
  j["parameters"] = detail::params_identity(s.params);
  j["axis"] = detail::axis_json(s.axis);
  j["steps_per_rev"] = s.integ.steps_per_rev;
  j["contact_steps"] = to_string(s.integ.contact_steps);
  j["transient"] = s.integ.transient;
  j["sections"] = s.integ.sections;
  j["starts"] = detail::starts_identity(s.start);
  j["continuation"] = s.continuation;
  j["precision"] = to_string(s.prec);
  j["keep_sections"] = s.keep_sections;
  if (s.lyapunov.enabled)
    j["lyapunov"] = {{"method", to_string(s.lyapunov.method)}, {"eps", number_text(s.lyapunov.eps)}};
  j["periods"] = {{"tol", number_text(s.period.tol)}, {"max_period", s.period.max_period}};
  j["backend"] = be.result_identity();
  return j.dump(2);
}

}  // namespace rotorsweep
