// A sweep's parts: runs of consecutive samples, saved to DIR/parts/ as they finish so that a
// stopped or killed sweep resumes, as a map's tiles do. A part file holds the part's slices
// of the result (sections, observables, spectrum, start states, and for a continuation the
// chain's next start) and ends with a checksum. Internal to host/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "rotorsweep/bifurcation.hpp"

namespace rotorsweep::detail {

namespace fs = std::filesystem;

// Consecutive samples per part: about 4096 sample-starts, at least 16 parts where there are
// samples enough (the job's alone: a resume on another machine cuts it alike).
struct part_plan {
  std::int64_t samples = 0, per_part = 1, parts = 0;
  explicit part_plan(const bifurcation_spec& spec);
  std::int64_t first(std::int64_t p) const { return p * per_part; }
  std::int64_t count(std::int64_t p) const { return std::min(per_part, samples - first(p)); }
};

// Writes part p of r (aside, then renamed). The chain's next start is r's initial states of
// the sample after the part.
void write_part(const fs::path& dir, std::uint64_t job, const part_plan& plan, std::int64_t p,
                const bifurcation_spec& spec, const bifurcation_result& r);

enum class part_state { missing, valid, damaged };

// Reads part p into r when its file is this job's and intact; `why` says what is wrong with
// a damaged one.
part_state read_part(const fs::path& dir, std::uint64_t job, const part_plan& plan, std::int64_t p,
                     const bifurcation_spec& spec, bifurcation_result& r, std::string* why);

fs::path part_path(const fs::path& dir, std::int64_t p);

}  // namespace rotorsweep::detail
