// `rotorsweep merge SHARD_DIR... --out DIR`: the folders of a map's shards (--shard I/N)
// assembled into the map, the bytes of a one-process run; and the shard helpers the map
// command uses.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "cli.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/output_folder.hpp"

namespace rotorsweep::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

shard_spec parse_shard(const std::string& text, int units) {
  if (text.empty()) return {};
  const auto slash = text.find('/');
  int i = 0, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    std::size_t used = 0;
    i = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument(text);
    n = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw input_error("--shard must be I/N (shard I of N, 1 <= I <= N), got '" + text + "'");
  }
  if (n < 1 || i < 1 || i > n)
    throw input_error("--shard " + text + ": I must be in 1.." + std::to_string(std::max(n, 1)));
  if (n > units)
    throw input_error("--shard " + text + ": the map has " + std::to_string(units) + " tiles, so at most " +
                      std::to_string(units) + " shards (or more tiles: --tile-rows)");
  return {i - 1, n};
}

std::vector<std::string> job_words(const invocation& inv) {
  std::vector<std::string> words(inv.argv + 1, inv.argv + inv.argc);
  words = expand_job(words);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < words.size(); ++k) {
    const auto& w = words[k];
    const std::string name = w.substr(0, w.find('='));
    if (name == "--resume" || name == "--overwrite") continue;
    if (name == "--out" || name == "--shard" || name == "--config") {
      if (w.find('=') == std::string::npos) ++k;  // its value too
      continue;
    }
    out.push_back(w);
  }
  return out;
}

merge_job& merge_request() {
  static merge_job m;
  return m;
}

namespace {

class stand_in final : public backend {
 public:
  explicit stand_in(std::string identity) : identity_(std::move(identity)) {}
  std::string name() const override { return identity_.substr(0, identity_.find('/')); }
  std::string instruction_set() const override {
    const auto slash = identity_.find('/');
    return slash == std::string::npos ? "none" : identity_.substr(slash + 1);
  }
  int threads() const override { return 1; }
  void advance(ensemble<double>&, const trig_table<double>&, const advance_request&) override { refuse(); }
  void advance(ensemble<float>&, const trig_table<float>&, const advance_request&) override { refuse(); }
  std::string result_identity() const override { return identity_; }

 private:
  [[noreturn]] static void refuse() { throw std::logic_error("merge integrates nothing"); }
  std::string identity_;
};

// A shard folder's manifest, with what merge needs checked.
struct shard_folder {
  std::string dir, command;
  json job;  // without its shard
  shard_spec shard;
  std::vector<std::string> words;
  int units = 0;
};

shard_folder read_shard(const std::string& dir) {
  json m;
  try {
    std::ifstream in(fs::path(dir) / manifest_name);
    if (!in) throw input_error(dir + " holds no rotorsweep job (no " + manifest_name + ")");
    m = json::parse(in);
  } catch (const json::exception&) {
    throw input_error(dir + "/" + manifest_name + " is not a rotorsweep manifest");
  }
  shard_folder f{dir, m.value("command", std::string()), m.value("job", json::object()), {}, {}};
  if (!f.job.contains("shard"))
    throw input_error(dir + " is not a shard: its " + f.command + " was not run with --shard I/N");
  const auto text = f.job["shard"].get<std::string>();
  f.job.erase("shard");
  const auto slash = text.find('/');
  f.shard = {std::stoi(text.substr(0, slash)) - 1, std::stoi(text.substr(slash + 1))};
  if (!m.contains("invocation"))
    throw input_error(dir + " (shard " + text + ") is not done: run it again with --resume, then merge");
  f.words = m["invocation"].get<std::vector<std::string>>();
  f.units = m.value("units", 0);
  // Every unit of the shard there (whether intact, the job's scan checks).
  const std::string unit = f.command == "map" ? "tile" : "part";
  std::string lacking;
  int n = 0;
  for (int t = f.shard.index; t < f.units; t += f.shard.count) {
    char name[48];
    std::snprintf(name, sizeof name, "%s_%06d.bin", unit.c_str(), t);
    if (fs::exists(fs::path(dir) / (unit + "s") / name)) continue;
    if (n++ < 8) lacking += (lacking.empty() ? "" : ", ") + std::to_string(t);
  }
  if (n > 0)
    throw input_error(dir + " (shard " + text + ") lacks " + unit + "s " + lacking + (n > 8 ? ", ..." : "") +
                      ": run it again with --resume, then merge");
  return f;
}

// Every shard of one job, each once.
void check_shards(const std::vector<shard_folder>& shards) {
  const auto& a = shards.front();
  std::vector<const shard_folder*> seen(std::size_t(a.shard.count), nullptr);
  for (const auto& f : shards) {
    if (f.command != a.command || f.job != a.job)
      throw input_error(f.dir + " holds a shard of another job than " + a.dir +
                        " (its settings or backend differ); merge the shards of one job");
    if (f.shard.count != a.shard.count)
      throw input_error(f.dir + " is shard " + f.shard.text() + " but " + a.dir + " is " + a.shard.text() +
                        ": shards of one job have one N");
    auto& slot = seen[std::size_t(f.shard.index)];
    if (slot)
      throw input_error("shard " + f.shard.text() + " is given twice: " + slot->dir + " and " + f.dir);
    slot = &f;
  }
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i])
      throw input_error("shard " + std::to_string(i + 1) + "/" + std::to_string(seen.size()) +
                        " is missing: give the folder of every shard");
}

class merge_command final : public command {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* sc =
        app.add_subcommand("merge", "assemble the folders of a job's shards (--shard I/N) into its outputs");
    sc->add_option("shards", dirs_, "the folders of every shard of one map or sweep")->required();
    sc->add_option("--out", out_, "the job's folder: new, empty, or rotorsweep's own of this job")
        ->required();
    sc->add_flag("--overwrite", overwrite_, "replace rotorsweep's own outputs in --out");
    sc->footer(
        "Example:\n"
        "  rotorsweep map --x omega=0.1:1:1024 --y y0=0.01:0.0100002:1024 --shard 1/4 --out part1  (... "
        "4/4)\n"
        "  rotorsweep merge part1 part2 part3 part4 --out map\n"
        "The outputs are the bytes of the map run in one process; the shards' folders stay.");
    return sc;
  }

  int run(const invocation&) override {
    std::vector<shard_folder> shards;
    for (const auto& d : dirs_) shards.push_back(read_shard(d));
    check_shards(shards);
    auto words = shards.front().words;
    if (words.empty() || words.front() != shards.front().command)
      throw input_error(shards.front().dir + ": its manifest names a " + shards.front().command +
                        " but records another command");
    words.insert(words.end(), {"--out", out_});
    if (overwrite_) words.push_back("--overwrite");
    std::string line = "rotorsweep";
    for (const auto& w : shards.front().words) line += " " + w;
    auto& request = merge_request();
    request = {dirs_, shards.front().job.value("backend", std::string("?")),
               line + " (merged from " + std::to_string(shards.size()) + " shards)"};
    struct reset {
      ~reset() { merge_request() = {}; }
    } on_exit;
    note("merge: %zu shards of a %s -> %s\n", shards.size(), shards.front().command.c_str(), out_.c_str());
    return run_command_line(words);
  }

 private:
  std::vector<std::string> dirs_;
  std::string out_;
  bool overwrite_ = false;
};

}  // namespace

std::unique_ptr<backend> recorded_backend(const std::string& identity) {
  return std::make_unique<stand_in>(identity);
}

std::unique_ptr<command> make_merge_command() { return std::make_unique<merge_command>(); }

}  // namespace rotorsweep::cli
