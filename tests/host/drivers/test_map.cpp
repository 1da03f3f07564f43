// Maps: pixels against the one-parameter drivers run by hand, continuation rows, stop and
// resume, the folder checks, attractor counting, colour maps and the image layout.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "../runtime/backend_fixture.hpp"
#include "rotorsweep/analysis.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/colormap.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/output_folder.hpp"
#include "rotorsweep/plot.hpp"

namespace rs = rotorsweep;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("rotorsweep_map_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

rs::map_spec small_map(const std::string& x, const std::string& y, int N, int transient, int sections) {
  rs::map_spec s;
  s.params = rs::preset("paper");
  s.x = rs::parse_axis(x);
  s.y = rs::parse_axis(y);
  s.integ.steps_per_rev = N;
  s.integ.transient = transient;
  s.integ.sections = sections;
  s.observables = rs::parse_observables("mle,period,amplitude,max_force,contact_fraction,flag");
  s.lyapunov.enabled = true;
  return s;
}

// Bitwise equality, NaN included.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Every array of two maps, to the bit (NaN included), starts and attractors too.
void expect_same_map(const rs::map_result& a, const rs::map_result& b) {
  EXPECT_TRUE(same_bits(a.values[rs::observable::mle], b.values[rs::observable::mle]));
  EXPECT_EQ(a.values[rs::observable::period], b.values[rs::observable::period]);
  EXPECT_TRUE(same_bits(a.values[rs::observable::amplitude], b.values[rs::observable::amplitude]));
  EXPECT_TRUE(same_bits(a.values[rs::observable::max_force], b.values[rs::observable::max_force]));
  EXPECT_TRUE(
      same_bits(a.values[rs::observable::contact_fraction], b.values[rs::observable::contact_fraction]));
  EXPECT_EQ(a.values[rs::observable::flag], b.values[rs::observable::flag]);
  EXPECT_EQ(a.attractors, b.attractors);
  EXPECT_EQ(a.initial_states, b.initial_states);
}

rs::map_run_options quiet() {
  rs::map_run_options o;
  o.calibrate = false;
  return o;
}

class map_backend_test : public rotorsweep::testing::backend_fixture {};

// The one-parameter sweep of row r of a map (x swept, y set to its r-th value).
rs::bifurcation_spec row_sweep(const rs::map_spec& m, int r) {
  rs::bifurcation_spec b;
  b.params = m.params;
  rs::set_param(b.params, m.y.name, m.y.values()[r]);
  b.axis = m.x;
  b.integ = m.integ;
  return b;
}

}  // namespace

// Every pixel of a map is the lyapunov/bifurcation sweep of its row, to the bit: the map only
// arranges lanes, it never changes what a lane computes.
TEST_P(map_backend_test, pixels_equal_the_sweep_of_their_row) {
  auto be = make();
  auto spec = small_map("omega=0.35:0.8:5", "y0=0.0100000048:0.0100002:3", 256, 20, 60);
  const auto out = rs::run_map(spec, *be, scratch(GetParam().label + "_rows").string(), quiet());
  ASSERT_EQ(out.status, rs::map_status::complete);
  const auto& m = out.result;
  ASSERT_EQ(m.values[rs::observable::mle].size(), 15u);
  const auto yv = spec.y.values();
  int chaotic = 0, periodic = 0;
  for (int r = 0; r < 3; ++r) {
    auto b = row_sweep(spec, r);
    b.lyapunov = {true, rs::lyapunov_method::twin, spec.lyapunov.eps};
    const auto ref = rs::run_bifurcation(b, *be);
    const auto periods = rs::detect_periods(ref.sections_data, ref.sections, ref.samples, 1, spec.period);
    for (int c = 0; c < 5; ++c) {
      const std::size_t i = r * 5 + c;
      EXPECT_EQ(m.values[rs::observable::mle][i], ref.values[rs::observable::mle][c]) << r << "," << c;
      EXPECT_EQ(m.values[rs::observable::amplitude][i], ref.values[rs::observable::amplitude][c]);
      EXPECT_EQ(m.values[rs::observable::max_force][i], ref.values[rs::observable::max_force][c]);
      EXPECT_EQ(m.values[rs::observable::contact_fraction][i],
                ref.values[rs::observable::contact_fraction][c]);
      EXPECT_EQ(m.values[rs::observable::flag][i], ref.values[rs::observable::flag][c]);
      EXPECT_EQ(m.values[rs::observable::period][i], periods[c]) << r << "," << c;
      chaotic += m.values[rs::observable::mle][i] > 0.1;
      periodic += m.values[rs::observable::period][i] > 0;
    }
  }
  EXPECT_GT(chaotic, 0) << "the grid must hold chaotic pixels";
  EXPECT_GT(periodic, 0) << "and periodic ones";
  EXPECT_EQ(m.x_values, spec.x.values());
  EXPECT_EQ(m.y_values, yv);
}

