// Running a map: batches of tiles through the backend, tiles saved as they finish, the
// result assembled from the tile files.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include "adaptive_pass.hpp"
#include "map_parts.hpp"
#include "map_pixels.hpp"
#include "pass.hpp"
#include "rotorsweep/analysis.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/output_folder.hpp"

namespace rotorsweep {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;
using namespace detail;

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
  std::int64_t settled = 0;  // lanes the adaptive pool settled
  std::array<double, 4> box{};

  bool stopping() const { return opts.stop && opts.stop->load(); }
  double elapsed() const { return std::chrono::duration<double>(clock_type::now() - t0).count(); }

  void report(bool batch_finished) {
    // Tiles the other ranks saved count for the whole job's progress and rate.
    if (opts.share.claims.saved_elsewhere)
      for (int t : opts.share.claims.saved_elsewhere()) {
        const double steps = total * double(L.rows(t)) / double(s.y.count);
        done += steps;
        run_steps += steps;
        ++tiles_done;
        batch_finished = true;
      }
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
    e.configure(p0);
    e.resize(lanes, sections >= 0 ? sections : L.period ? s.window() : 0, s.integ.steps_per_rev);
    e.stepping = s.integ.contact_steps;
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
    std::vector<lane_job> jobs(lanes);
    auto first_lane = [&](std::size_t row, std::size_t c) {
      return map_patch_order(row, c, rows.size(), NX) * K;
    };
    std::size_t row = 0;
    for (int t : tiles)
      for (int r = 0; r < L.rows(t); ++r, ++row)
        for (std::size_t c = 0; c < NX; ++c)
          for (int k = 0; k < K; ++k) {
            auto& j = jobs[first_lane(row, c) + k];
            j.p = rows[row][c];
            j.start = start_state(s.start, box, std::uint64_t(L.row0(t) + r) * NX + c, k, &rows[row][c]);
          }
    // Adaptive: every lane's outcome from the pool; else one ensemble, read lane by lane.
    std::vector<lane_outcome> res;
    std::optional<ensemble<T>> e;
    if (s.adaptive.enabled) {
      if (!adaptive(jobs, table, res)) return false;
    } else {
      e.emplace(make_ensemble<T>(jobs.size(), jobs.front().p));
      for (std::size_t l = 0; l < jobs.size(); ++l) {
        e->set_params(l, jobs[l].p);
        e->set_state(l, jobs[l].start);
      }
      e->fill_padding();
      if (!pass(*e, table)) return false;
    }
    std::vector<lane_outcome> tmp(K);
    std::vector<const lane_outcome*> starts(K);
    std::vector<double> buf;
    row = 0;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      auto& d = out[i];
      L.allocate(d, tiles[i]);
      std::size_t o = 0;
      for (int r = 0; r < d.rows; ++r, ++row)
        for (std::size_t c = 0; c < NX; ++c) {
          const std::size_t first = first_lane(row, c);
          for (std::size_t k = 0, lane = first; k < std::size_t(K); ++k, ++lane, ++o) {
            starts[k] = e ? outcome_of(s, L, *e, lane, rows[row][c], tmp[k], buf) : &res[lane];
            gather(L, *starts[k], d, o);
            if (L.attractors)
              std::copy(jobs[lane].start.begin(), jobs[lane].start.end(), d.initial.begin() + o * 4);
          }
          if (L.attractors) attractors_of(s, starts.data(), d, std::size_t(r) * NX + c, rows[row][c]);
        }
    }
    return true;
  }

  // Lanes through the adaptive pool: settled ones stop and free their slot for the next.
  template <class T>
  bool adaptive(const std::vector<lane_job>& jobs, const trig_table<T>& table,
                std::vector<lane_outcome>& res) {
    adaptive_pool<T> pool(
        be, table, s.integ, map_lyapunov(s), s.adaptive, L.period ? s.window() : 0,
        [this](lane_outcome& o, const double* w, const model_params& p) { summarise(s, L, o, w, p); },
        L.attractors);
    const bool ok = pool.run(
        jobs, opts.batch_lanes ? opts.batch_lanes : std::max<std::size_t>(lane_padding, be.preferred_lanes()),
        res, [&] { return stopping(); },
        [&](double steps) {
          done += steps;
          run_steps += steps;
          report(false);
        });
    for (const auto& o : res) settled += o.settled_period > 0;
    return ok;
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
    std::vector<lane_outcome> tmp(K);
    std::vector<const lane_outcome*> starts(K);
    std::vector<double> buf;
    auto start_of = [&](std::size_t row, std::size_t c, int k) {
      return start_state(s.start, box, std::uint64_t(first_row + row) * NX, k, &rows[row][c]);
    };
    for (std::size_t c = 0; c < NX; ++c) {
      std::vector<std::array<double, 4>> initial(chains);
      for (std::size_t row = 0; row < rows.size(); ++row)
        for (int k = 0; k < K; ++k) {
          const std::size_t l = row * K + k;
          e.set_params(l, rows[row][c]);
          if (c == 0 || e.flag[l]) e.set_state(l, start_of(row, c, k));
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
            starts[k] = outcome_of(s, L, e, l, rows[row][c], tmp[k], buf);
            gather(L, *starts[k], d, o);
            if (L.attractors) std::copy(initial[l].begin(), initial[l].end(), d.initial.begin() + o * 4);
          }
          if (L.attractors) attractors_of(s, starts.data(), d, pixel, rows[row][c]);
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
      const auto p = resolve(ps);
      e.set_params(l, p);
      e.set_state(l, start_state(s.start, box, pix, 0, &p));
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
    double recorded = plain, transient = plain;
    if (L.mle) {
      const auto ly = map_lyapunov(s);
      detail::seed_lyapunov(e, ly);
      recorded = timed(detail::recorded_mode(ly));
      // Tangent vectors ride through the transient too (run_pass).
      if (kernels::tangents_of(detail::recorded_mode(ly)) > 0) transient = recorded;
    }
    // Seconds per pixel-start of the whole map, then for what is left.
    const double N = s.integ.steps_per_rev;
    const double twin = recorded_lanes(s);
    const double per_lane = N * s.integ.transient / transient + N * s.integ.sections * twin / recorded;
    const double lane_steps_per_lane = N * (s.integ.transient + twin * s.integ.sections);
    rate = lane_steps_per_lane / per_lane;
    return (total - done) / rate;
  }
};

}  // namespace

