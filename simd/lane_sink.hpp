/// \file
/// Shared by the CPU backends: what happens at a Poincare section for a range of lanes, and
/// splitting lanes over threads. Not a public header for users.
///
/// Internal linkage on purpose: each instruction-set translation unit gets its own copy, so
/// the linker can never hand AVX code to a caller compiled for the baseline.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/kernels/rotor/advance_lane.hpp"
#include "rotorsweep/lane_fields.hpp"

namespace rotorsweep::detail {
namespace {

/// The ensemble's lane storage as the kernels' soa_lanes view.
template <class T>
inline kernels::soa_lanes<T> lanes_of(ensemble<T>& e) {
  kernels::soa_lanes<T> d{};
  kernels::lane_outputs<T> out{};
  for_each_value_field(e, d, [](int, std::vector<T>& host, T*& view, field_use, int) { view = host.data(); });
  for_each_count_field(
      e, d, out, [](int, std::vector<double>& host, double*& view, field_use, int) { view = host.data(); });
  return d;
}

/// The ensemble's outputs as the kernels' lane_outputs view.
template <class T>
inline kernels::lane_outputs<T> outputs_of(ensemble<T>& e, const advance_request& req) {
  return {e.section_data.data(),
          e.contact_steps.data(),
          e.observed_steps.data(),
          e.flag.data(),
          e.sections,
          e.steps_per_rev,
          req.first_rev,
          req.transient};
}

/// Runs body(begin, end) over [0, n) cut into `threads` contiguous ranges whose bounds are
/// multiples of `grain`.
template <class F>
inline void parallel_ranges(std::size_t n, std::size_t grain, int threads, F&& body) {
  const std::size_t groups = (n + grain - 1) / grain;
  const std::size_t t = std::max<std::size_t>(1, std::min<std::size_t>(threads, groups));
  if (t == 1) {
    body(std::size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(t);
  for (std::size_t w = 0; w < t; ++w) {
    const std::size_t b = std::min(n, groups * w / t * grain);
    const std::size_t en = std::min(n, groups * (w + 1) / t * grain);
    pool.emplace_back([&body, b, en] { body(b, en); });
  }
  for (auto& th : pool) th.join();
}

}  // namespace
}  // namespace rotorsweep::detail