// The observers (contact fraction, largest force, amplitude) run over every recorded
// revolution, however few sections the map keeps: none without period, the last M with it.
TEST_P(map_backend_test, observers_cover_all_recorded_revolutions) {
  auto be = make();
  for (const char* obs : {"amplitude,max_force,contact_fraction", "period,contact_fraction"}) {
    auto spec = small_map("omega=0.6:0.8:3", "y0=0.0100001:0.0100002:2", 256, 20, 40);
    spec.observables = rs::parse_observables(obs);
    spec.lyapunov.enabled = false;
    spec.period_window = 16;  // of the 40 sections
    ASSERT_LT(spec.window(), spec.integ.sections);
    const auto out = rs::run_map(spec, *be, scratch(GetParam().label + "_obs" + obs[0]).string(), quiet());
    ASSERT_EQ(out.status, rs::map_status::complete);
    int touching = 0;
    for (int r = 0; r < 2; ++r) {
      const auto ref = rs::run_bifurcation(row_sweep(spec, r), *be);
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = r * 3 + c;
        EXPECT_EQ(out.result.values[rs::observable::contact_fraction][i],
                  ref.values[rs::observable::contact_fraction][c])
            << obs << " " << r << "," << c;
        EXPECT_EQ(out.result.values[rs::observable::max_force][i], ref.values[rs::observable::max_force][c])
            << obs;
        EXPECT_EQ(out.result.values[rs::observable::amplitude][i], ref.values[rs::observable::amplitude][c])
            << obs;
        touching += ref.values[rs::observable::contact_fraction][c] > 0;
      }
    }
    EXPECT_EQ(touching, 6) << "every pixel of this grid rubs";
  }
}

TEST_P(map_backend_test, continuation_rows_are_bifurcation_chains) {
  auto be = make();
  auto spec = small_map("omega=0.6:0.8:4", "y0=0.01000005:0.0100002:2", 256, 10, 20);
  spec.observables = rs::parse_observables("amplitude,max_force,period");
  spec.lyapunov.enabled = false;
  spec.continuation_x = true;
  const auto out = rs::run_map(spec, *be, scratch(GetParam().label + "_cont").string(), quiet());
  ASSERT_EQ(out.status, rs::map_status::complete);
  for (int r = 0; r < 2; ++r) {
    auto b = row_sweep(spec, r);
    b.continuation = true;
    const auto ref = rs::run_bifurcation(b, *be);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(out.result.values[rs::observable::amplitude][r * 4 + c],
                ref.values[rs::observable::amplitude][c])
          << r << "," << c;
      EXPECT_EQ(out.result.values[rs::observable::max_force][r * 4 + c],
                ref.values[rs::observable::max_force][c]);
    }
  }
}

// Stopped after its first batch and resumed, a map gives exactly the uninterrupted result;
// the second process integrates only the missing tiles.
TEST_P(map_backend_test, stop_and_resume_give_the_uninterrupted_result) {
  auto be = make(1);
  auto spec = small_map("omega=0.3:0.9:40", "y0=0.0100000048:0.0100002:6", 256, 5, 20);
  spec.start.starts = 2;
  spec.tile_rows = 1;
  auto opts = quiet();
  opts.batch_lanes = 160;  // two tiles per batch: three batches
  const auto whole = rs::run_map(spec, *be, scratch(GetParam().label + "_whole").string(), opts);
  ASSERT_EQ(whole.status, rs::map_status::complete);

  const auto dir = scratch(GetParam().label + "_stopped").string();
  std::atomic<bool> stop{false};
  opts.stop = &stop;
  opts.progress = [&](const rs::map_progress& p) {
    if (p.batch_finished) stop = true;
  };
  const auto first = rs::run_map(spec, *be, dir, opts);
  ASSERT_EQ(first.status, rs::map_status::interrupted);
  EXPECT_EQ(first.tiles_done, 2);
  // Without --resume the saved tiles are protected.
  EXPECT_THROW(rs::run_map(spec, *be, dir, quiet()), rs::input_error);
  stop = false;
  opts.progress = {};
  opts.resume = true;
  const auto second = rs::run_map(spec, *be, dir, opts);
  ASSERT_EQ(second.status, rs::map_status::complete);
  EXPECT_EQ(second.tiles_resumed, 2);
  EXPECT_NEAR(second.lane_steps_run, rs::map_lane_steps(spec) * 4 / 6, 1.0);
  expect_same_map(whole.result, second.result);
}

