#include "rotorsweep/map.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>

#include "pass.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

namespace {

constexpr std::array<std::pair<map_observable, const char*>, 6> observable_names{{
    {map_observable::mle, "mle"},
    {map_observable::period, "period"},
    {map_observable::amplitude, "amplitude"},
    {map_observable::max_force, "max_force"},
    {map_observable::contact_fraction, "contact_fraction"},
    {map_observable::flag, "flag"},
}};

}  // namespace

std::string to_string(map_observable o) {
  for (const auto& [v, n] : observable_names)
    if (v == o) return n;
  return "?";
}

std::vector<map_observable> parse_map_observables(std::string_view list) {
  std::vector<map_observable> out;
  std::string known;
  for (const auto& [v, n] : observable_names) known += (known.empty() ? "" : ", ") + std::string(n);
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const auto comma = std::min(list.find(',', pos), list.size());
    const std::string item(list.substr(pos, comma - pos));
    pos = comma + 1;
    if (item.empty())
      throw input_error("--observables: empty name in '" + std::string(list) + "' (known: " + known + ")");
    bool found = false;
    for (const auto& [v, n] : observable_names)
      if (item == n) {
        if (std::find(out.begin(), out.end(), v) != out.end())
          throw input_error("--observables: '" + item + "' is listed twice");
        out.push_back(v);
        found = true;
      }
    if (!found) throw input_error("--observables: unknown observable '" + item + "' (known: " + known + ")");
  }
  return out;
}

bool map_spec::observes(map_observable o) const {
  return std::find(observables.begin(), observables.end(), o) != observables.end();
}

int map_spec::window() const {
  const int m = period_window > 0 ? period_window : 4 * period.max_period;
  return std::max(1, std::min(integ.sections, m));
}

bool map_spec::keeps_sections() const { return observes(map_observable::period) || start.starts > 1; }

int map_spec::rows_per_tile() const {
  if (tile_rows > 0) return static_cast<int>(std::min<std::int64_t>(tile_rows, y.count));
  // About 4096 pixel-starts per tile: small enough to lose little to a kill, large enough
  // that the tile files stay few.
  const double per_row = double(x.count) * start.starts;
  return static_cast<int>(std::clamp<double>(std::ceil(4096.0 / per_row), 1.0, double(y.count)));
}

int map_spec::tile_count() const {
  const int r = rows_per_tile();
  return static_cast<int>((y.count + r - 1) / r);
}

namespace {
// The map's Lyapunov settings: on exactly when mle is observed.
lyapunov_settings map_lyapunov(const map_spec& s) {
  lyapunov_settings ly = s.lyapunov;
  ly.enabled = s.observes(map_observable::mle);
  return ly;
}

// Lanes integrated per pixel-start in the recorded revolutions: a twin counts as a lane.
double recorded_lanes(const map_spec& s) {
  return detail::trajectories_of(detail::recorded_mode(map_lyapunov(s)));
}
}  // namespace

double map_lane_steps(const map_spec& s) {
  const double twin = recorded_lanes(s);
  return double(s.x.count) * double(s.y.count) * s.start.starts * s.integ.steps_per_rev *
         (double(s.integ.transient) + twin * s.integ.sections);
}

namespace {

// The pixels of row r (the y value set first, then every x value), resolved and validated.
std::vector<model_params> row_params(const map_spec& s, std::int64_t r) {
  param_set ps = s.params;
  const auto yv = s.y.values();
  set_param(ps, s.y.name, yv[static_cast<std::size_t>(r)]);
  try {
    return sample_params(ps, s.x);
  } catch (const input_error& e) {
    throw input_error(std::string(e.what()) + ", " + s.y.name + " = " +
                      format_number(yv[static_cast<std::size_t>(r)]));
  }
}

}  // namespace

