// A sweep's part files: the slices of the result a run of samples produced, checksummed.
#include "sweep_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "checked_file.hpp"
#include "rotorsweep/observables.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep::detail {

namespace {

constexpr char part_magic[8] = {'R', 'S', 'P', 'A', 'R', 'T', '0', '1'};

struct part_header {
  char magic[8];
  std::uint64_t job;
  std::int64_t part, first, count;
  std::int32_t starts, sections;
};

// The part's slices of r, in file order: f(pointer, doubles) for each that is not empty.
template <class R, class F>
void for_each_slice(R& r, const bifurcation_spec& spec, const part_plan& plan, std::int64_t p, F&& visit) {
  auto f = [&](auto* d, std::size_t n) {
    if (n > 0) visit(d, n);
  };
  const std::size_t K = static_cast<std::size_t>(r.starts);
  const std::size_t lane0 = static_cast<std::size_t>(plan.first(p)) * K;
  const std::size_t lanes = static_cast<std::size_t>(plan.count(p)) * K;
  f(r.sections_data.data() + lane0 * r.sections * 4, lanes * r.sections * 4);
  for (const auto& o : observable_table())
    if (o.id != observable::period && r.values.has(o.id)) f(r.values[o.id].data() + lane0, lanes);
  if (!r.spectrum.empty()) f(r.spectrum.data() + lane0 * 4, lanes * 4);
  // The part's start states, and a chain's next start (the sample after the part's).
  const bool next = spec.continuation && plan.first(p) + plan.count(p) < plan.samples;
  f(r.initial_states.data() + lane0 * 4, (lanes + (next ? K : 0)) * 4);
}

}  // namespace

part_plan::part_plan(const bifurcation_spec& spec) : samples(spec.axis.count) {
  const double by_size = std::ceil(4096.0 / spec.start.starts);
  const double by_count = std::ceil(double(samples) / 16.0);
  per_part = static_cast<std::int64_t>(std::clamp(std::min(by_size, by_count), 1.0, double(samples)));
  parts = (samples + per_part - 1) / per_part;
}

fs::path part_path(const fs::path& dir, std::int64_t p) {
  char name[32];
  std::snprintf(name, sizeof name, "part_%06lld.bin", static_cast<long long>(p));
  return dir / "parts" / name;
}

void write_part(const fs::path& dir, std::uint64_t job, const part_plan& plan, std::int64_t p,
                const bifurcation_spec& spec, const bifurcation_result& r) {
  std::ostringstream o;
  part_header h{};
  std::memcpy(h.magic, part_magic, 8);
  h.job = job;
  h.part = p;
  h.first = plan.first(p);
  h.count = plan.count(p);
  h.starts = r.starts;
  h.sections = r.sections;
  o.write(reinterpret_cast<const char*>(&h), sizeof h);
  for_each_slice(r, spec, plan, p, [&](const double* d, std::size_t n) {
    o.write(reinterpret_cast<const char*>(d), static_cast<std::streamsize>(n * sizeof(double)));
  });
  fs::create_directories(dir / "parts");
  write_checked(part_path(dir, p), o.str());
}

part_state read_part(const fs::path& dir, std::uint64_t job, const part_plan& plan, std::int64_t p,
                     const bifurcation_spec& spec, bifurcation_result& r, std::string* why) {
  std::error_code ec;
  const auto path = part_path(dir, p);
  if (!fs::exists(path, ec)) return part_state::missing;
  auto damaged = [&](const char* reason) {
    if (why) *why = reason;
    return part_state::damaged;
  };
  std::size_t expect = sizeof(part_header) + sizeof(std::uint64_t);
  for_each_slice(r, spec, plan, p, [&](const double*, std::size_t n) { expect += n * sizeof(double); });
  std::string bytes;
  if (const char* bad = read_checked(path, expect, bytes)) return damaged(bad);
  part_header h{};
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, part_magic, 8) != 0) return damaged("it is not a part of this rotorsweep");
  if (h.job != job || h.part != p || h.first != plan.first(p) || h.count != plan.count(p) ||
      h.starts != r.starts || h.sections != r.sections)
    return damaged("it belongs to another job");
  std::size_t at = sizeof h;
  for_each_slice(r, spec, plan, p, [&](double* d, std::size_t n) {
    std::memcpy(d, bytes.data() + at, n * sizeof(double));
    at += n * sizeof(double);
  });
  return part_state::valid;
}

}  // namespace rotorsweep::detail