// A saved tile whose bytes changed (one double of its mle column, or its last byte) is not
// reused: the resume recomputes it, says so, and gives the uninterrupted map.
TEST(map, damaged_tiles_are_recomputed_and_named) {
  auto be = rs::make_backend(rs::backend_named("scalar", 1));
  auto spec = small_map("omega=0.3:0.9:8", "y0=0.0100000048:0.0100002:3", 128, 5, 20);
  spec.tile_rows = 1;
  const auto whole = rs::run_map(spec, *be, scratch("damaged_whole").string(), quiet());
  for (const long offset : {80L, -1L}) {
    const auto dir = scratch("damaged" + std::to_string(offset)).string();
    std::atomic<bool> stop{false};
    auto opts = quiet();
    opts.batch_lanes = 8;
    opts.stop = &stop;
    opts.progress = [&](const rs::map_progress& p) {
      if (p.batch_finished && p.tiles_done == 2) stop = true;
    };
    ASSERT_EQ(rs::run_map(spec, *be, dir, opts).status, rs::map_status::interrupted);
    const auto tile = fs::path(dir) / "tiles" / "tile_000000.bin";
    {
      std::fstream f(tile, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(offset < 0 ? long(fs::file_size(tile)) + offset : offset);
      f.put('\x5a');
    }
    std::vector<std::string> said;
    opts.stop = nullptr;
    opts.progress = {};
    opts.resume = true;
    opts.log = [&](const std::string& m) { said.push_back(m); };
    const auto again = rs::run_map(spec, *be, dir, opts);
    ASSERT_EQ(again.status, rs::map_status::complete);
    EXPECT_EQ(again.tiles_damaged, 1);
    EXPECT_EQ(again.tiles_resumed, 1);
    bool named = false;
    for (const auto& m : said) named |= m.find("tile_000000.bin") != std::string::npos;
    EXPECT_TRUE(named);
    expect_same_map(whole.result, again.result);
  }
}

// The lanes of a batch are laid out in patches of rows (map_patch_order): batches of six rows
// (a patch of four and one of two) with two starts per pixel give every array, starts and
// attractors included, to the bit as batches of one row each (the plain row order).
TEST_P(map_backend_test, patch_order_of_the_lanes_changes_no_pixel) {
  auto be = make(1);
  auto spec = small_map("omega=0.3:0.9:7", "y0=0.0100000048:0.0100002:6", 256, 10, 30);
  spec.start.starts = 2;
  auto opts = quiet();
  const auto patched = rs::run_map(spec, *be, scratch(GetParam().label + "_patched").string(), opts);
  ASSERT_EQ(patched.status, rs::map_status::complete);
  spec.tile_rows = 1;
  opts.batch_lanes = 14;  // one row per batch
  const auto rows = rs::run_map(spec, *be, scratch(GetParam().label + "_by_row").string(), opts);
  ASSERT_EQ(rows.status, rs::map_status::complete);
  expect_same_map(patched.result, rows.result);
  const auto& a = patched.result;
  int differ = 0;  // the pixels must differ, or a misplaced one would go unseen
  for (std::size_t i = 1; i < a.values[rs::observable::amplitude].size(); ++i)
    differ += a.values[rs::observable::amplitude][i] != a.values[rs::observable::amplitude][i - 1];
  EXPECT_GT(differ, 30);
}

INSTANTIATE_TEST_SUITE_P(all, map_backend_test, ::testing::ValuesIn(rs::backend_variants()),
                         rotorsweep::testing::variant_label);

TEST(map, resume_checks_the_job_and_the_folder) {
  auto be = rs::make_backend(rs::backend_named("scalar", 1));
  auto spec = small_map("omega=0.3:0.9:4", "y0=0.0100000048:0.0100002:2", 32, 2, 4);
  const auto dir = scratch("job").string();
  auto check = [&](const rs::map_spec& s, const rs::backend& b, bool resume, bool overwrite = false) {
    return rs::check_folder(dir, "map", rs::map_job_json(s, b), {resume, overwrite, true});
  };
  ASSERT_EQ(check(spec, *be, false), rs::folder_state::empty);
  ASSERT_EQ(rs::run_map(spec, *be, dir, quiet()).status, rs::map_status::complete);
  rs::finish_map_dir(dir);
  EXPECT_EQ(check(spec, *be, true), rs::folder_state::complete);
  auto opts = quiet();
  opts.resume = true;
  EXPECT_EQ(rs::run_map(spec, *be, dir, opts).status, rs::map_status::already_complete);
  auto other = spec;
  other.integ.sections = 5;
  try {
    check(other, *be, true);
    FAIL() << "a different job must not resume";
  } catch (const rs::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("sections: was 4, now 5"), std::string::npos) << e.what();
  }
  other = spec;
  other.x.count = 5;
  EXPECT_THROW(check(other, *be, true), rs::input_error);
  auto simd = rs::make_backend(rs::backend_named("simd", 1));
  if (simd->name() == "simd") {
    EXPECT_THROW(check(spec, *simd, true), rs::input_error);
  }
  // A finished map is neither recomputed nor replaced by another job's without overwrite.
  EXPECT_THROW(check(spec, *be, false), rs::input_error);
  EXPECT_THROW(rs::run_map(other, *be, dir, quiet()), rs::input_error);
  auto replace = quiet();
  replace.overwrite = true;
  EXPECT_EQ(rs::run_map(other, *be, dir, replace).status, rs::map_status::complete);
}

