// rotorsweep converge end to end: the three runs, the report, continuing, and refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_harness.hpp"

using namespace cli_harness;

namespace {
const std::string job = "bifurcation --sweep omega=0.3:0.7:9 --transient 40 --sections 4 --steps-per-rev 256";
}

TEST(cli_converge, runs_three_step_counts_and_reports_order_per_sample) {
  const auto dir = work() / "converge";
  fs::remove_all(dir);
  const auto r = run("converge " + job + " --contact-steps split --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"N256", "N512", "N1024", "order.npy", "error.npy", "kind.npy", "converge.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_TRUE(fs::exists(dir / "N1024" / "poincare.npy"));
  const std::string summary = slurp(dir / "converge.json");
  EXPECT_NE(summary.find("\"complete\": true"), std::string::npos) << summary;
  EXPECT_NE(r.out.find("observed order median"), std::string::npos) << r.out;
  // Split steps converge at fourth order on the periodic samples.
  const auto at = summary.find("\"median_order\": ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GT(std::stod(summary.substr(at + 16)), 3.0) << summary;
  // The same command again continues: every run is found finished.
  const auto again = run("converge " + job + " --contact-steps split --out " + dir.string());
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("nothing to do"), std::string::npos) << again.err;
}

TEST(cli_converge, another_job_a_foreign_folder_and_bad_step_counts_are_refused_before_work) {
  const auto dir = work() / "converge_refused";
  fs::remove_all(dir);
  ASSERT_EQ(run("converge " + job + " --out " + dir.string()).code, 0);
  const auto other = run("converge " + job + " --set c=3 --out " + dir.string());
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("another job"), std::string::npos) << other.err;
  const auto foreign = work() / "converge_foreign";
  fs::remove_all(foreign);
  fs::create_directories(foreign);
  std::ofstream(foreign / "notes.txt") << "mine";
  const auto f = run("converge " + job + " --out " + foreign.string());
  EXPECT_EQ(f.code, 2);
  EXPECT_EQ(slurp(foreign / "notes.txt"), "mine");
  EXPECT_EQ(fs::directory_iterator(foreign) == fs::directory_iterator(), false);
  const auto big = run("converge bifurcation --sweep omega=0.3:0.7:3 --steps-per-rev 8388608 --out " +
                       (work() / "converge_big").string());
  EXPECT_EQ(big.code, 2);
  EXPECT_EQ(lines(big.err), 1) << big.err;
  EXPECT_FALSE(fs::exists(work() / "converge_big"));
  const auto what = run("converge params --out " + (work() / "converge_params").string());
  EXPECT_EQ(what.code, 2);
  EXPECT_NE(what.err.find("bifurcation, lyapunov or map"), std::string::npos) << what.err;
}
