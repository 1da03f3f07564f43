// CUDA specifics; the backend tests themselves (tests/host/test_backends.cpp) run for CUDA
// automatically when a GPU is present.
#include <gtest/gtest.h>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"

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
  EXPECT_NO_THROW(rs::check_table_fits(*be, 1 << 24, 16));                // 2.7e9 values
  EXPECT_THROW(rs::check_table_fits(*be, 1 << 24, 32), rs::input_error);  // 5.3e9
}