TEST(map, spec_errors_are_input_errors) {
  auto s = small_map("omega=0.3:0.9:4", "y0=0.0100000048:0.0100002:2", 32, 2, 4);
  EXPECT_NO_THROW(rs::check_map_spec(s));
  auto t = s;
  t.y = rs::parse_axis("omega=0.1:0.2:3");
  EXPECT_THROW(rs::check_map_spec(t), rs::input_error);
  t = s;
  t.y = rs::parse_axis("R=0.05:0.2:3");  // R <= L for part of the grid
  EXPECT_THROW(rs::check_map_spec(t), rs::input_error);
  t = s;
  t.observables.clear();
  EXPECT_THROW(rs::check_map_spec(t), rs::input_error);
  t = s;
  t.x.count = 1 << 19;
  t.y.count = 1 << 19;  // 2.7e11 pixels: more memory than any machine
  EXPECT_THROW(rs::check_map_spec(t), rs::input_error);
  EXPECT_THROW(rs::parse_observables("mle,chaos"), rs::input_error);
  EXPECT_THROW(rs::parse_observables("mle,mle"), rs::input_error);
  EXPECT_THROW(rs::parse_observables("mle,"), rs::input_error);
  EXPECT_EQ(rs::parse_observables("flag,mle").size(), 2u);
}

TEST(map, lane_steps_count_twins_and_tiles_cover_the_grid) {
  auto s = small_map("omega=0.3:0.9:10", "y0=0.0100000048:0.0100002:7", 100, 10, 20);
  EXPECT_DOUBLE_EQ(rs::map_lane_steps(s), 70.0 * 100 * (10 + 2 * 20));
  s.lyapunov.method = rs::lyapunov_method::variational;
  EXPECT_DOUBLE_EQ(rs::map_lane_steps(s), 70.0 * 100 * (10 + 20));
  s.lyapunov.method = rs::lyapunov_method::tangent;
  EXPECT_DOUBLE_EQ(rs::map_lane_steps(s), 70.0 * 100 * (10 + 20));
  s.tile_rows = 3;
  EXPECT_EQ(s.tile_count(), 3);
  s.tile_rows = 0;
  EXPECT_EQ(s.rows_per_tile(), 1);  // fewer than 16 rows: a tile each
  s.y = rs::parse_axis("y0=0.0100000048:0.0100002:64");
  s.x = rs::parse_axis("omega=0.3:0.9:64");
  EXPECT_EQ(s.tile_count(), 16);  // a small map still saves tiles as it goes
  s.x = rs::parse_axis("omega=0.3:0.9:1024");
  s.y = rs::parse_axis("y0=0.0100000048:0.0100002:1024");
  EXPECT_EQ(s.rows_per_tile(), 4);  // about 4096 pixel-starts a tile
  EXPECT_EQ(s.window(), 20);
  s.integ.sections = 1000;
  EXPECT_EQ(s.window(), 128);
}

