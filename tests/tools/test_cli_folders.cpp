// Output folders: rotorsweep writes only into new, empty or its own folders, never deletes
// or overwrites what it did not write, keeps a folder's files those of its manifest's job,
// and lets one run at a time write a folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_harness.hpp"

using namespace cli_harness;

namespace {

const std::string sweep =
    "bifurcation --sweep omega=0.3:0.6:4 --transient 2 --sections 3 --steps-per-rev 128";
const std::string small_map =
    "map --x omega=0.3:0.9:4 --y y0=0.0100000048:0.0100002:3 --steps-per-rev 128 --transient 2 --sections 8";

fs::path fresh(const std::string& name) {
  const auto d = work() / name;
  fs::remove_all(d);
  return d;
}

void expect_one_error_line(const result& r, const std::string& says) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
}

}  // namespace

TEST(cli_folders, a_folder_of_the_users_is_refused_and_left_as_it_was) {
  for (const std::string& job : {small_map, sweep}) {
    const auto dir = fresh("users");
    fs::create_directories(dir / "tiles");
    std::ofstream(dir / "tiles" / "mine.txt") << "my notes";
    std::ofstream(dir / "meta.json") << "{\"mine\": true}";
    expect_one_error_line(run(job + " --out " + dir.string()), "holds no rotorsweep outputs");
    expect_one_error_line(run(job + " --overwrite --out " + dir.string()), "holds no rotorsweep outputs");
    EXPECT_EQ(slurp(dir / "tiles" / "mine.txt"), "my notes");
    EXPECT_EQ(slurp(dir / "meta.json"), "{\"mine\": true}");
    EXPECT_FALSE(fs::exists(dir / ".rotorsweep.lock")) << "nothing written into a folder of the user's";
  }
}

TEST(cli_folders, its_own_outputs_are_replaced_only_with_overwrite_and_the_users_files_stay) {
  const auto dir = fresh("own");
  ASSERT_EQ(run(sweep + " --out " + dir.string()).code, 0);
  const auto poincare = slurp(dir / "poincare.npy");
  std::ofstream(dir / "notes.txt") << "mine";
  // The same job again, and another job, are refused without --overwrite.
  expect_one_error_line(run(sweep + " --out " + dir.string()), "--overwrite");
  expect_one_error_line(
      run("lyapunov --sweep omega=0.3:0.6:4 --transient 2 --periods 3 --steps-per-rev 128 --out " +
          dir.string()),
      "--overwrite");
  EXPECT_EQ(slurp(dir / "poincare.npy"), poincare);
  // With it, the old outputs go (no poincare.npy beside a lyapunov's meta.json) and the
  // user's file stays.
  const auto r =
      run("lyapunov --sweep omega=0.3:0.6:4 --transient 2 --periods 3 --steps-per-rev 128 "
          "--overwrite --out " +
          dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "poincare.npy"));
  EXPECT_TRUE(fs::exists(dir / "mle.npy"));
  EXPECT_NE(slurp(dir / "meta.json").find("\"command\": \"lyapunov\""), std::string::npos);
  EXPECT_EQ(slurp(dir / "notes.txt"), "mine");
  const auto manifest = slurp(dir / "job.json");
  EXPECT_NE(manifest.find("\"complete\": true"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"mle.npy\""), std::string::npos) << manifest;
  const auto files =
      manifest.substr(manifest.find("\"files\""), manifest.find("\"kept\"") - manifest.find("\"files\""));
  EXPECT_EQ(files.find("notes.txt"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"notes.txt\"", manifest.find("\"kept\"")), std::string::npos) << manifest;
  // and stays through the next replacement too.
  ASSERT_EQ(run(sweep + " --overwrite --out " + dir.string()).code, 0);
  EXPECT_EQ(slurp(dir / "notes.txt"), "mine");
  EXPECT_FALSE(fs::exists(dir / "mle.npy"));
}

