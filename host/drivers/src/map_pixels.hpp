// What a map lane's outcome puts in its tile: the period and basin signature of its last
// sections, its observables, and the attractors among a pixel's starts. Internal to host/.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "adaptive_pass.hpp"
#include "map_parts.hpp"
#include "rotorsweep/analysis.hpp"

namespace rotorsweep::detail {

// The period and basin signature of a lane's last sections (adaptive_pass.hpp's summary).
inline void summarise(const map_spec& s, const layout& L, lane_outcome& o, const double* window,
                      const model_params& p) {
  if (!L.period) return;
  const int M = s.window();
  o.period = o.v[int(observable::flag)] != 0 ? 0 : detect_period(window, M, p, s.period);
  if (L.basin) basin_signature(window, M, o.period, p, o.signature.data());
}

// Lane `lane` of a full-length pass as the adaptive pool reports its lanes (buf: scratch).
template <class T>
const lane_outcome* outcome_of(const map_spec& s, const layout& L, const ensemble<T>& e, std::size_t lane,
                               const model_params& p, lane_outcome& o, std::vector<double>& buf) {
  o.v = observables_of(e, lane, map_lyapunov(s), s.integ.sections, p, &o.spectrum);
  if (L.period) {
    const T* src = e.section_data.data() + lane * std::size_t(e.sections) * 4;
    buf.assign(src, src + std::size_t(s.window()) * 4);
    summarise(s, L, o, buf.data(), p);
    if (L.attractors) o.window = buf;
  }
  return &o;
}

inline void gather(const layout& L, const lane_outcome& v, tile_data& d, std::size_t out) {
  for (const auto& o : observable_table())
    if (o.id != observable::period && L.computes(o.id)) d.values[o.id][out] = v.v[int(o.id)];
  if (L.spectrum) std::copy(v.spectrum.begin(), v.spectrum.end(), d.spectrum.begin() + out * 4);
  if (L.period) d.values[observable::period][out] = v.period;
  if (L.basin)
    std::copy(v.signature.begin(), v.signature.end(), d.signature.begin() + out * signature_values);
}

// The K starts of a pixel, their outcomes (windows kept) in starts[0..K).
inline void attractors_of(const map_spec& s, const lane_outcome* const* starts, tile_data& d,
                          std::size_t pixel, const model_params& p) {
  const int K = s.start.starts, M = s.window();
  std::vector<double> sec(std::size_t(K) * M * 4);
  for (int k = 0; k < K; ++k)
    std::copy(starts[k]->window.begin(), starts[k]->window.end(), sec.begin() + k * M * 4);
  std::vector<std::int32_t> periods(std::size_t(K), 0);
  std::vector<std::uint8_t> flags(std::size_t(K), 0);
  for (std::size_t k = 0; k < std::size_t(K); ++k) {
    periods[k] = static_cast<std::int32_t>(d.values[observable::period][pixel * K + k]);
    flags[k] = static_cast<std::uint8_t>(d.values[observable::flag][pixel * K + k]);
  }
  d.attractors[pixel] = count_attractors(sec.data(), M, periods.data(), flags.data(), K, p, s.attractor_tol);
}

}  // namespace rotorsweep::detail
