// CUDA specifics; the backend tests themselves (tests/host/test_backends.cpp) run for CUDA
// automatically when a GPU is present.
#include <gtest/gtest.h>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/kernels/trig.hpp"

namespace rs = rotorsweep;

TEST(cuda, gpus_present_or_skip_saying_why) {
  if (!rs::cuda_built()) GTEST_SKIP() << "built without CUDA (ROTORSWEEP_ENABLE_CUDA=OFF): no CUDA rows ran";
  const auto gpus = rs::cuda_devices();
  if (gpus.empty())
    GTEST_SKIP() << "no CUDA GPU or driver on this machine: the CUDA rows of the backend tests did not run";
  auto be = rs::make_backend(rs::backend_named("cuda"));
  EXPECT_EQ(be->name(), "cuda");
  EXPECT_EQ(be->threads(), static_cast<int>(gpus.size()));
  EXPECT_NE(be->instruction_set().find(gpus[0].name), std::string::npos);
  // auto prefers the GPU.
  EXPECT_EQ(rs::make_backend(rs::backend_named("auto"))->name(), "cuda");
}

TEST(cuda, asking_for_cuda_without_a_gpu_is_an_input_error) {
  if (!rs::cuda_devices().empty())
    GTEST_SKIP() << "a GPU is present; the error path needs a machine without one";
  EXPECT_THROW(rs::make_backend(rs::backend_named("cuda")), rs::input_error);
  EXPECT_NE(rs::make_backend(rs::backend_named("auto"))->name(), "cuda");
}

TEST(cuda, missing_gpu_index_is_an_input_error) {
  if (rs::cuda_devices().empty()) GTEST_SKIP() << "no CUDA GPU on this machine";
  auto o = rs::backend_named("cuda");
  o.gpus = {static_cast<int>(rs::cuda_devices().size())};
  EXPECT_THROW(rs::make_backend(o), rs::input_error);
}

TEST(cuda, a_table_beyond_32_bit_offsets_is_refused_up_front) {
  if (rs::cuda_devices().empty()) GTEST_SKIP() << "no CUDA GPU on this machine";
  auto be = rs::make_backend(rs::backend_named("cuda"));
  // At 2^24 steps: the most blades whose table the build addresses (16 with the batched warps'
  // 32-bit offsets, 2.7e9 values; fewer where the table carries more behind it), and one more.
  const std::int64_t limit = be->max_table_values();
  int fits = 1;
  while (rotorsweep::kernels::table_values(1 << 24, fits + 1) <= limit) ++fits;
  EXPECT_GE(fits, 8);
  EXPECT_NO_THROW(rs::check_table_fits(*be, 1 << 24, fits));
  EXPECT_THROW(rs::check_table_fits(*be, 1 << 24, fits + 1), rs::input_error);
}
