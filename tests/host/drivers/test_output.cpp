#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "rotorsweep/error.hpp"
#include "rotorsweep/image.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/plot.hpp"

namespace rs = rotorsweep;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  auto d = fs::temp_directory_path() / ("rotorsweep-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

TEST(npy, header_is_version_1_padded_and_describes_the_array) {
  const auto h = rs::npy_header(rs::npy_dtype::f8, {5, 100, 4});
  EXPECT_EQ(h.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(h[6], 1);
  EXPECT_EQ(h[7], 0);
  EXPECT_EQ(h.size() % 64, 0u);
  EXPECT_EQ(h.back(), '\n');
  const std::size_t len = std::uint8_t(h[8]) | (std::uint8_t(h[9]) << 8);
  EXPECT_EQ(len + 10, h.size());
  EXPECT_NE(h.find("'descr': '<f8', 'fortran_order': False, 'shape': (5, 100, 4), }"), std::string::npos);
  EXPECT_NE(rs::npy_header(rs::npy_dtype::f4, {7}).find("'shape': (7,)"), std::string::npos);
}

TEST(npy, file_holds_header_then_little_endian_data) {
  const std::vector<double> v{1.5, -2.0, 3.25};
  const auto p = scratch("a.npy");
  rs::write_npy(p, v, {3});
  const auto bytes = slurp(p);
  const auto h = rs::npy_header(rs::npy_dtype::f8, {3});
  ASSERT_EQ(bytes.size(), h.size() + 24);
  double back[3];
  std::memcpy(back, bytes.data() + h.size(), 24);
  EXPECT_EQ(back[2], 3.25);
  rs::write_npy(p, v, {3}, rs::npy_dtype::f4);
  EXPECT_EQ(slurp(p).size(), rs::npy_header(rs::npy_dtype::f4, {3}).size() + 12);
  EXPECT_THROW(rs::write_npy(p, v, {4}), std::logic_error);
}

TEST(atomic_file, uncommitted_writes_leave_nothing_behind) {
  const auto p = scratch("never.bin");
  {
    rs::atomic_file f(p);
    f.stream() << "partial";
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p.string() + ".part"));
  {
    rs::atomic_file f(p);
    f.stream() << "whole";
    f.commit();
  }
  EXPECT_EQ(slurp(p), "whole");
}

TEST(png, writes_a_valid_png_with_text) {
  rs::rgb_image img(64, 32, {255, 255, 255});
  img.text(2, 2, "0.5 Hz", {0, 0, 0});
  bool inked = false;
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 40; ++x) inked |= img.get(x, y).r == 0;
  EXPECT_TRUE(inked);
  const auto p = scratch("t.png");
  rs::write_png(p, img);
  const auto bytes = slurp(p);
  EXPECT_EQ(bytes.substr(0, 8), "\x89PNG\r\n\x1a\n");
}

TEST(plot, nice_ticks_cover_the_range) {
  const auto t = rs::nice_ticks(0.1, 1.0, 10);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), 0.1);
  EXPECT_LE(t.back(), 1.0 + 1e-12);
  EXPECT_NEAR(t[1] - t[0], 0.1, 1e-12);
}

TEST(plot, nice_ticks_of_a_range_a_few_ulps_wide_end) {
  for (const auto& [lo, hi] :
       std::vector<std::pair<double, double>>{{2.0, std::nextafter(std::nextafter(2.0, 3.0), 3.0)},
                                              {0.62, std::nextafter(0.62, 1.0)},
                                              {-1e300, 1e300},
                                              {1e-300, 2e-300},
                                              {5.0, 5.0}}) {
    const auto t = rs::nice_ticks(lo, hi, 8);
    ASSERT_FALSE(t.empty()) << lo;
    EXPECT_LE(t.size(), 1000u) << lo;
    for (double v : t) EXPECT_TRUE(v >= lo && v <= hi * (1 + 1e-9) + 1e-300) << lo << " " << v;
  }
}

TEST(output_dir, unwritable_directories_are_input_errors) {
  EXPECT_THROW(rs::ensure_writable_dir("/proc/rotorsweep-cannot-be-here"), rs::input_error);
  const auto f = scratch("plain-file");
  std::ofstream(f) << "x";
  EXPECT_THROW(rs::ensure_writable_dir(f), rs::input_error);
  EXPECT_THROW(rs::ensure_writable_dir(f / "sub"), rs::input_error);
  EXPECT_NO_THROW(rs::ensure_writable_dir(scratch("newdir") / "nested"));
}
