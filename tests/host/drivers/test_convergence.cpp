// The convergence report on numbers whose errors are known, and NPY files read back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rotorsweep/convergence.hpp"
#include "rotorsweep/output.hpp"

namespace rs = rotorsweep;

TEST(convergence, a_fourth_order_quantity_gives_order_four_and_its_true_error) {
  // q_N = q + C N^-4 for three samples of two numbers each (sizes 2 and 5), N = 100, 200, 400.
  rs::convergence_runs r;
  r.per_sample = 2;
  r.group_of = {0, 1};
  const double exact[3][2] = {{2.0, 5.0}, {-2.0, 1.0}, {1.0, -5.0}};
  for (int n : {100, 200, 400}) {
    auto& v = n == 100 ? r.coarse : n == 200 ? r.mid : r.fine;
    for (auto& s : exact)
      for (double q : s) v.push_back(q + 3e4 * std::pow(n, -4.0));
  }
  r.kinds.assign(3, rs::sample_kind::regular);
  const auto rep = rs::assess_convergence(r);
  ASSERT_EQ(rep.regular, 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rep.order[i], 4.0, 1e-6);
    // The 4N run's true error, relative to the sample's size in that group.
    double truth = 0;
    for (int k = 0; k < 2; ++k)
      truth = std::max(truth, 3e4 * std::pow(400, -4.0) / std::fabs(r.fine[2 * i + k]));
    EXPECT_NEAR(rep.error[i], truth, 1e-3 * truth) << i;
  }
  EXPECT_NEAR(rep.median_order, 4.0, 1e-6);
}

TEST(convergence, irregular_and_flagged_samples_are_kept_apart) {
  rs::convergence_runs r;
  r.relative = false;
  r.coarse = {1.0, 0.3, 2.0, 7.0};
  r.mid = {1.0 + 1e-3, 0.9, 2.0, NAN};
  r.fine = {1.0 + 1e-3 + 2.5e-4, 0.1, 2.0, 7.0};
  r.kinds = {rs::sample_kind::regular, rs::sample_kind::irregular, rs::sample_kind::regular,
             rs::sample_kind::regular};
  const auto rep = rs::assess_convergence(r);
  EXPECT_EQ(rep.regular, 2u);
  EXPECT_EQ(rep.irregular, 1u);
  EXPECT_EQ(rep.flagged, 1u);  // a NaN in one run
  EXPECT_EQ(rep.kinds[3], rs::sample_kind::flagged);
  EXPECT_NEAR(rep.order[0], 2.0, 1e-9);
  EXPECT_NEAR(rep.error[0], 2.5e-4 / 3, 1e-12);
  EXPECT_EQ(rep.error[2], 0.0) << "identical runs: exact to rounding";
  EXPECT_NEAR(rep.irregular_max_error, 0.8, 1e-12) << "irregular: the plain 2N-4N difference";
  r.fine.pop_back();
  EXPECT_THROW(rs::assess_convergence(r), std::invalid_argument);
}

TEST(convergence, npy_files_read_back_as_written) {
  const auto dir = std::filesystem::temp_directory_path() / "rotorsweep_npy_read";
  std::filesystem::create_directories(dir);
  const std::vector<double> real{1.5, -2.25, 3.0, 4.0, 5.0, 6.0}, whole{1, 2, 3, 4, 5, 255};
  for (auto t : {rs::npy_dtype::f8, rs::npy_dtype::f4, rs::npy_dtype::i4, rs::npy_dtype::u1}) {
    const auto& v = (t == rs::npy_dtype::f8 || t == rs::npy_dtype::f4) ? real : whole;
    rs::write_npy(dir / "a.npy", v, {2, 3}, t);
    const auto a = rs::read_npy(dir / "a.npy");
    EXPECT_EQ(a.shape, (std::vector<std::int64_t>{2, 3}));
    EXPECT_EQ(a.data, v);
  }
  rs::write_file_atomic(dir / "b.npy", "not numpy");
  EXPECT_THROW(rs::read_npy(dir / "b.npy"), std::runtime_error);
  std::filesystem::remove_all(dir);
}