void check_map_spec(const map_spec& s) {
  const auto& in = s.integ;
  if (s.x.name == s.y.name) throw input_error("--x and --y sweep the same parameter '" + s.x.name + "'");
  if (s.x.count > (1 << 20) || s.y.count > (1 << 20))
    throw input_error("--x/--y: at most 1048576 values per axis");
  check_run_settings(in, s.start, map_lyapunov(s));
  if (s.start.starts > 4096)
    throw input_error("--starts must be in 1..4096, got " + std::to_string(s.start.starts));
  if (s.observables.empty()) throw input_error("--observables: name at least one");
  if (!(s.period.tol > 0) || !std::isfinite(s.period.tol))
    throw input_error("--period-tol must be a positive number");
  if (s.period.max_period < 1) throw input_error("--period-max must be >= 1");
  if (s.period_window < 0) throw input_error("--period-window must be >= 0 (0 = automatic)");
  if (!(s.attractor_tol > 0) || !std::isfinite(s.attractor_tol))
    throw input_error("--attractor-tol must be a positive number");
  if (s.tile_rows < 0) throw input_error("--tile-rows must be >= 0 (0 = automatic)");
  // Memory: the assembled outputs (double) and the largest batch a tile alone makes.
  const double pixels = double(s.x.count) * double(s.y.count) * s.start.starts;
  const double out_bytes =
      pixels * (6 * 8.0 + 1 + 4 + (s.lyapunov.method == lyapunov_method::variational ? 32 : 0) +
                (s.start.starts > 1 ? 32 + 4.0 / s.start.starts : 0));
  const double tile_lanes =
      double(s.rows_per_tile()) * (s.continuation_x ? 1 : double(s.x.count)) * s.start.starts;
  const double bytes = out_bytes * 2 +
                       tile_lanes * (ensemble_lane_bytes(s.prec, s.keeps_sections() ? s.window() : 0) + 80) +
                       table_bytes(s.prec, in.steps_per_rev, s.params.base.blades);
  const double avail = available_memory_bytes();
  if (bytes > 0.8 * avail)
    throw input_error("the map needs about " + format_number(bytes / 1073741824.0) +
                      " GiB of memory, more than the " + format_number(avail / 1073741824.0) +
                      " GiB available: use a smaller grid or fewer starts");
  // Every pixel valid: every row resolves with every x value (the first failure is named).
  for (std::int64_t r = 0; r < s.y.count; ++r) row_params(s, r);
}

// ---------------------------------------------------------------------------------------
// The job identity and the folder.

namespace {

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

nlohmann::ordered_json axis_json(const axis_spec& a) {
  return {{"name", a.name}, {"from", number_text(a.from)}, {"to", number_text(a.to)}, {"count", a.count}};
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

std::string map_job_json(const map_spec& s, const backend& be) {
  nlohmann::ordered_json j;
  // The base parameters as given (pinned derived names too), exact to the last bit.
  nlohmann::ordered_json p;
  for (const auto& info : param_table())
    if (!info.derived) p[info.name] = number_text(get_param(s.params.base, info.name));
  p["contact"] = to_string(s.params.base.contact);
  p["blades"] = s.params.base.blades;
  if (s.params.xi) p["pinned_xi"] = number_text(*s.params.xi);
  if (s.params.k1_over_k) p["pinned_k1_over_k"] = number_text(*s.params.k1_over_k);
  if (s.params.delta) p["pinned_delta"] = number_text(*s.params.delta);
  j["parameters"] = p;
  j["x"] = axis_json(s.x);
  j["y"] = axis_json(s.y);
  j["steps_per_rev"] = s.integ.steps_per_rev;
  j["transient"] = s.integ.transient;
  j["sections"] = s.integ.sections;
  nlohmann::ordered_json st;
  st["count"] = s.start.starts;
  st["initial"] = nlohmann::ordered_json::array();
  for (double v : s.start.initial) st["initial"].push_back(number_text(v));
  if (s.start.box) {
    st["box"] = nlohmann::ordered_json::array();
    for (double v : *s.start.box) st["box"].push_back(number_text(v));
  } else {
    st["box"] = "default";
  }
  st["seed"] = s.start.seed;
  j["starts"] = st;
  j["continuation"] = s.continuation_x ? "x" : "none";
  j["precision"] = to_string(s.prec);
  nlohmann::ordered_json obs = nlohmann::ordered_json::array();
  for (auto o : s.observables) obs.push_back(to_string(o));
  j["observables"] = obs;
  if (s.observes(map_observable::mle))
    j["lyapunov"] = {{"method", to_string(s.lyapunov.method)}, {"eps", number_text(s.lyapunov.eps)}};
  if (s.keeps_sections())
    j["periods"] = {
        {"tol", number_text(s.period.tol)}, {"max_period", s.period.max_period}, {"window", s.window()}};
  if (s.start.starts > 1) j["attractor_tol"] = number_text(s.attractor_tol);
  j["tile_rows"] = s.rows_per_tile();
  j["backend"] = be.result_identity();
  return j.dump(2);
}

namespace {

const char tile_magic[8] = {'R', 'S', 'T', 'I', 'L', 'E', '0', '1'};

struct tile_header {
  char magic[8];
  std::uint64_t job;
  std::int32_t tile, row0, rows, nx, starts;
  std::int32_t has_mle, has_spectrum, has_period, has_attractors;
  std::int32_t reserved;
};

// One tile's results, [rows][NX][K] (attractors [rows][NX]).
struct tile_data {
  int tile = 0, row0 = 0, rows = 0;
  std::vector<double> mle, spectrum, amplitude, max_force, contact_fraction, initial;
  std::vector<std::int32_t> period, attractors;
  std::vector<std::uint8_t> flag;
};

struct layout {
  const map_spec& s;
  int rows_per_tile, tiles;
  bool mle, spectrum, period, attractors;
  explicit layout(const map_spec& spec)
      : s(spec),
        rows_per_tile(spec.rows_per_tile()),
        tiles(spec.tile_count()),
        mle(spec.observes(map_observable::mle)),
        spectrum(mle && spec.lyapunov.method == lyapunov_method::variational),
        period(spec.keeps_sections()),
        attractors(spec.start.starts > 1) {}
  int row0(int t) const { return t * rows_per_tile; }
  int rows(int t) const {
    return static_cast<int>(std::min<std::int64_t>(rows_per_tile, s.y.count - row0(t)));
  }
  std::size_t pixels(int t) const { return std::size_t(rows(t)) * std::size_t(s.x.count); }
  std::size_t lanes(int t) const { return pixels(t) * s.start.starts; }

  void allocate(tile_data& d, int t) const {
    d.tile = t;
    d.row0 = row0(t);
    d.rows = rows(t);
    const std::size_t n = lanes(t);
    if (mle) d.mle.assign(n, 0.0);
    if (spectrum) d.spectrum.assign(n * 4, 0.0);
    if (period) d.period.assign(n, 0);
    d.amplitude.assign(n, 0.0);
    d.max_force.assign(n, 0.0);
    d.contact_fraction.assign(n, 0.0);
    d.flag.assign(n, 0);
    if (attractors) {
      d.attractors.assign(pixels(t), 0);
      d.initial.assign(n * 4, 0.0);
    }
  }
  std::size_t file_bytes(int t) const {
    const std::size_t n = lanes(t);
    return sizeof(tile_header) + n * 8 * (3 + (mle ? 1 : 0) + (spectrum ? 4 : 0) + (attractors ? 4 : 0)) +
           n * (period ? 4 : 0) + n + (attractors ? pixels(t) * 4 : 0);
  }
};

fs::path tile_path(const fs::path& dir, int t) {
  char name[32];
  std::snprintf(name, sizeof name, "tile_%06d.bin", t);
  return dir / "tiles" / name;
}

template <class V>
void put(std::ofstream& o, const V& v) {
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(v[0])));
}
template <class V>
bool get(std::ifstream& in, V& v) {
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(v[0])));
  return static_cast<bool>(in);
}

