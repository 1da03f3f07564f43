// Basin maps: axes that are initial-state components, attractor ids matched across the map,
// the same ids for any tile size or backend, and a map of a plain model checked pixel by pixel
// against its own one-pixel runs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/models.hpp"

namespace rs = rotorsweep;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("rotorsweep_basin_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The double-well Duffing oscillator at gamma = 0.2: a period-1 orbit in each well.
rs::map_spec duffing_basins(int n) {
  rs::map_spec s;
  s.params = rs::model_preset("duffing");
  rs::set_param(s.params, "gamma", 0.2);
  const int model = s.params.base.model;
  s.x = rs::parse_axis("state.x=-2:2:" + std::to_string(n), model);
  s.y = rs::parse_axis("state.v=-2:2:" + std::to_string(n), model);
  s.integ.steps_per_rev = 64;
  s.integ.transient = 60;
  s.integ.sections = 64;
  s.start.initial = rs::model_named("duffing").initial;
  s.observables = rs::parse_observables("period,amplitude");
  return s;
}

rs::map_result run(const rs::map_spec& s, rs::backend& be, const std::string& name) {
  const auto dir = scratch(name);
  auto o = rs::run_map(s, be, dir.string(), {});
  EXPECT_EQ(o.status, rs::map_status::complete);
  return o.result;
}

TEST(basins, duffing_has_one_attractor_in_each_well_matched_across_the_map) {
  auto be = rs::make_backend(rs::backend_named("auto"));
  const auto s = duffing_basins(24);
  ASSERT_TRUE(s.basin());
  const auto r = run(s, *be, "duffing");
  ASSERT_EQ(r.basins.size(), 2u);
  ASSERT_EQ(r.attractors.size(), 24u * 24u);
  EXPECT_EQ(r.basins[0].period, 1);
  EXPECT_EQ(r.basins[1].period, 1);
  EXPECT_LT(r.basins[0].point[0] * r.basins[1].point[0], 0.0);  // opposite wells
  EXPECT_EQ(r.basins[0].pixels + r.basins[1].pixels, 24 * 24);
  // Each pixel's id against a one-pixel sweep from its own start: its last section lies on
  // the attractor that the id names.
  rs::bifurcation_spec b;
  b.params = s.params;
  b.integ = s.integ;
  b.integ.sections = 1;
  b.start = s.start;
  b.axis = rs::parse_axis("state.x=0:0:1", s.params.base.model);
  for (int pixel : {0, 5, 100, 287, 300, 411, 575}) {
    const double x = r.x_values[pixel % 24], v = r.y_values[pixel / 24];
    b.axis = rs::parse_axis("state.x=" + rs::format_number(x) + ":" + rs::format_number(x) + ":1",
                            s.params.base.model);
    rs::set_param(b.params, "state.v", v);
    const auto one = rs::run_bifurcation(b, *be);
    const int id = r.attractors[pixel];
    ASSERT_GE(id, 1);
    const auto& a = r.basins[id - 1];
    // One of the period-1 orbit's sections: the point itself (within the tolerance's reach).
    EXPECT_NEAR(one.sections_data[0], a.point[0], 1e-3) << "pixel " << pixel;
    EXPECT_NEAR(one.sections_data[1], a.point[1], 1e-3) << "pixel " << pixel;
  }
}

TEST(basins, ids_do_not_depend_on_tiles_or_backend) {
  auto s = duffing_basins(20);
  auto a_be = rs::make_backend(rs::backend_named("scalar", 1));
  auto b_be = rs::make_backend(rs::backend_named("auto"));
  const auto a = run(s, *a_be, "whole");
  s.tile_rows = 3;
  const auto b = run(s, *b_be, "tiles");
  EXPECT_EQ(a.attractors, b.attractors);
  ASSERT_EQ(a.basins.size(), b.basins.size());
  for (std::size_t k = 0; k < a.basins.size(); ++k) EXPECT_EQ(a.basins[k].pixels, b.basins[k].pixels);
}

TEST(basins, a_basin_map_refuses_starts_and_continuation) {
  auto s = duffing_basins(8);
  s.start.starts = 2;
  EXPECT_THROW(rs::check_map_spec(s), rs::input_error);
  s.start.starts = 1;
  s.continuation_x = true;
  EXPECT_THROW(rs::check_map_spec(s), rs::input_error);
}

}  // namespace
