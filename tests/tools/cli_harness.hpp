// Runs the rotorsweep binary for the CLI tests: exit codes and stderr, signals at chosen
// moments, output folders compared byte for byte.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace cli_harness {

namespace fs = std::filesystem;

struct result {
  int code;
  std::string out, err;
};

inline fs::path work() {
  fs::path d = fs::path(ROTORSWEEP_TEST_DIR) / std::to_string(::getpid());
  fs::create_directories(d);
  return d;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline result run(const std::string& args) {
  const auto err = work() / "stderr.txt";
  const std::string cmd = std::string(ROTORSWEEP_BIN) + " " + args + " 2>" + err.string();
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, slurp(err)};
}

inline int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Each (what, arguments) case is answered by one error line and exit 2, and its output
// folder (DIR = prefix + case number) is never created.
inline void expect_refused(const std::vector<std::pair<std::string, std::string>>& cases,
                           const std::string& prefix) {
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [what, args] = cases[i];
    const auto dir = work() / (prefix + std::to_string(i));
    const auto r = run(args + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << what << ": " << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << what;
    EXPECT_FALSE(fs::exists(dir)) << what << ": created the output folder before failing";
  }
}

// Runs the CLI and sends `sig` once `due(seconds since the start)` says so, if it is still
// running. Returns the exit code (128 + signal when a signal ended it) and whether the signal
// was sent.
inline std::pair<int, bool> run_and_signal_when(const std::string& args,
                                                const std::function<bool(double)>& due, int sig,
                                                std::string* err_text = nullptr) {
  const auto err = work() / "signal_stderr.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + std::string(ROTORSWEEP_BIN) + " " + args + " 2>" + err.string() + " >/dev/null";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  bool sent = false;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (!sent && due(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())) {
      ::kill(pid, sig);
      sent = true;
    }
    ::usleep(2000);
  }
  if (err_text) *err_text = slurp(err);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, sent};
}

// The same, the signal sent after `delay_s`.
inline std::pair<int, bool> run_and_signal(const std::string& args, double delay_s, int sig,
                                           std::string* err_text = nullptr) {
  return run_and_signal_when(
      args, [delay_s](double t) { return t >= delay_s; }, sig, err_text);
}

inline int saved_tiles(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "tiles", ec)) n += e.path().extension() == ".bin";
  return n;
}

// Every file of `a` except meta.json and the job manifest (times, command line and tile
// layout differ) is in `b`, byte for byte, and `b` holds nothing else.
inline void expect_same_outputs(const fs::path& a, const fs::path& b, int at_least = 10) {
  int compared = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    const auto name = e.path().filename().string();
    if (name == "meta.json" || name == "job.json") continue;
    ASSERT_TRUE(fs::exists(b / name)) << name;
    EXPECT_TRUE(slurp(e.path()) == slurp(b / name)) << name << " differs";
    ++compared;
  }
  for (const auto& e : fs::directory_iterator(b))
    EXPECT_TRUE(fs::exists(a / e.path().filename())) << "extra " << e.path();
  EXPECT_GE(compared, at_least);
}

}  // namespace cli_harness