void write_tile(const fs::path& dir, const layout& L, std::uint64_t job, const tile_data& d) {
  atomic_file f(tile_path(dir, d.tile));
  auto& o = f.stream();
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
  o.write(reinterpret_cast<const char*>(&h), sizeof h);
  if (L.mle) put(o, d.mle);
  if (L.spectrum) put(o, d.spectrum);
  if (L.period) put(o, d.period);
  put(o, d.amplitude);
  put(o, d.max_force);
  put(o, d.contact_fraction);
  put(o, d.flag);
  if (L.attractors) {
    put(o, d.attractors);
    put(o, d.initial);
  }
  f.commit();
}

// A tile file that belongs to this job and has every byte; anything else is not a tile.
bool tile_valid(const fs::path& dir, const layout& L, std::uint64_t job, int t) {
  std::error_code ec;
  const auto p = tile_path(dir, t);
  const auto size = fs::file_size(p, ec);
  if (ec || size != L.file_bytes(t)) return false;
  std::ifstream in(p, std::ios::binary);
  tile_header h{};
  in.read(reinterpret_cast<char*>(&h), sizeof h);
  return in && std::memcmp(h.magic, tile_magic, 8) == 0 && h.job == job && h.tile == t &&
         h.row0 == L.row0(t) && h.rows == L.rows(t) && h.nx == L.s.x.count && h.starts == L.s.start.starts;
}

tile_data read_tile(const fs::path& dir, const layout& L, int t) {
  tile_data d;
  L.allocate(d, t);
  std::ifstream in(tile_path(dir, t), std::ios::binary);
  tile_header h{};
  in.read(reinterpret_cast<char*>(&h), sizeof h);
  bool ok = static_cast<bool>(in);
  if (L.mle) ok = ok && get(in, d.mle);
  if (L.spectrum) ok = ok && get(in, d.spectrum);
  if (L.period) ok = ok && get(in, d.period);
  ok = ok && get(in, d.amplitude) && get(in, d.max_force) && get(in, d.contact_fraction) && get(in, d.flag);
  if (L.attractors) ok = ok && get(in, d.attractors) && get(in, d.initial);
  if (!ok) throw std::runtime_error("cannot read " + tile_path(dir, t).string());
  return d;
}

