// Output folders: the manifest that makes a folder rotorsweep's own, the checks before a
// run, and the lock that keeps a second run out.
#include "rotorsweep/output_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "rotorsweep/error.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr const char* lock_name = ".rotorsweep.lock";

// The folder's entries, but the lock and ensure_writable_dir's probes.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto name = e.path().filename().string();
    if (name == lock_name || name.rfind(".rotorsweep-write-test.", 0) == 0) continue;
    out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool read_manifest(const fs::path& dir, json& m) {
  std::error_code ec;
  if (!fs::exists(dir / manifest_name, ec)) return false;
  try {
    std::ifstream in(dir / manifest_name);
    m = json::parse(in);
  } catch (const std::exception&) {
    throw input_error((dir / manifest_name).string() + " is not a rotorsweep manifest (unreadable JSON)");
  }
  if (!m.is_object() || !m.contains("rotorsweep_job") || !m.contains("job"))
    throw input_error((dir / manifest_name).string() + " is not a rotorsweep manifest");
  return true;
}

void write_manifest(const fs::path& dir, const json& m) {
  write_file_atomic(dir / manifest_name, m.dump(2) + "\n");
}

std::string first_difference(const json& was, const json& now, const std::string& at = "") {
  if (was.is_object() && now.is_object()) {
    for (auto it = now.begin(); it != now.end(); ++it) {
      const std::string key = at.empty() ? it.key() : at + "." + it.key();
      if (!was.contains(it.key()))
        return key + ": not set when the job was started, now " + it.value().dump();
      auto d = first_difference(was[it.key()], it.value(), key);
      if (!d.empty()) return d;
    }
    for (auto it = was.begin(); it != was.end(); ++it)
      if (!now.contains(it.key()))
        return (at.empty() ? it.key() : at + "." + it.key()) + ": was " + it.value().dump() + ", now not set";
    return "";
  }
  if (was != now) return (at.empty() ? "job" : at) + ": was " + was.dump() + ", now " + now.dump();
  return "";
}

std::set<std::string> names_in(const json& m, const char* key) {
  std::set<std::string> out;
  if (m.contains(key) && m[key].is_array())
    for (const auto& f : m[key])
      if (f.is_string()) out.insert(f.get<std::string>());
  return out;
}

// A non-empty folder without a manifest is the user's: refused before anything is written
// into it (the lock file included).
void refuse_foreign(const fs::path& dir, const std::string& dir_text) {
  std::error_code ec;
  if (!fs::exists(dir, ec) || entries(dir).empty() || fs::exists(dir / manifest_name, ec)) return;
  if (fs::exists(dir / "map_job.json", ec))
    throw input_error(dir_text +
                      " holds a map of an older rotorsweep (map_job.json), which this one cannot "
                      "continue; choose another " +
                      field("out"));
  throw input_error(dir_text + " is not empty and holds no rotorsweep outputs (no " + manifest_name +
                    "); rotorsweep writes only into a new, empty or its own folder: choose another " +
                    field("out"));
}

}  // namespace

folder_lock::folder_lock(const std::string& dir) {
  refuse_foreign(dir, dir);
  const auto path = fs::path(dir) / lock_name;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw input_error("cannot lock " + field("out") + " " + dir + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw input_error(field("out") + " " + dir +
                        " is in use by another rotorsweep run; wait for it to end or choose another " +
                        field("out"));
    throw input_error("cannot lock " + field("out") + " " + dir + ": " + std::strerror(err));
  }
}

folder_lock::~folder_lock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

