// A sweep's parts: a stopped sweep resumed from its saved parts gives the uninterrupted
// result to the bit; a damaged part is named and recomputed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cut_backend.hpp"
#include "rotorsweep/backend.hpp"
#include "rotorsweep/bifurcation.hpp"

namespace rs = rotorsweep;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("rotorsweep_parts_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

rs::bifurcation_spec spec_of(bool continuation) {
  rs::bifurcation_spec s;
  s.params = rs::preset("paper");
  s.axis = rs::parse_axis("omega=0.3:0.9:40");
  s.integ.steps_per_rev = 128;
  s.integ.transient = 10;
  s.integ.sections = 12;
  s.start.starts = 2;
  s.continuation = continuation;
  s.lyapunov = {true, rs::lyapunov_method::twin, 1e-9};
  return s;
}

}  // namespace

TEST(sweep_parts, a_stopped_sweep_resumes_to_the_same_bits_and_damaged_parts_are_recomputed) {
  // Batches of a few parts, so that a stop finds some saved.
  auto be = std::make_unique<rotorsweep::testing::cut_backend>(
      rs::make_backend(rs::backend_named("scalar", 1)), 1e12, 8);
  for (bool continuation : {false, true}) {
    SCOPED_TRACE(continuation ? "continuation" : "independent");
    const auto s = spec_of(continuation);
    const auto whole = rs::run_bifurcation(s, *be);
    const auto dir = scratch(continuation ? "chain" : "independent");
    std::atomic<bool> stop{false};
    rs::sweep_run_options opts;
    opts.dir = dir.string();
    opts.stop = &stop;
    rs::sweep_outcome first;
    int calls = 0;
    rs::run_bifurcation(
        s, *be, [&](double, double) { stop = ++calls >= 6; }, opts, &first);
    ASSERT_FALSE(first.complete);
    const auto part0 = dir / "parts" / "part_000000.bin";
    ASSERT_TRUE(fs::exists(part0));
    {
      std::fstream f(part0, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(100);
      f.put('\x5a');
    }
    stop = false;
    opts.resume = true;
    std::vector<std::string> said;
    opts.log = [&](const std::string& m) { said.push_back(m); };
    rs::sweep_outcome second;
    const auto resumed = rs::run_bifurcation(s, *be, {}, opts, &second);
    ASSERT_TRUE(second.complete);
    EXPECT_EQ(second.parts_damaged, 1);
    ASSERT_EQ(said.size(), 1u);
    EXPECT_NE(said[0].find("part_000000.bin"), std::string::npos) << said[0];
    // A damaged first part restarts a chain from its beginning.
    if (continuation) {
      EXPECT_EQ(second.parts_resumed, 0);
    }
    EXPECT_TRUE(same_bits(whole.sections_data, resumed.sections_data));
    for (const auto& o : rs::observable_table())
      if (whole.values.has(o.id)) {
        EXPECT_TRUE(same_bits(whole.values[o.id], resumed.values[o.id])) << o.name;
      }
    EXPECT_TRUE(same_bits(whole.initial_states, resumed.initial_states));
    // The lane-steps this process ran: all of them uninterrupted, fewer when parts were reused.
    EXPECT_NEAR(whole.lane_steps_run, whole.lane_steps, 1e-9 * whole.lane_steps);
    if (second.parts_resumed > 0) {
      EXPECT_LT(resumed.lane_steps_run, resumed.lane_steps);
    }
  }
}