// The first key where two job descriptions differ, as "a.b: was X, now Y".
std::string first_difference(const nlohmann::ordered_json& was, const nlohmann::ordered_json& now,
                             const std::string& at = "") {
  if (was.is_object() && now.is_object()) {
    for (auto it = now.begin(); it != now.end(); ++it) {
      const std::string key = at.empty() ? it.key() : at + "." + it.key();
      if (!was.contains(it.key()))
        return key + ": not set when the map was started, now " + it.value().dump();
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

int count_tile_files(const fs::path& dir) {
  std::error_code ec;
  int n = 0;
  if (!fs::is_directory(dir / "tiles", ec)) return 0;
  for (const auto& e : fs::directory_iterator(dir / "tiles", ec))
    if (e.path().extension() == ".bin") ++n;
  return n;
}

void write_manifest(const fs::path& dir, const std::string& job, bool complete) {
  nlohmann::ordered_json m;
  m["rotorsweep_map_job"] = 1;
  m["complete"] = complete;
  m["job"] = nlohmann::ordered_json::parse(job);
  write_file_atomic(dir / "map_job.json", m.dump(2) + "\n");
}

}  // namespace

void finish_map_dir(const std::string& dir) {
  const fs::path d(dir);
  std::ifstream in(d / "map_job.json");
  auto m = nlohmann::ordered_json::parse(in);
  write_manifest(d, m["job"].dump(), true);
  std::error_code ec;
  fs::remove_all(d / "tiles", ec);
}

// ---------------------------------------------------------------------------------------
// Attractors.

int count_attractors(const double* sec, int M, const std::int32_t* periods, const std::uint8_t* flags, int K,
                     const model_params& p, double tol) {
  const double d = p.R - p.L;
  const double scale[4] = {d, d, d * p.omega_n(), d * p.omega_n()};
  auto at = [&](int k, int i, int c) { return sec[(std::size_t(k) * M + i) * 4 + c] / scale[c]; };
  auto same = [&](int a, int b) {
    if (periods[a] != periods[b]) return false;
    const int per = periods[a];
    if (per > 0) {
      for (int j = 0; j < per; ++j) {
        double worst = 0;
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::fabs(at(a, M - 1, c) - at(b, M - 1 - j, c)));
        if (worst < tol) return true;
      }
      return false;
    }
    // Not periodic: the two section clouds have the same centre and spread in every
    // component (means within 0.35 of the larger standard deviation, deviations within a
    // factor 1.4): robust to the sampling of a chaotic attractor by M points.
    for (int c = 0; c < 4; ++c) {
      double mean[2] = {0, 0}, sd[2] = {0, 0};
      for (int w = 0; w < 2; ++w) {
        for (int i = 0; i < M; ++i) mean[w] += at(w ? b : a, i, c);
        mean[w] /= M;
        for (int i = 0; i < M; ++i)
          sd[w] += (at(w ? b : a, i, c) - mean[w]) * (at(w ? b : a, i, c) - mean[w]);
        sd[w] = std::sqrt(sd[w] / M);
      }
      const double big = std::max({sd[0], sd[1], tol}), small = std::max(std::min(sd[0], sd[1]), tol);
      if (!(std::fabs(mean[0] - mean[1]) <= 0.35 * big && big <= 1.4 * small)) return false;
    }
    return true;
  };
  std::vector<int> root(K);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (int a = 0; a < K; ++a)
    for (int b = a + 1; b < K; ++b)
      if (!flags[a] && !flags[b] && find(a) != find(b) && same(a, b)) root[find(b)] = find(a);
  int n = 0;
  for (int a = 0; a < K; ++a)
    if (!flags[a] && find(a) == a) ++n;
  return n;
}

// ---------------------------------------------------------------------------------------
// Integration of batches of tiles.

namespace {

struct runner {
  const map_spec& s;
  const layout& L;
  backend& be;
  const map_run_options& opts;
  double total = 0, done = 0;  // lane-steps of the whole map, and done (resumed included)
  double run_steps = 0;        // integrated by this process
  double estimate_rate = 0;    // from the calibration
  clock_type::time_point t0 = clock_type::now();
  int tiles_done = 0;
  std::array<double, 4> box{};

  bool stopping() const { return opts.stop && opts.stop->load(); }
  double elapsed() const { return std::chrono::duration<double>(clock_type::now() - t0).count(); }

  void report(bool batch_finished) {
    if (!opts.progress) return;
    map_progress p;
    p.tiles_done = tiles_done;
    p.tiles_total = L.tiles;
    p.lane_steps_done = done;
    p.lane_steps_total = total;
    const double el = elapsed();
    p.lane_steps_per_second = el > 0 && run_steps > 0 ? run_steps / el : estimate_rate;
    p.eta_seconds = map_eta_seconds(total - done, run_steps, el, estimate_rate);
    p.batch_finished = batch_finished;
    opts.progress(p);
  }

  // Transient, then the recorded revolutions (sections kept for the last M only). False when
  // a stop was requested.
  template <class T>
  bool pass(ensemble<T>& e, const trig_table<T>& table) {
    const auto ly = map_lyapunov(s);
    const int record_from = s.integ.transient + s.integ.sections - (L.period ? s.window() : 0);
    return detail::run_pass(
        e, table, be, s.integ, ly, record_from, [&] { return stopping(); },
        [&](double steps) {
          done += steps;
          run_steps += steps;
          report(false);
        });
  }

  template <class T>
  void gather(const ensemble<T>& e, std::size_t lane, tile_data& d, std::size_t out, const model_params& p) {
    const auto o = detail::observables_of(e, lane, map_lyapunov(s), s.integ.sections, p);
    if (L.mle) d.mle[out] = o.mle;
    if (L.spectrum) std::copy(o.spectrum.begin(), o.spectrum.end(), d.spectrum.begin() + out * 4);
    d.flag[out] = o.flag;
    d.max_force[out] = o.max_force;
    d.amplitude[out] = o.amplitude;
    d.contact_fraction[out] = o.contact_fraction;
    if (L.period) {
      const int M = s.window();
      std::vector<double> sec(std::size_t(M) * 4);
      const T* src = e.section_data.data() + lane * std::size_t(e.sections) * 4;
      std::copy(src, src + M * 4, sec.begin());
      d.period[out] = o.flag ? 0 : detect_period(sec.data(), M, p, s.period);
    }
  }

  template <class T>
  void attractors_of(const ensemble<T>& e, std::size_t lane0, tile_data& d, std::size_t pixel,
                     const model_params& p) {
    const int K = s.start.starts, M = s.window();
    std::vector<double> sec(std::size_t(K) * M * 4);
    const T* src = e.section_data.data() + lane0 * std::size_t(e.sections) * 4;
    std::copy(src, src + sec.size(), sec.begin());
    d.attractors[pixel] = count_attractors(sec.data(), M, d.period.data() + pixel * K,
                                           d.flag.data() + pixel * K, K, p, s.attractor_tol);
  }

  // The pixel parameters of every row of a batch, in order.
  std::vector<std::vector<model_params>> batch_rows(const std::vector<int>& tiles) const {
    std::vector<std::vector<model_params>> rows;
    for (int t : tiles)
      for (int r = 0; r < L.rows(t); ++r) rows.push_back(row_params(s, L.row0(t) + r));
    return rows;
  }

  // An ensemble for p0's blades and law, keeping the sections periods need (or `sections`).
  template <class T>
  ensemble<T> make_ensemble(std::size_t lanes, const model_params& p0, int sections = -1) const {
    ensemble<T> e;
    e.blades = p0.blades;
    e.law = p0.contact;
    e.resize(lanes, sections >= 0 ? sections : L.period ? s.window() : 0, s.integ.steps_per_rev);
    return e;
  }

  // Independent pixels: one lane per pixel and start, in patch order. False when stopped.
  template <class T>
  bool run_independent(const std::vector<int>& tiles, const trig_table<T>& table,
                       std::vector<tile_data>& out) {
    const auto NX = static_cast<std::size_t>(s.x.count);
    const int K = s.start.starts;
    std::size_t lanes = 0;
    for (int t : tiles) lanes += L.lanes(t);
    const auto rows = batch_rows(tiles);
    auto e = make_ensemble<T>(lanes, rows.front().front());
    std::vector<std::array<double, 4>> starts(lanes);  // kept for starts.npy
    auto first_lane = [&](std::size_t row, std::size_t c) {
      return map_patch_order(row, c, rows.size(), NX) * K;
    };
    std::size_t row = 0;
    for (int t : tiles)
      for (int r = 0; r < L.rows(t); ++r, ++row)
        for (std::size_t c = 0; c < NX; ++c)
          for (int k = 0; k < K; ++k) {
            const std::size_t lane = first_lane(row, c) + k;
            e.set_params(lane, rows[row][c]);
            starts[lane] = start_state(s.start, box, std::uint64_t(L.row0(t) + r) * NX + c, k);
            e.set_state(lane, starts[lane]);
          }
    e.fill_padding();
    if (!pass(e, table)) return false;
    row = 0;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      auto& d = out[i];
      L.allocate(d, tiles[i]);
      std::size_t o = 0;
      for (int r = 0; r < d.rows; ++r, ++row)
        for (std::size_t c = 0; c < NX; ++c) {
          const std::size_t first = first_lane(row, c);
          for (std::size_t k = 0, lane = first; k < std::size_t(K); ++k, ++lane, ++o) {
            gather(e, lane, d, o, rows[row][c]);
            if (L.attractors) std::copy(starts[lane].begin(), starts[lane].end(), d.initial.begin() + o * 4);
          }
          if (L.attractors) attractors_of(e, first, d, std::size_t(r) * NX + c, rows[row][c]);
        }
    }
    return true;
  }

  // Continuation along x: one chain per row and start, through the columns in order; a
  // chain that ran away restarts from its start state at the next column.
  template <class T>
  bool run_continuation(const std::vector<int>& tiles, const trig_table<T>& table,
                        std::vector<tile_data>& out) {
    const auto NX = static_cast<std::size_t>(s.x.count);
    const int K = s.start.starts;
    const auto rows = batch_rows(tiles);
    const int first_row = L.row0(tiles.front());  // a batch is consecutive tiles
    const std::size_t chains = rows.size() * K;
    auto e = make_ensemble<T>(chains, rows.front().front());
    for (std::size_t i = 0; i < tiles.size(); ++i) L.allocate(out[i], tiles[i]);
    auto start_of = [&](std::size_t row, int k) {
      return start_state(s.start, box, std::uint64_t(first_row + row) * NX, k);
    };
    for (std::size_t c = 0; c < NX; ++c) {
      std::vector<std::array<double, 4>> initial(chains);
      for (std::size_t row = 0; row < rows.size(); ++row)
        for (int k = 0; k < K; ++k) {
          const std::size_t l = row * K + k;
          e.set_params(l, rows[row][c]);
          if (c == 0 || e.flag[l]) e.set_state(l, start_of(row, k));
          e.flag[l] = 0;
          initial[l] = e.state(l);
        }
      e.fill_padding();
      if (!pass(e, table)) return false;
      std::size_t row = 0;
      for (std::size_t i = 0; i < tiles.size(); ++i) {
        auto& d = out[i];
        for (int r = 0; r < d.rows; ++r, ++row) {
          const std::size_t pixel = std::size_t(r) * NX + c;
          for (int k = 0; k < K; ++k) {
            const std::size_t l = row * K + k, o = pixel * K + k;
            gather(e, l, d, o, rows[row][c]);
            if (L.attractors) std::copy(initial[l].begin(), initial[l].end(), d.initial.begin() + o * 4);
          }
          if (L.attractors) attractors_of(e, row * K, d, pixel, rows[row][c]);
        }
      }
    }
    return true;
  }

  template <class T>
  bool run_batch(const std::vector<int>& tiles, std::vector<tile_data>& out) {
    const auto p0 = row_params(s, L.row0(tiles.front())).front();
    const auto table = trig_table<T>::make(s.integ.steps_per_rev, p0.blades);
    out.assign(tiles.size(), {});
    return s.continuation_x ? run_continuation(tiles, table, out) : run_independent(tiles, table, out);
  }

  // Lane-steps/s of a short run on a spread of pixels, per revolution kind: what the map
  // will see. Returns the expected seconds for `lane_steps_left`.
  template <class T>
  double calibrate(double& rate) {
    const auto NX = static_cast<std::size_t>(s.x.count), NY = static_cast<std::size_t>(s.y.count);
    const std::size_t pixels = NX * NY;
    std::size_t lanes = s.continuation_x
                            ? std::min<std::size_t>(NY * s.start.starts, be.preferred_lanes())
                            : std::min<std::size_t>(pixels * s.start.starts, be.preferred_lanes());
    lanes = std::max<std::size_t>(1, std::min<std::size_t>(lanes, 1 << 22));
    const auto first = row_params(s, 0).front();
    auto e = make_ensemble<T>(lanes, first, 0);
    const auto xv = s.x.values(), yv = s.y.values();
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t pix = (l * 2654435761ULL) % pixels;  // spread over the grid
      param_set ps = s.params;
      set_param(ps, s.y.name, yv[pix / NX]);
      set_param(ps, s.x.name, xv[pix % NX]);
      e.set_params(l, resolve(ps));
      e.set_state(l, start_state(s.start, box, pix, 0));
    }
    e.fill_padding();
    const auto table = trig_table<T>::make(s.integ.steps_per_rev, first.blades);
    // Up to 4 revolutions, about one backend call's work: on a GPU one revolution of its
    // preferred lanes is mostly transfers and launch (the estimate came out 1.5x long).
    const int revs = std::max(
        1,
        int(std::lround(std::min(4.0, be.lane_steps_per_call() / (double(lanes) * s.integ.steps_per_rev)))));
    be.advance(e, table,
               advance_request{0, 1, 1 << 30, kernels::lyapunov_mode::none, s.lyapunov.eps});  // warm-up
    auto timed = [&](kernels::lyapunov_mode m) {
      const auto a = clock_type::now();
      be.advance(e, table, advance_request{1, revs, 1 << 30, m, s.lyapunov.eps});
      const double sec = std::max(1e-9, std::chrono::duration<double>(clock_type::now() - a).count());
      return double(lanes) * s.integ.steps_per_rev * revs * detail::trajectories_of(m) / sec;
    };
    const double plain = timed(kernels::lyapunov_mode::none);
    double recorded = plain;
    if (L.mle) {
      const auto ly = map_lyapunov(s);
      detail::seed_lyapunov(e, ly);
      recorded = timed(detail::recorded_mode(ly));
    }
    // Seconds per pixel-start of the whole map, then for what is left.
    const double N = s.integ.steps_per_rev;
    const double twin = recorded_lanes(s);
    const double per_lane = N * s.integ.transient / plain + N * s.integ.sections * twin / recorded;
    const double lane_steps_per_lane = N * (s.integ.transient + twin * s.integ.sections);
    rate = lane_steps_per_lane / per_lane;
    return (total - done) / rate;
  }
};

}  // namespace