// A rerun killed after it began leaves no outputs of the old job beside its own, and no
// meta.json: the folder says it is unfinished, and --overwrite runs it again.
TEST(cli_folders, a_killed_rerun_leaves_nothing_of_the_old_job) {
  const auto dir = fresh("killed-rerun");
  ASSERT_EQ(run(sweep + " --out " + dir.string()).code, 0);
  const std::string longer =
      "bifurcation --sweep omega=0.3:0.6:64 --transient 400 --sections 3 --steps-per-rev 512";
  const auto [code, sent] = run_and_signal_when(
      longer + " --overwrite --out " + dir.string(),
      [&](double) { return slurp(dir / "job.json").find("\"complete\": false") != std::string::npos; },
      SIGKILL);
  ASSERT_TRUE(sent) << "the rerun ended before it could be killed";
  EXPECT_EQ(code, 128 + SIGKILL);
  EXPECT_FALSE(fs::exists(dir / "meta.json"));
  EXPECT_FALSE(fs::exists(dir / "poincare.npy"));
  expect_one_error_line(run(longer + " --out " + dir.string()), "--resume to continue it");
}

// A sweep killed at any moment and resumed writes the bytes of an uninterrupted one, for
// independent samples, a continuation chain and a Lyapunov sweep; Ctrl-C (or SIGTERM) keeps
// the finished parts and exits 130.
TEST(cli_folders, sweeps_killed_and_resumed_give_the_same_bytes) {
  const std::vector<std::string> jobs = {
      "bifurcation --sweep omega=0.3:0.9:96 --transient 300 --sections 20 --steps-per-rev 256 --starts 2",
      "bifurcation --sweep omega=0.3:0.9:48 --transient 60 --sections 20 --steps-per-rev 256 --continuation",
      "lyapunov --sweep omega=0.3:0.9:64 --transient 100 --periods 200 --steps-per-rev 256 --method "
      "variational"};
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    SCOPED_TRACE(jobs[j]);
    const auto ref = fresh("sweep-ref-" + std::to_string(j)),
               dir = fresh("sweep-killed-" + std::to_string(j));
    ASSERT_EQ(run(jobs[j] + " --threads 1 --out " + ref.string()).code, 0);
    auto parts = [&] {
      int n = 0;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir / "parts", ec)) n += e.path().extension() == ".bin";
      return n;
    };
    // SIGKILL once a part is saved, then SIGTERM once another is, then resume.
    const auto [code, sent] = run_and_signal_when(
        jobs[j] + " --threads 1 --out " + dir.string(), [&](double) { return parts() > 0; }, SIGKILL);
    ASSERT_TRUE(sent) << "the sweep ended before a part was saved";
    EXPECT_EQ(code, 128 + SIGKILL);
    EXPECT_FALSE(fs::exists(dir / "meta.json"));
    const int saved = parts();
    std::string err;
    const auto [code2, sent2] = run_and_signal_when(
        jobs[j] + " --threads 1 --resume --out " + dir.string(), [&](double) { return parts() > saved; },
        SIGTERM, &err);
    if (sent2 && code2 != 0) {
      EXPECT_EQ(code2, 130) << err;
      EXPECT_NE(err.find("--resume"), std::string::npos) << err;
    }
    const auto r = run(jobs[j] + " --threads 2 --resume --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(dir / "parts"));
    expect_same_outputs(ref, dir, 5);
  }
}

TEST(cli_folders, a_second_run_on_a_folder_in_use_is_refused) {
  const auto dir = fresh("busy");
  const std::string slow =
      "map --x omega=0.3:0.9:64 --y y0=0.0100000048:0.0100002:32 --steps-per-rev 512 --transient 200 "
      "--sections 400 --threads 1";
  result second{};
  const auto [code, sent] = run_and_signal_when(
      slow + " --out " + dir.string(),
      [&](double) {
        if (!fs::exists(dir / "job.json")) return false;
        second = run(small_map + " --out " + dir.string());
        return true;
      },
      SIGKILL);
  ASSERT_TRUE(sent);
  expect_one_error_line(second, "in use by another rotorsweep run");
  // Once the first is gone, its folder resumes.
  EXPECT_NE(run(slow + " --out " + dir.string()).err.find("--resume"), std::string::npos);
}
