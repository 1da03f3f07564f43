// CUDA specifics; the backend tests themselves (tests/host/test_backends.cpp) run for CUDA
// automatically when a GPU is present.
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"
#include "rotorsweep/params.hpp"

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

// A chunk that goes through in pipelined pieces (each on its own stream, or two streams
// taking turns, over one buffer; the coefficients left on the device between calls) gives
// the bytes of one piece: every state field, observer, counter and section, in every mode,
// over two calls, with a last piece shorter than the rest. Six revolutions a call, so that
// launches of fewer revolutions (4 + 2, 2 + 2 + 2, six of 1) split each call, the first
// call's split after the transient's end.
template <class T>
void expect_pieces_give_the_bytes_of_one_piece() {
  const int N = 128, revs = 6, transient = 3, lanes = 1000;
  const auto table = rs::trig_table<T>::make(N, 3);
  auto paper = rs::resolve(rs::preset("paper"));
  auto run = [&](rs::gpu_launch_options launch, rs::kernels::lyapunov_mode mode) {
    auto o = rs::backend_named("cuda");
    o.gpu = launch;
    auto be = rs::make_backend(o);
    rs::ensemble<T> e;
    e.resize(lanes, 2 * revs - transient, N);
    for (int i = 0; i < lanes; ++i) {
      auto p = paper;
      p.omega = 0.3 + 0.6 * i / lanes;
      e.set_params(std::size_t(i), p);
      e.set_state(std::size_t(i), {0.002 * (i % 3), 0, 0, 0});
    }
    e.fill_padding();
    if (mode == rs::kernels::lyapunov_mode::twin) e.seed_twins(1e-9);
    if (rs::kernels::tangents_of(mode) > 0) e.seed_tangents();
    be->advance(e, table, {0, revs, transient, mode, 1e-9});
    be->advance(e, table, {revs, revs, transient, mode, 1e-9});
    return e;
  };
  using rs::kernels::lyapunov_mode;
  for (auto mode :
       {lyapunov_mode::none, lyapunov_mode::twin, lyapunov_mode::tangent, lyapunov_mode::variational}) {
    rs::gpu_launch_options whole;
    whole.max_pieces = 0;
    const auto one = run(whole, mode);
    std::vector<rs::gpu_launch_options> settings(5);
    settings[0].piece_lanes = 96;
    settings[1].piece_lanes = 96;
    settings[1].piece_streams = false;
    settings[2].piece_lanes = 128;
    settings[2].launch_revolutions = 1;
    settings[3].piece_lanes = 256;
    settings[3].launch_revolutions = 2;
    settings[4].chunk_lanes = 320;  // chunks in two slots instead of pieces
    for (const auto& launch : settings) {
      const auto pieces = run(launch, mode);
      int touching = 0;
      for (int i = 0; i < lanes; ++i) touching += one.contact_steps[std::size_t(i)] > 0;
      EXPECT_GT(touching, 50) << "mode " << int(mode);
      using E = rs::ensemble<T>;
      const std::pair<const char*, std::vector<T> E::*> fields[] = {{"x", &E::x},
                                                                    {"y", &E::y},
                                                                    {"vx", &E::vx},
                                                                    {"vy", &E::vy},
                                                                    {"max_force_h", &E::max_force_h},
                                                                    {"max_r2", &E::max_r2},
                                                                    {"section_data", &E::section_data},
                                                                    {"tx", &E::tx},
                                                                    {"ty", &E::ty},
                                                                    {"tvx", &E::tvx},
                                                                    {"tvy", &E::tvy}};
      for (const auto& [name, f] : fields) EXPECT_EQ(one.*f, pieces.*f) << name << ", mode " << int(mode);
      const std::pair<const char*, std::vector<double> E::*> counts[] = {
          {"contact_steps", &E::contact_steps},
          {"observed_steps", &E::observed_steps},
          {"log_sum", &E::log_sum}};
      for (const auto& [name, f] : counts) EXPECT_EQ(one.*f, pieces.*f) << name << ", mode " << int(mode);
      EXPECT_EQ(one.flag, pieces.flag) << "mode " << int(mode);
      EXPECT_EQ(one.tangent, pieces.tangent) << "mode " << int(mode);
      EXPECT_EQ(one.log_r, pieces.log_r) << "mode " << int(mode);
    }
  }
}

TEST(cuda, pipelined_pieces_give_the_bytes_of_one_piece) {
  if (rs::cuda_devices().empty()) GTEST_SKIP() << "no CUDA GPU on this machine";
  expect_pieces_give_the_bytes_of_one_piece<double>();
  expect_pieces_give_the_bytes_of_one_piece<float>();
}
