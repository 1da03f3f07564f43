// A map's folder: the job's identity, its tiles on disk and the manifest, and the check
// that a folder holds this job (or none) before any work.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>

#include "checked_file.hpp"
#include "job_identity.hpp"
#include "map_parts.hpp"
#include "rotorsweep/analysis.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/output_folder.hpp"

namespace rotorsweep {

namespace fs = std::filesystem;

using detail::fnv1a;

std::string sharded_job(const std::string& job, const shard_spec& shard) {
  auto j = nlohmann::ordered_json::parse(job);
  j["shard"] = shard.text();
  return j.dump();
}

std::string map_job_json(const map_spec& s, const backend& be) {
  using detail::axis_json;
  using detail::number_text;
  nlohmann::ordered_json j;
  j["parameters"] = detail::params_identity(s.params);
  j["x"] = axis_json(s.x);
  j["y"] = axis_json(s.y);
  j["steps_per_rev"] = s.integ.steps_per_rev;
  j["contact_steps"] = to_string(s.integ.contact_steps);
  j["transient"] = s.integ.transient;
  j["sections"] = s.integ.sections;
  j["starts"] = detail::starts_identity(s.start);
  j["continuation"] = s.continuation_x ? "x" : "none";
  j["precision"] = to_string(s.prec);
  nlohmann::ordered_json obs = nlohmann::ordered_json::array();
  for (auto o : s.observables) obs.push_back(to_string(o));
  j["observables"] = obs;
  if (s.observes(observable::mle))
    j["lyapunov"] = {{"method", to_string(s.lyapunov.method)}, {"eps", number_text(s.lyapunov.eps)}};
  if (s.keeps_sections())
    j["periods"] = {
        {"tol", number_text(s.period.tol)}, {"max_period", s.period.max_period}, {"window", s.window()}};
  if (s.start.starts > 1) j["attractor_tol"] = number_text(s.attractor_tol);
  // Only when on, so that a map without it keeps its identity (and its folders resume).
  if (s.adaptive.enabled)
    j["adaptive"] = {{"tol", number_text(s.adaptive.tol)},
                     {"max_period", s.adaptive.max_period},
                     {"repeats", s.adaptive.repeats}};
  j["tile_rows"] = s.rows_per_tile();
  j["backend"] = be.result_identity();
  return j.dump(2);
}

namespace detail {

std::uint64_t job_hash(const std::string& job) { return fnv1a(job); }

fs::path tile_path(const fs::path& dir, int t) {
  char name[32];
  std::snprintf(name, sizeof name, "tile_%06d.bin", t);
  return dir / "tiles" / name;
}

namespace {

template <class V>
void put(std::ostream& o, const V& v) {
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(v[0])));
}
template <class V>
bool get(std::istream& in, V& v) {
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(v[0])));
  return static_cast<bool>(in);
}

// f(V{}) with V the type observable ob's values have in a tile file: reals as float64, whole
// numbers in their own type.
template <class F>
auto with_tile_type(observable ob, F&& f) {
  switch (info_of(ob).type) {
    case observable_type::int32:
      return f(std::int32_t{});
    case observable_type::uint8:
      return f(std::uint8_t{});
    default:
      return f(double{});
  }
}

std::size_t tile_value_bytes(observable ob) {
  return with_tile_type(ob, [](auto type) { return sizeof(type); });
}

void put_column(std::ostream& o, observable ob, const std::vector<double>& v) {
  with_tile_type(ob, [&](auto type) {
    const std::vector<decltype(type)> tmp(v.begin(), v.end());
    put(o, tmp);
  });
}

bool get_column(std::istream& in, observable ob, std::vector<double>& v) {
  return with_tile_type(ob, [&](auto type) {
    std::vector<decltype(type)> tmp(v.size());
    if (!get(in, tmp)) return false;
    std::copy(tmp.begin(), tmp.end(), v.begin());
    return true;
  });
}

}  // namespace

bool layout::computes(observable o) const { return computed(o, mle, period); }

void layout::allocate(tile_data& d, int t) const {
  d.tile = t;
  d.row0 = row0(t);
  d.rows = rows(t);
  const std::size_t n = lanes(t);
  for (const auto& o : observable_table())
    if (computes(o.id)) d.values.allocate(o.id, n);
  if (spectrum) d.spectrum.assign(n * 4, 0.0);
  if (attractors) {
    d.attractors.assign(pixels(t), 0);
    d.initial.assign(n * 4, 0.0);
  }
  if (basin) d.signature.assign(pixels(t) * signature_values, 0.0);
}

std::size_t layout::file_bytes(int t) const {
  const std::size_t n = lanes(t);
  std::size_t per_lane = 0;
  for (const auto& o : observable_table())
    if (computes(o.id)) per_lane += tile_value_bytes(o.id);
  return sizeof(tile_header) + n * per_lane + n * 8 * ((spectrum ? 4 : 0) + (attractors ? 4 : 0)) +
         (attractors ? pixels(t) * 4 : 0) + (basin ? pixels(t) * 8 * signature_values : 0) +
         sizeof(std::uint64_t);
}