TEST(map, identical_starts_find_one_attractor) {
  auto be = rs::make_backend(rs::backend_named("scalar", 0));
  auto spec = small_map("omega=0.35:0.8:4", "y0=0.0100001:0.0100002:2", 128, 30, 64);
  spec.observables = rs::parse_observables("period");
  spec.lyapunov.enabled = false;
  spec.start.starts = 3;
  spec.start.box = std::array<double, 4>{0, 0, 0, 0};
  const auto out = rs::run_map(spec, *be, scratch("same_starts").string(), quiet());
  ASSERT_EQ(out.status, rs::map_status::complete);
  for (auto a : out.result.attractors) EXPECT_EQ(a, 1);
}

TEST(map, attractor_count_from_sections) {
  const auto p = rs::resolve(rs::preset("paper"));
  const double d = p.R - p.L, v = d * p.omega_n();
  const int M = 8;
  // Start 0 and 1: the same period-2 orbit, one revolution apart; start 2 a different one.
  std::vector<double> sec(3 * M * 4);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < M; ++i) {
      const int phase = (i + (k == 1)) % 2;
      const double a = k == 2 ? 0.7 : 0.3;
      double* s = &sec[(k * M + i) * 4];
      s[0] = d * (phase ? a : -a);
      s[1] = d * 0.1;
      s[2] = v * 0.2;
      s[3] = v * (phase ? 0.1 : -0.1);
    }
  std::vector<std::int32_t> per{2, 2, 2};
  std::vector<std::uint8_t> flags{0, 0, 0};
  EXPECT_EQ(rs::count_attractors(sec.data(), M, per.data(), flags.data(), 3, p, 1e-3), 2);
  flags[2] = 1;  // a flagged start is no attractor
  EXPECT_EQ(rs::count_attractors(sec.data(), M, per.data(), flags.data(), 3, p, 1e-3), 1);
  flags = {0, 0, 0};
  per = {2, 1, 2};  // a different period is a different attractor
  EXPECT_EQ(rs::count_attractors(sec.data(), M, per.data(), flags.data(), 3, p, 1e-3), 3);
  // Not periodic: the same cloud (boxes within 10 %) or a displaced one.
  per = {0, 0, 0};
  for (int i = 0; i < M; ++i)
    for (int c = 0; c < 4; ++c) {
      const double u = std::sin(1.7 * i + c), w = std::sin(2.3 * i + 5.0 * c + 1);
      sec[(0 * M + i) * 4 + c] = (c < 2 ? d : v) * u;
      sec[(1 * M + i) * 4 + c] = (c < 2 ? d : v) * u * 1.02;
      sec[(2 * M + i) * 4 + c] = (c < 2 ? d : v) * (0.3 * w + 2.0);
    }
  EXPECT_EQ(rs::count_attractors(sec.data(), M, per.data(), flags.data(), 3, p, 1e-3), 2);
}

TEST(colormap, viridis_cool_warm_and_categories) {
  const auto a = rs::viridis(0), b = rs::viridis(1), m = rs::viridis(0.5);
  // matplotlib's viridis: (68, 1, 84), (33, 145, 140), (253, 231, 37).
  EXPECT_NEAR(a.r, 68, 6);
  EXPECT_NEAR(a.b, 84, 6);
  EXPECT_NEAR(m.g, 145, 6);
  EXPECT_NEAR(m.b, 140, 6);
  EXPECT_NEAR(b.r, 253, 6);
  EXPECT_NEAR(b.g, 231, 6);
  // Lightness rises monotonically (perceptual map).
  double prev = -1;
  for (int i = 0; i <= 20; ++i) {
    const auto c = rs::viridis(i / 20.0);
    const double y = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GT(y, prev) << i;
    prev = y;
  }
  const auto z = rs::cool_warm(0), lo = rs::cool_warm(-1), hi = rs::cool_warm(1);
  EXPECT_EQ(z.r, z.g);
  EXPECT_GT(lo.b, lo.r);
  EXPECT_GT(hi.r, hi.b);
  for (int i = 1; i <= 32; ++i) {
    const auto c = rs::category_colour(i);
    EXPECT_FALSE(c.r == c.g && c.g == c.b) << "no grey category " << i;
    EXPECT_FALSE(c.r > 200 && c.g < 60 && c.b > 200) << "no magenta category " << i;
    for (int j = 1; j < i; ++j) {
      const auto e = rs::category_colour(j);
      EXPECT_FALSE(c.r == e.r && c.g == e.g && c.b == e.b) << i << " vs " << j;
    }
  }
}