folder_state check_folder(const std::string& dir_text, const std::string& command, const std::string& job,
                          const folder_policy& policy) {
  if (policy.resume && policy.overwrite)
    throw input_error(field("resume") + " and " + field("overwrite") + " exclude each other");
  const fs::path dir(dir_text);
  std::error_code ec;
  if (!fs::exists(dir, ec) || entries(dir).empty()) return folder_state::empty;
  refuse_foreign(dir, dir_text);
  json m;
  read_manifest(dir, m);
  if (policy.overwrite) return folder_state::empty;
  const std::string was = m.value("command", std::string("?"));
  const bool complete = m.value("complete", false);
  const std::string diff = was != command ? "it holds a " + was + ", not a " + command
                                          : first_difference(m["job"], json::parse(job));
  if (!diff.empty()) {
    if (policy.resume)
      throw input_error(field("resume") + ": the " + was + " in " + dir_text +
                        " was started with other settings (" + diff +
                        "); repeat the original options or choose another " + field("out"));
    throw input_error(dir_text + " holds the outputs of another rotorsweep job (" + diff + "): add " +
                      field("overwrite") + " to replace them, or choose another " + field("out"));
  }
  if (complete) {
    if (policy.resume) return folder_state::complete;
    throw input_error(dir_text + " already holds this finished " + command + ": add " + field("overwrite") +
                      " to compute it again" +
                      (policy.resumable ? " (" + field("resume") + ": nothing to do)" : ""));
  }
  if (policy.resumable) {
    if (policy.resume) return folder_state::unfinished;
    throw input_error(dir_text + " holds this " + command + ", unfinished: add " + field("resume") +
                      " to continue it, or " + field("overwrite") + " to start it again");
  }
  throw input_error(dir_text + " holds this " + command + ", stopped before its outputs were written: add " +
                    field("overwrite") + " to run it again");
}

void begin_folder(const std::string& dir_text, const std::string& command, const std::string& job,
                  bool overwrite) {
  const fs::path dir(dir_text);
  fs::create_directories(dir);
  json old;
  const bool had = read_manifest(dir, old);
  std::set<std::string> kept;
  if (had) {
    kept = names_in(old, "kept");
    if (overwrite) {
      // Only what the old run wrote: the files a complete manifest lists (what else is there
      // is the user's, added since, and stays), or everything an unfinished run's locked
      // folder gained; its tiles; never what was there before it.
      const bool complete = old.value("complete", false);
      const auto wrote = names_in(old, "files");
      for (const auto& name : entries(dir)) {
        if (name == manifest_name || kept.count(name)) continue;
        if (!complete || wrote.count(name) || name == "tiles" || name == "parts")
          fs::remove_all(dir / name);
        else
          kept.insert(name);
      }
    }
  } else {
    for (const auto& name : entries(dir)) kept.insert(name);
  }
  json m;
  m["rotorsweep_job"] = 2;
  m["command"] = command;
  m["complete"] = false;
  m["job"] = json::parse(job);
  m["files"] = had && !overwrite ? old.value("files", json::array()) : json::array();
  m["kept"] = std::vector<std::string>(kept.begin(), kept.end());
  write_manifest(dir, m);
}

void finish_folder(const std::string& dir_text) {
  const fs::path dir(dir_text);
  json m;
  if (!read_manifest(dir, m)) throw std::runtime_error("the manifest of " + dir_text + " went missing");
  const auto kept = names_in(m, "kept");
  std::vector<std::string> files;
  for (const auto& name : entries(dir))
    if (!kept.count(name) && name != manifest_name && name != "tiles" && name != "parts")
      files.push_back(name);
  m["complete"] = true;
  m["files"] = files;
  write_manifest(dir, m);
}

void import_saved_units(const std::string& from_dir, const std::string& to_dir, const std::string& units) {
  const fs::path from = fs::path(from_dir) / units, to = fs::path(to_dir) / units;
  fs::create_directories(to);
  const std::string prefix = units.substr(0, units.size() - 1) + "_";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(from, ec)) {
    const auto name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || e.path().extension() != ".bin" || fs::exists(to / name)) continue;
    std::error_code link;
    fs::create_hard_link(e.path(), to / name, link);
    if (!link) continue;
    const auto part = to / (name + ".part");  // a copy cut short never looks like a saved unit
    fs::copy_file(e.path(), part, fs::copy_options::overwrite_existing);
    fs::rename(part, to / name);
  }
}

void record_invocation(const std::string& dir_text, const std::vector<std::string>& words, int units) {
  const fs::path dir(dir_text);
  json m;
  if (!read_manifest(dir, m)) throw std::runtime_error("the manifest of " + dir_text + " went missing");
  m["invocation"] = words;
  m["units"] = units;
  write_manifest(dir, m);
}

}  // namespace rotorsweep