// A tile file: the header, the columns, then the FNV-1a hash of everything before it, so
// that a changed byte anywhere is found before the tile is reused.
void write_tile(const fs::path& dir, const layout& L, std::uint64_t job, const tile_data& d) {
  std::ostringstream o;
  tile_header h{};
  std::memcpy(h.magic, tile_magic, 8);
  h.job = job;
  h.tile = d.tile;
  h.row0 = d.row0;
  h.rows = d.rows;
  h.nx = static_cast<std::int32_t>(L.s.x.count);
  h.starts = L.s.start.starts;
  h.has_mle = L.mle;
  h.has_spectrum = L.spectrum;
  h.has_period = L.period;
  h.has_attractors = L.attractors;
  h.has_signature = L.basin;
  o.write(reinterpret_cast<const char*>(&h), sizeof h);
  for (const auto& ob : observable_table())
    if (L.computes(ob.id)) put_column(o, ob.id, d.values[ob.id]);
  if (L.spectrum) put(o, d.spectrum);
  if (L.attractors) {
    put(o, d.attractors);
    put(o, d.initial);
  }
  if (L.basin) put(o, d.signature);
  write_checked(tile_path(dir, d.tile), o.str());
}

tile_state check_tile(const fs::path& dir, const layout& L, std::uint64_t job, int t, std::string* why) {
  std::error_code ec;
  const auto p = tile_path(dir, t);
  if (!fs::exists(p, ec)) return tile_state::missing;
  auto damaged = [&](const char* reason) {
    if (why) *why = reason;
    return tile_state::damaged;
  };
  std::string bytes;
  if (const char* bad = read_checked(p, L.file_bytes(t), bytes)) return damaged(bad);
  tile_header h{};
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, tile_magic, 8) != 0) return damaged("it is not a tile of this rotorsweep");
  if (h.job != job || h.tile != t || h.row0 != L.row0(t) || h.rows != L.rows(t) || h.nx != L.s.x.count ||
      h.starts != L.s.start.starts)
    return damaged("it belongs to another job");
  return tile_state::valid;
}

tile_data read_tile(const fs::path& dir, const layout& L, int t) {
  tile_data d;
  L.allocate(d, t);
  std::ifstream in(tile_path(dir, t), std::ios::binary);
  tile_header h{};
  in.read(reinterpret_cast<char*>(&h), sizeof h);
  bool ok = static_cast<bool>(in);
  for (const auto& ob : observable_table())
    if (L.computes(ob.id)) ok = ok && get_column(in, ob.id, d.values[ob.id]);
  if (L.spectrum) ok = ok && get(in, d.spectrum);
  if (L.attractors) ok = ok && get(in, d.attractors) && get(in, d.initial);
  if (L.basin) ok = ok && get(in, d.signature);
  if (!ok) throw std::runtime_error("cannot read " + tile_path(dir, t).string());
  return d;
}

}  // namespace detail

void finish_map_dir(const std::string& dir) {
  const fs::path d(dir);
  std::ifstream in(d / "job.json");
  finish_folder(dir);
  remove_finished_tiles(dir);
}

void remove_finished_tiles(const std::string& dir) {
  std::error_code ec;
  fs::remove_all(fs::path(dir) / "tiles", ec);
}

namespace detail {

// Every tile saved: the result comes from the files, whichever process wrote them.
void assemble_from_tiles(const map_spec& spec, const layout& L, const fs::path& dir, std::uint64_t hash,
                         map_result& r) {
  const std::size_t NX = spec.x.count, NY = spec.y.count, K = spec.start.starts;
  const std::size_t n = NX * NY * K;
  r.nx = spec.x.count;
  r.ny = spec.y.count;
  r.starts = spec.start.starts;
  r.x_values = spec.x.values();
  r.y_values = spec.y.values();
  for (const auto& ob : observable_table())
    if (L.computes(ob.id)) r.values.allocate(ob.id, n);
  if (L.spectrum) r.spectrum.assign(n * 4, 0.0);
  if (L.attractors) {
    r.attractors.assign(NX * NY, 0);
    r.initial_states.assign(n * 4, 0.0);
  }
  std::vector<double> signature(L.basin ? NX * NY * signature_values : 0);
  for (int tt = 0; tt < L.tiles; ++tt) {
    if (!tile_valid(dir, L, hash, tt))
      throw std::runtime_error("tile " + std::to_string(tt) + " went missing");
    const auto d = read_tile(dir, L, tt);
    const std::size_t o = std::size_t(d.row0) * NX * K;
    auto place = [&](const auto& src, auto& dst, std::size_t per) {
      std::copy(src.begin(), src.end(), dst.begin() + o * per);
    };
    for (const auto& ob : observable_table())
      if (L.computes(ob.id)) place(d.values[ob.id], r.values[ob.id], 1);
    if (L.spectrum) place(d.spectrum, r.spectrum, 4);
    if (L.attractors) {
      std::copy(d.attractors.begin(), d.attractors.end(), r.attractors.begin() + std::size_t(d.row0) * NX);
      place(d.initial, r.initial_states, 4);
    }
    if (L.basin) place(d.signature, signature, signature_values);
  }
  if (L.basin)
    r.attractors = label_basins(signature, r.values[observable::period], r.values[observable::flag],
                                spec.attractor_tol, section_scale(resolve(spec.params)), r.basins);
}

}  // namespace detail

}  // namespace rotorsweep
