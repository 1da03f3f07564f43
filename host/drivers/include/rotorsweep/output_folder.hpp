/// \file
/// Output folders: rotorsweep writes only into a folder that is new, empty or its own, never
/// deletes or overwrites what it did not write, and lets one run at a time write a folder.
///
/// A folder is rotorsweep's own when it holds the manifest job.json: the command, the job's
/// identity, whether its outputs are complete, and the files the run wrote. The manifest is
/// written before any output and marked complete after the last one, so that a folder's
/// files are always those of the job its manifest names.
#pragma once

#include <string>
#include <vector>

namespace rotorsweep {

/// The manifest's file name inside an output folder.
inline constexpr const char* manifest_name = "job.json";

/// An exclusive lock on an output folder for the lifetime of the object (flock on
/// DIR/.rotorsweep.lock, which stays). A folder another process holds is an input_error.
class folder_lock {
 public:
  explicit folder_lock(const std::string& dir);
  ~folder_lock();
  folder_lock(const folder_lock&) = delete;
  folder_lock& operator=(const folder_lock&) = delete;

 private:
  int fd_ = -1;
};

/// What a folder holds for a job.
enum class folder_state {
  empty,       // absent, empty, or rotorsweep's own being replaced (overwrite)
  unfinished,  // this job, begun and not complete
  complete,    // this job, complete
};

/// How a run may use a folder that already holds outputs.
struct folder_policy {
  bool resume = false;     // continue (or find finished) this same job
  bool overwrite = false;  // replace rotorsweep's own outputs, of any job
  bool resumable = false;  // the command can continue an unfinished job (maps)
};

/// Checks `dir` for a run of `command` whose identity is `job` (JSON text), before any work:
/// input_error, naming the option to use, for a non-empty folder that is not rotorsweep's,
/// another job's outputs without overwrite (with resume: the first setting that differs),
/// this job's finished outputs without resume or overwrite, and an unfinished resumable job
/// without either. Reads only.
folder_state check_folder(const std::string& dir, const std::string& command, const std::string& job,
                          const folder_policy& policy);

/// Starts a run in `dir` (locked by the caller, checked by check_folder): with overwrite,
/// removes the files the old manifest lists, then writes the manifest, not complete.
/// Files already there that rotorsweep did not write are recorded as the user's.
void begin_folder(const std::string& dir, const std::string& command, const std::string& job, bool overwrite);

/// After the last output: the manifest lists the files the run wrote and is marked complete.
void finish_folder(const std::string& dir);

/// Takes in the saved units of another folder of the same job (a shard's tiles or parts:
/// `units` is "tiles" or "parts"), linked where the file system allows, else copied; the
/// run's scan checks each as it would its own.
void import_saved_units(const std::string& from_dir, const std::string& to_dir, const std::string& units);

/// Records in the manifest the command line that made the folder's job and the number of its
/// units (tiles): what merge needs of a finished shard.
void record_invocation(const std::string& dir, const std::vector<std::string>& words, int units);

}  // namespace rotorsweep
