// The files of a map: one array and one image per observable asked for, the axes, the
// attractors and starts with several starts, and meta.json last.
#include <filesystem>

#include "rotorsweep/colormap.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/observables.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/plot.hpp"

namespace rotorsweep {

namespace {

// How an observable's image looks (observables.hpp), at the map's --log.
void apply_look(map_image_spec& m, const observable_info& o, bool log_scale) {
  switch (o.look) {
    case observable_look::magnitude:
      m.scale = log_scale ? map_scale::log : map_scale::linear;
      break;
    case observable_look::diverging:
      m.scale = map_scale::diverging;
      break;
    case observable_look::categorical:
      m.scale = map_scale::categorical;
      m.zero_label = o.zero_label;
      m.always_zero_entry = true;
      break;
    case observable_look::flag:
      m.scale = map_scale::categorical;
      m.zero_colour = rgb{200, 200, 200};
      m.zero_label = o.zero_label;
      m.always_zero_entry = true;
      break;
  }
}

}  // namespace

void write_map_outputs(const std::string& dir, const map_spec& spec, const map_outcome& o, const backend& be,
                       const map_context& ctx) {
  const std::filesystem::path d(dir);
  const auto& r = o.result;
  const bool float32 = spec.prec == precision::float32;
  const int K = r.starts;
  std::vector<std::int64_t> shape{r.ny, r.nx};
  if (K > 1) shape.push_back(K);
  const int dim = model_of(spec.params.base).dim;
  auto with_state = [&] {
    auto s = shape;
    s.push_back(dim);
    return s;
  };
  write_array(d, "x", r.x_values, {r.nx});
  write_array(d, "y", r.y_values, {r.ny});
  const std::size_t pixels = static_cast<std::size_t>(r.nx * r.ny);
  auto start0 = [&](const std::vector<double>& v) {
    std::vector<double> out(pixels);
    for (std::size_t i = 0; i < pixels; ++i) out[i] = v[i * K];
    return out;
  };
  std::vector<std::uint8_t> flag0(pixels);
  for (std::size_t i = 0; i < pixels; ++i)
    flag0[i] = static_cast<std::uint8_t>(r.values[observable::flag][i * K]);
  const std::string grid = spec.x.name + " x " + spec.y.name;
  const std::string of_k = K > 1 ? " (start 0 of " + std::to_string(K) + ")" : "";
  auto image = [&](std::vector<double> values, const std::string& value_label, const std::string& title) {
    map_image_spec m;
    m.values = std::move(values);
    m.flagged = flag0;
    m.x = spec.x;
    m.y = spec.y;
    m.x_label = spec.x.name;
    m.y_label = spec.y.name;
    m.value_label = value_label;
    m.title = title + of_k;
    return m;
  };
  for (auto id : spec.observables) {
    const observable_info& info = info_of(id);
    write_array(d, info.name, r.values[id], shape, npy_type_of(id, float32));
    std::string title = std::string(info.image_title) + " over " + grid;
    if (info.needs == observable_needs::lyapunov) {
      title += " (" + to_string(spec.lyapunov.method) + ", " + std::to_string(spec.integ.sections) + " rev)";
      if (spec.lyapunov.method == lyapunov_method::variational)
        write_array(d, "spectrum", state_columns(r.spectrum, dim), with_state(),
                    float32 ? npy_dtype::f4 : npy_dtype::f8);
    }
    auto m = image(start0(r.values[id]), info.image_label, title);
    apply_look(m, info, ctx.log_scale);
    write_png(d / (std::string(info.name) + ".png"), map_image(m));
  }
  // attractors.npy and its image, one colour per count (K > 1) or per attractor (basins).
  auto attractor_image = [&](const std::string& label, const std::string& title, const char* zero,
                             const char* png) {
    const std::vector<double> a(r.attractors.begin(), r.attractors.end());
    auto m = image(a, label, title);
    m.title = title;
    m.scale = map_scale::categorical;
    m.flagged.clear();
    m.zero_colour = nan_colour;
    m.zero_label = zero;
    write_array(d, "attractors", a, {r.ny, r.nx}, npy_dtype::i4);
    write_png(d / png, map_image(m));
  };
  if (K > 1) {
    write_array(d, "starts", state_columns(r.initial_states, dim), with_state());
    attractor_image("attractors", "distinct attractors among " + std::to_string(K) + " starts over " + grid,
                    "every start flagged", "attractors.png");
  }
  if (spec.basin())
    attractor_image("attractor",
                    "basins of attraction over " + grid + ": " + std::to_string(r.basins.size()) + " attractors",
                    "flagged", "basins.png");
  write_file_atomic(d / "meta.json", map_meta_json(spec, o, be, ctx));
}

}  // namespace rotorsweep