map_outcome run_map(const map_spec& spec, backend& be, const std::string& dir_text,
                    const map_run_options& opts) {
  check_map_spec(spec);
  const fs::path dir(dir_text);
  ensure_writable_dir(dir);
  const layout L(spec);
  const std::string job = map_job_json(spec, be);
  const std::uint64_t hash = detail::job_hash(job);
  map_outcome outcome;
  outcome.tiles_total = L.tiles;

  const auto& share = opts.share;
  // A shard's folder is its own shard's: its manifest names the shard; its tiles, the job.
  const std::string manifest_job = share.shard.active() ? sharded_job(job, share.shard) : job;
  bool has_manifest = false;
  if (!share.worker) {
    const auto state = check_folder(dir_text, "map", manifest_job, {opts.resume, opts.overwrite, true});
    has_manifest = state != folder_state::empty;
    if (state == folder_state::complete) {
      outcome.status = map_status::already_complete;
      return outcome;
    }
    if (opts.resume && opts.compute && !has_manifest && opts.log) {
      std::string note = field("resume");
      note += ": no map in " + dir_text + " yet; starting it";
      opts.log(note);
    }
    begin_folder(dir_text, "map", manifest_job, opts.overwrite);
  }
  // A worker's tiles go into the folder rank 0 made before it handed out any.
  if (!share.worker) fs::create_directories(dir / "tiles");
  for (const auto& from : opts.import_tiles) import_saved_units(from, dir_text, "tiles");

  // 1: saved (or not this process's to compute); 0: to compute.
  std::vector<char> finished(L.tiles, 0);
  for (int t = 0; t < L.tiles; ++t) finished[t] = !share.shard.owns(t);
  runner run{spec, L, be, opts};
  run.box = spec.start.box.value_or(default_start_box(row_params(spec, 0).front()));
  run.total = map_lane_steps(spec);
  auto tile_steps = [&](int t) { return run.total * double(L.rows(t)) / double(spec.y.count); };
  auto tile_lanes = [&](int t) {
    return spec.continuation_x ? std::size_t(L.rows(t)) * spec.start.starts : L.lanes(t);
  };
  for (int t = 0; t < (opts.resume && !share.worker ? L.tiles : 0); ++t) {
    if (finished[t]) continue;
    std::string why;
    const auto saved = check_tile(dir, L, hash, t, &why);
    if (saved == tile_state::valid) {
      finished[t] = 1;
      ++outcome.tiles_resumed;
      run.done += tile_steps(t);
    } else if (saved == tile_state::damaged) {
      ++outcome.tiles_damaged;
      if (opts.log)
        opts.log(tile_path(dir, t).string() + " is not reused (" + why + "); recomputing tile " +
                 std::to_string(t));
    }
  }
  run.tiles_done = outcome.tiles_resumed;
  if (opts.resume && opts.log && has_manifest)
    opts.log("resuming: " + std::to_string(outcome.tiles_resumed) + " of " + std::to_string(L.tiles) +
             " tiles already saved");
  std::vector<int> pending;
  std::vector<std::size_t> pending_lanes;
  for (int t = 0; t < L.tiles; ++t)
    if (!finished[t]) pending.push_back(t), pending_lanes.push_back(tile_lanes(t));
  if (!opts.compute && !pending.empty()) {
    std::string list;
    for (std::size_t i = 0; i < pending.size() && i < 8; ++i)
      list += (i ? ", " : "") + std::to_string(pending[i]);
    throw input_error(std::to_string(pending.size()) + " of " + std::to_string(L.tiles) +
                      " tiles are missing (" + list + (pending.size() > 8 ? ", ..." : "") + ")");
  }
  if (share.claims.announce && !share.worker) share.claims.announce(pending, pending_lanes);

  if (opts.calibrate && !share.worker && run.done < run.total) {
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

  // Batches of consecutive unfinished tiles, about preferred_lanes() lanes each, and small
  // enough that a long map saves tiles at least every half minute or so (by the calibration).
  // An adaptive batch holds several pools' worth, so that settled lanes' slots have pixels to take.
  const std::size_t pools = spec.adaptive.enabled ? 4 : 1;
  std::size_t want =
      std::max<std::size_t>(1, pools * (opts.batch_lanes ? opts.batch_lanes : be.preferred_lanes()));
  if (!opts.batch_lanes && outcome.estimate_seconds > 30) {
    std::size_t left = 0;
    for (int u = 0; u < L.tiles; ++u)
      if (!finished[u]) left += tile_lanes(u);
    const double batches = std::ceil(outcome.estimate_seconds / 30);
    want = std::min(want, std::max<std::size_t>(1, std::size_t(std::ceil(double(left) / batches))));
  }
  // The next batch: consecutive unsaved tiles of this process, or the coordinator's claim.
  int t = 0;
  auto next_batch = [&] {
    if (share.claims.claim) return share.claims.claim(want);
    std::vector<int> batch;
    while (t < L.tiles && finished[t]) ++t;
    std::size_t lanes = 0;
    while (t < L.tiles && !finished[t]) {
      if (!batch.empty() && lanes + tile_lanes(t) > want) break;
      batch.push_back(t);
      lanes += tile_lanes(t++);
    }
    return batch;
  };
  for (auto batch = next_batch(); !batch.empty(); batch = next_batch()) {
    std::vector<tile_data> data;
    const bool ok = spec.prec == precision::float64 ? run.run_batch<double>(batch, data)
                                                    : run.run_batch<float>(batch, data);
    if (!ok) {
      outcome.status = map_status::interrupted;
      break;
    }
    for (const auto& d : data) {
      write_tile(dir, L, hash, d);
      finished[d.tile] = 1;
      ++run.tiles_done;
    }
    run.report(true);
    if (run.stopping()) {
      const bool all = std::count(finished.begin(), finished.end(), 1) == L.tiles && !share.claims.claim;
      outcome.status = all ? map_status::complete : map_status::interrupted;
      break;
    }
  }
  outcome.tiles_done = run.tiles_done;
  outcome.wall_seconds = run.elapsed();
  outcome.lane_steps_run = run.run_steps;
  outcome.lanes_settled = run.settled;
  // Claimed tiles stop coming when a stop was asked for: some may be left.
  if (share.claims.claim && run.stopping()) outcome.status = map_status::interrupted;
  if (outcome.status == map_status::interrupted) return outcome;
  if (share.worker || share.shard.active()) {
    outcome.status = map_status::share_done;
    return outcome;
  }
  if (share.claims.wait_saved) {
    share.claims.wait_saved();
    run.report(true);  // the last tiles the others saved
    outcome.tiles_done = run.tiles_done;
    outcome.lane_steps_run = run.run_steps;
  }

  assemble_from_tiles(spec, L, dir, hash, outcome.result);
  return outcome;
}

}  // namespace rotorsweep