TEST(plot, map_image_puts_row_zero_at_the_bottom_and_nan_in_magenta) {
  rs::map_image_spec m;
  m.x = rs::parse_axis("omega=0:1:4");
  m.y = rs::parse_axis("y0=0:1:3");
  m.values = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, NAN};
  m.x_label = "omega";
  m.y_label = "y0";
  m.value_label = "v";
  m.title = "t";
  const auto img = rs::map_image(m);
  // Plot area: 120 px from the left, 46 from the top; 600 / 4 = 150 px per column and
  // 600 / 3 = 200 px per row.
  const auto top_right = img.get(120 + 3 * 150 + 75, 46 + 100);  // row 2, column 3: NaN
  EXPECT_EQ(top_right.r, rs::nan_colour.r);
  EXPECT_EQ(top_right.g, rs::nan_colour.g);
  const auto bottom_left = img.get(120 + 75, 46 + 500);  // row 0, column 0: the smallest value
  const auto v0 = rs::viridis(0);
  EXPECT_EQ(bottom_left.r, v0.r);
  EXPECT_EQ(bottom_left.g, v0.g);
  const auto mid = img.get(120 + 2 * 150 + 75, 46 + 300);  // row 1, column 2: value 6 of 0..10
  const auto v6 = rs::viridis(0.6);
  EXPECT_EQ(mid.g, v6.g);
}

TEST(map, patch_order_is_a_permutation_in_patches_of_rows) {
  for (std::size_t rows : {1u, 3u, 4u, 6u, 9u})
    for (std::size_t cols : {1u, 5u, 8u}) {
      std::vector<int> seen(rows * cols, 0);
      for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c) {
          const std::size_t i = rs::map_patch_order(r, c, rows, cols);
          ASSERT_LT(i, rows * cols);
          ++seen[i];
        }
      for (int n : seen) EXPECT_EQ(n, 1) << rows << "x" << cols;
    }
  // 6 x 8: rows 0-3 column by column, then rows 4-5.
  EXPECT_EQ(rs::map_patch_order(0, 0, 6, 8), 0u);
  EXPECT_EQ(rs::map_patch_order(3, 0, 6, 8), 3u);
  EXPECT_EQ(rs::map_patch_order(0, 1, 6, 8), 4u);
  EXPECT_EQ(rs::map_patch_order(3, 7, 6, 8), 31u);
  EXPECT_EQ(rs::map_patch_order(4, 0, 6, 8), 32u);
  EXPECT_EQ(rs::map_patch_order(5, 0, 6, 8), 33u);
  EXPECT_EQ(rs::map_patch_order(4, 1, 6, 8), 34u);
}

TEST(map, eta_weighs_the_calibration_against_the_observed_rate) {
  // Nothing integrated yet: the calibration alone; nothing known: -1.
  EXPECT_DOUBLE_EQ(rs::map_eta_seconds(1e10, 0, 0, 1e9), 10.0);
  EXPECT_EQ(rs::map_eta_seconds(1e10, 0, 0, 0), -1);
  // No calibration: the observed rate alone.
  EXPECT_DOUBLE_EQ(rs::map_eta_seconds(1e10, 4e9, 2, 0), 5.0);
  // Cheap first rows (observed 2e9/s against a calibration of 1e9/s over the whole grid):
  // at 10 % done the estimate stays near the calibration's 9 s, not the observed 4.5 s...
  const double early = rs::map_eta_seconds(9e9, 1e9, 0.5, 1e9);
  EXPECT_NEAR(early, 9e9 * (0.1 / 2e9 + 0.9 / 1e9), 1e-9);
  EXPECT_GT(early, 8.0);
  // ...and near the end it follows what was observed.
  const double late = rs::map_eta_seconds(1e9, 9e9, 4.5, 1e9);
  EXPECT_NEAR(late, 1e9 * (0.9 / 2e9 + 0.1 / 1e9), 1e-12);
  EXPECT_LT(late, 0.6);
  EXPECT_EQ(rs::map_eta_seconds(0, 1e10, 5, 1e9), 0);
}