double map_eta_seconds(double lane_steps_left, double run_steps, double elapsed, double calibration_rate) {
  const double observed = elapsed > 0 && run_steps > 0 ? run_steps / elapsed : 0;
  if (observed <= 0 && calibration_rate <= 0) return -1;
  if (lane_steps_left <= 0) return 0;
  if (observed <= 0) return lane_steps_left / calibration_rate;
  if (calibration_rate <= 0) return lane_steps_left / observed;
  const double f = run_steps / (run_steps + lane_steps_left);
  return lane_steps_left * (f / observed + (1 - f) / calibration_rate);
}

map_dir_state check_map_dir(const map_spec& spec, const backend& be, const std::string& dir_text,
                            bool resume) {
  const fs::path dir(dir_text);
  const std::string job = map_job_json(spec, be);
  if (!fs::exists(dir / "map_job.json")) return map_dir_state::empty;
  nlohmann::ordered_json m;
  try {
    std::ifstream in(dir / "map_job.json");
    m = nlohmann::ordered_json::parse(in);
  } catch (const std::exception&) {
    throw input_error(dir_text + "/map_job.json is not a rotorsweep map job (unreadable JSON)");
  }
  const bool complete = m.value("complete", false);
  if (resume) {
    const auto diff = first_difference(m["job"], nlohmann::ordered_json::parse(job));
    if (!diff.empty())
      throw input_error("--resume: the map in " + dir_text + " was started with other settings (" + diff +
                        "); repeat the original options or choose another --out");
  } else if (!complete && count_tile_files(dir) > 0) {
    throw input_error(dir_text + " holds an unfinished map (" + std::to_string(count_tile_files(dir)) +
                      " of its tiles saved): add --resume to continue it, or choose another --out");
  }
  return complete ? map_dir_state::complete : map_dir_state::unfinished;
}

