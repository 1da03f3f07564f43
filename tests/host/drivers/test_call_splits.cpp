// Same job, same bits however the work is cut: revolutions split into backend calls of any
// length (thread counts, batch sizes and GPU launches change it) and lanes batched in any
// number give the bits of one call per pass, for every observable and Lyapunov method, on
// every backend.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>

#include "../runtime/backend_fixture.hpp"
#include "cut_backend.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/map.hpp"

namespace rs = rotorsweep;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("rotorsweep_cut_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

rs::map_run_options quiet() {
  rs::map_run_options o;
  o.calibrate = false;
  return o;
}

class call_split_test : public rotorsweep::testing::backend_fixture {};

const rs::lyapunov_method methods[] = {rs::lyapunov_method::twin, rs::lyapunov_method::variational,
                                       rs::lyapunov_method::tangent};

}  // namespace

TEST_P(call_split_test, maps_do_not_depend_on_call_length_or_batch) {
  for (auto prec : {rs::precision::float64, rs::precision::float32})
    for (auto method : methods) {
      if (prec == rs::precision::float32 && method == rs::lyapunov_method::twin) continue;  // refused
      rs::map_spec s;
      s.params = rs::preset("paper");
      s.x = rs::parse_axis("omega=0.3:0.9:7");
      s.y = rs::parse_axis("y0=0.0100000048:0.0100002:4");
      s.integ.steps_per_rev = 128;
      s.integ.transient = 6;
      s.integ.sections = 24;
      s.observables = rs::parse_observables("mle,period,amplitude,max_force,contact_fraction,flag");
      s.lyapunov = {true, method, 1e-9};
      s.start.starts = 2;
      s.prec = prec;
      const std::string tag = GetParam().label + rs::to_string(prec) + rs::to_string(method);
      rotorsweep::testing::cut_backend whole(make(), 1e12, 1 << 20), cut(make(1), 128.0 * 16 * 3, 6);
      const auto a = rs::run_map(s, whole, scratch(tag + "_whole").string(), quiet());
      s.tile_rows = 1;
      const auto b = rs::run_map(s, cut, scratch(tag + "_cut").string(), quiet());
      ASSERT_EQ(a.status, rs::map_status::complete);
      ASSERT_EQ(b.status, rs::map_status::complete);
      SCOPED_TRACE(tag);
      for (const auto& ob : rs::observable_table())
        if (!a.result.values[ob.id].empty()) {
          EXPECT_TRUE(same_bits(a.result.values[ob.id], b.result.values[ob.id])) << ob.name;
        }
      EXPECT_TRUE(same_bits(a.result.spectrum, b.result.spectrum));
      EXPECT_EQ(a.result.attractors, b.result.attractors);
    }
}

TEST_P(call_split_test, sweeps_do_not_depend_on_call_length) {
  for (auto prec : {rs::precision::float64, rs::precision::float32})
    for (auto method : methods) {
      if (prec == rs::precision::float32 && method == rs::lyapunov_method::twin) continue;  // refused
      rs::bifurcation_spec s;
      s.params = rs::preset("paper");
      s.axis = rs::parse_axis("omega=0.3:0.9:9");
      s.integ.steps_per_rev = 128;
      s.integ.transient = 6;
      s.integ.sections = 24;
      s.lyapunov = {true, method, 1e-9};
      s.start.starts = 2;
      s.prec = prec;
      rotorsweep::testing::cut_backend whole(make(), 1e12, 1 << 20), cut(make(1), 128.0 * 8, 6);
      const auto a = rs::run_bifurcation(s, whole), b = rs::run_bifurcation(s, cut);
      SCOPED_TRACE(rs::to_string(prec) + rs::to_string(method));
      for (const auto& ob : rs::observable_table())
        if (!a.values[ob.id].empty()) {
          EXPECT_TRUE(same_bits(a.values[ob.id], b.values[ob.id])) << ob.name;
        }
      EXPECT_TRUE(same_bits(a.sections_data, b.sections_data));
    }
}

INSTANTIATE_TEST_SUITE_P(all, call_split_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);
