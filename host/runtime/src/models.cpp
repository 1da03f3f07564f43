#include "rotorsweep/models.hpp"

#include "rotorsweep/error.hpp"
#include "rotorsweep/kernels/models/model_list.hpp"

namespace rotorsweep {

namespace {

template <class M>
model_info info_of(int id) {
  model_info m;
  m.id = id;
  m.name = M::name;
  m.title = M::title;
  m.dim = M::dim;
  m.params.assign(std::begin(M::params), std::end(M::params));
  m.state.assign(std::begin(M::state), std::end(M::state));
  for (int c = 0; c < M::dim; ++c) m.initial[c] = M::initial[c];
  m.has_force = kernels::has_force<M>;
  m.section_time = &M::section_time;
  m.check = &M::check;
  m.runaway_radius = &kernels::plain_runaway_radius<M>;
  if constexpr (requires { M::bench; }) m.bench = M::bench;
  static_assert(sizeof(M::params) / sizeof(M::params[0]) <= kernels::max_plain_params,
                "a plain model has at most max_plain_params parameters");
  static_assert(sizeof(M::state) / sizeof(M::state[0]) == M::dim, "one state entry per component");
  return m;
}

std::vector<model_info> make_table() {
  std::vector<model_info> t;
  model_info rotor;
  rotor.name = "rotor";
  rotor.title = "bladed Jeffcott rotor rubbing an outer ring (Thiery & Aidanpaa 2012)";
  rotor.state = {{"x", "m"}, {"y", "m"}, {"vx", "m/s"}, {"vy", "m/s"}};
  t.push_back(rotor);
  kernels::for_each_plain_model([&](auto m, int id) {
    static_assert(kernels::plain_model<decltype(m)>, "a plain model meets kernels/core/plain_model.hpp");
    t.push_back(info_of<decltype(m)>(id));
  });
  return t;
}

}  // namespace

const std::vector<model_info>& model_table() {
  static const std::vector<model_info> table = make_table();
  return table;
}

const model_info& model_of(int id) {
  const auto& t = model_table();
  if (id < 0 || id >= static_cast<int>(t.size()))
    throw std::logic_error("no model of id " + std::to_string(id));
  return t[static_cast<std::size_t>(id)];
}

const model_info& model_named(std::string_view name) {
  for (const auto& m : model_table())
    if (m.name == name) return m;
  throw input_error("unknown model '" + std::string(name) + "' (known: " + model_names() + ")");
}

std::string model_names() {
  std::string s;
  for (const auto& m : model_table()) s += (s.empty() ? "" : ", ") + m.name;
  return s;
}

double section_time(const kernels::model_params& p) {
  if (p.model == kernels::rotor_model) return 6.283185307179586476925286766559005768 / p.spin();
  return model_of(p.model).section_time(p.values.data());
}

double recorded_time(const kernels::model_params& p, int sections) {
  // The rotor's in the order it always had (sections * 2 pi first): the same bits.
  if (p.model == kernels::rotor_model) return sections * 6.283185307179586 / p.spin();
  return sections * section_time(p);
}

kernels::model_params default_params(const model_info& m) {
  kernels::model_params p;
  p.model = m.id;
  for (std::size_t k = 0; k < m.params.size(); ++k) p.values[k] = m.params[k].value;
  return p;
}

}  // namespace rotorsweep