map_outcome run_map(const map_spec& spec, backend& be, const std::string& dir_text,
                    const map_run_options& opts) {
  check_map_spec(spec);
  const fs::path dir(dir_text);
  ensure_writable_dir(dir);
  const layout L(spec);
  const std::string job = map_job_json(spec, be);
  const std::uint64_t job_hash = fnv1a(job);
  map_outcome outcome;
  outcome.tiles_total = L.tiles;

  const auto state = check_map_dir(spec, be, dir_text, opts.resume);
  const bool has_manifest = state != map_dir_state::empty;
  const bool previous_complete = state == map_dir_state::complete;
  if (opts.resume && has_manifest && previous_complete) {
    outcome.status = map_status::already_complete;
    return outcome;
  }
  if (!opts.resume || !has_manifest) {
    std::error_code ec;
    fs::remove_all(dir / "tiles", ec);
    if (opts.resume && opts.log) opts.log("--resume: no map in " + dir_text + " yet; starting it");
  }
  fs::create_directories(dir / "tiles");
  write_manifest(dir, job, false);

  std::vector<char> finished(L.tiles, 0);
  runner run{spec, L, be, opts};
  run.box = spec.start.box.value_or(default_start_box(row_params(spec, 0).front()));
  run.total = map_lane_steps(spec);
  auto tile_steps = [&](int t) { return run.total * double(L.rows(t)) / double(spec.y.count); };
  for (int t = 0; t < L.tiles; ++t)
    if (opts.resume && tile_valid(dir, L, job_hash, t)) {
      finished[t] = 1;
      ++outcome.tiles_resumed;
      run.done += tile_steps(t);
    }
  run.tiles_done = outcome.tiles_resumed;
  if (opts.resume && opts.log && has_manifest)
    opts.log("resuming: " + std::to_string(outcome.tiles_resumed) + " of " + std::to_string(L.tiles) +
             " tiles already saved");

  if (opts.calibrate && run.done < run.total) {
    double rate = 0;
    outcome.estimate_seconds =
        spec.prec == precision::float64 ? run.calibrate<double>(rate) : run.calibrate<float>(rate);
    outcome.calibration_rate = rate;
    run.estimate_rate = rate;
    if (opts.log) {
      const double left = run.total - run.done;
      const long sec = std::lround(outcome.estimate_seconds);
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "calibration: %.3g lane-steps/s -> %.3g lane-steps to go, about %ld:%02ld:%02ld", rate,
                    left, sec / 3600, (sec / 60) % 60, sec % 60);
      opts.log(buf);
    }
  }
  run.t0 = clock_type::now();
  run.report(false);

  // Batches of consecutive unfinished tiles, about preferred_lanes() lanes each.
  const std::size_t want =
      std::max<std::size_t>(1, opts.batch_lanes ? opts.batch_lanes : be.preferred_lanes());
  int t = 0;
  while (t < L.tiles) {
    if (finished[t]) {
      ++t;
      continue;
    }
    std::vector<int> batch;
    std::size_t lanes = 0;
    while (t < L.tiles && !finished[t]) {
      const std::size_t l = spec.continuation_x ? std::size_t(L.rows(t)) * spec.start.starts : L.lanes(t);
      if (!batch.empty() && lanes + l > want) break;
      batch.push_back(t);
      lanes += l;
      ++t;
    }
    std::vector<tile_data> data;
    const bool ok = spec.prec == precision::float64 ? run.run_batch<double>(batch, data)
                                                    : run.run_batch<float>(batch, data);
    if (!ok) {
      outcome.status = map_status::interrupted;
      break;
    }
    for (const auto& d : data) {
      write_tile(dir, L, job_hash, d);
      finished[d.tile] = 1;
      ++run.tiles_done;
    }
    run.report(true);
    if (run.stopping()) {
      outcome.status = std::count(finished.begin(), finished.end(), 1) == L.tiles ? map_status::complete
                                                                                  : map_status::interrupted;
      break;
    }
  }
  outcome.tiles_done = run.tiles_done;
  outcome.wall_seconds = run.elapsed();
  outcome.lane_steps_run = run.run_steps;
  if (outcome.status == map_status::interrupted) return outcome;

  // Every tile saved: the result comes from the files, whichever process wrote them.
  auto& r = outcome.result;
  const std::size_t NX = spec.x.count, NY = spec.y.count, K = spec.start.starts;
  const std::size_t n = NX * NY * K;
  r.nx = spec.x.count;
  r.ny = spec.y.count;
  r.starts = spec.start.starts;
  r.x_values = spec.x.values();
  r.y_values = spec.y.values();
  if (L.mle) r.mle.assign(n, 0.0);
  if (L.spectrum) r.spectrum.assign(n * 4, 0.0);
  if (L.period) r.period.assign(n, 0);
  r.amplitude.assign(n, 0.0);
  r.max_force.assign(n, 0.0);
  r.contact_fraction.assign(n, 0.0);
  r.flag.assign(n, 0);
  if (L.attractors) {
    r.attractors.assign(NX * NY, 0);
    r.initial_states.assign(n * 4, 0.0);
  }
  for (int tt = 0; tt < L.tiles; ++tt) {
    if (!tile_valid(dir, L, job_hash, tt))
      throw std::runtime_error("tile " + std::to_string(tt) + " went missing");
    const auto d = read_tile(dir, L, tt);
    const std::size_t o = std::size_t(d.row0) * NX * K;
    auto place = [&](const auto& src, auto& dst, std::size_t per) {
      std::copy(src.begin(), src.end(), dst.begin() + o * per);
    };
    if (L.mle) place(d.mle, r.mle, 1);
    if (L.spectrum) place(d.spectrum, r.spectrum, 4);
    if (L.period) place(d.period, r.period, 1);
    place(d.amplitude, r.amplitude, 1);
    place(d.max_force, r.max_force, 1);
    place(d.contact_fraction, r.contact_fraction, 1);
    place(d.flag, r.flag, 1);
    if (L.attractors) {
      std::copy(d.attractors.begin(), d.attractors.end(), r.attractors.begin() + std::size_t(d.row0) * NX);
      place(d.initial, r.initial_states, 4);
    }
  }
  return outcome;
}

}  // namespace rotorsweep
