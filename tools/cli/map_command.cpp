// `rotorsweep map`: a dense 2-D parameter map, resumable.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <functional>
#include <optional>

#include "cli.hpp"
#include "cluster.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/map.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/output_folder.hpp"

namespace rotorsweep::cli {

namespace {

std::string map_progress_text(const map_progress& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "map: tiles %d/%d  %5.1f%%  %s/%s lane-steps  %s lane-steps/s  ETA %s",
                p.tiles_done, p.tiles_total,
                p.lane_steps_total > 0 ? 100.0 * p.lane_steps_done / p.lane_steps_total : 100.0,
                human(p.lane_steps_done).c_str(), human(p.lane_steps_total).c_str(),
                human(p.lane_steps_per_second).c_str(), clock_text(p.eta_seconds).c_str());
  return buf;
}

// On a terminal a refreshing line; otherwise a line every 10 s and one per saved batch.
class map_progress_printer {
 public:
  void operator()(const map_progress& p) {
    if (hooks().progress) hooks().progress(p.lane_steps_done, p.lane_steps_total);
    if (hooks().quiet) return;
    if (!pace_.due(p.batch_finished) && !(p.batch_finished && !pace_.tty)) return;
    if (!pace_.tty) {
      note("%s\n", map_progress_text(p).c_str());
      return;
    }
    std::fprintf(stderr, "\r%s   ", map_progress_text(p).c_str());
    open_ = true;
    std::fflush(stderr);
  }
  void end_line() {
    if (open_) std::fputc('\n', stderr);
    open_ = false;
  }

 private:
  progress_pace pace_;
  bool open_ = false;
};

class map_command final : public command {
 public:
  map_command() { spec_.integ.sections = 1000; }

  CLI::App* add(CLI::App& app) override {
    auto* map = app.add_subcommand("map", "2-D parameter map of per-pixel observables (resumable)");
    map->footer(
        "Examples:\n"
        "  rotorsweep map --x omega=0.3:0.9:256 --y y0=0.0100000048:0.0100002:256 --steps-per-rev 1024 "
        "--out omy0\n"
        "  rotorsweep map --x omega=0.3:0.9:256 --y k1_over_k=10:60:128 --observables mle,period,amplitude "
        "--starts 4 --out omk1\n"
        "  rotorsweep map --x omega=0.3:0.9:256 --y y0=0.0100000048:0.0100002:256 --resume --out omy0\n"
        "Model parameters: rotorsweep params. A killed map continues with --resume.");
    map->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    map->add_option("--x", x_, "NAME=FROM:TO:NX across, e.g. omega=0.1:1.0:256")->required();
    map->add_option("--y", y_, "NAME=FROM:TO:NY up, e.g. y0=0.0100000048:0.0100002:256")->required();
    map->add_option("--observables", observables_,
                    "comma-separated: " + observable_names() + " (one integration)")
        ->capture_default_str();
    map->add_option("--continuation", continuation_, "x: each row is a chain along x (the paper's method)");
    map->add_option("--sections,--periods", spec_.integ.sections,
                    "revolutions recorded after the transient: the averaging length of mle and the observers")
        ->capture_default_str();
    add_run_options(map, spec_.integ, spec_.start, run_, "pixel");
    map->add_option("--eps", eps_, "twin distance in the scaled state (x/delta, v/(delta w_n))")
        ->capture_default_str();
    map->add_option(
           "--method", method_,
           "mle by twin (the paper's) | variational (also spectrum.npy) | tangent (1 tangent vector, "
           "the cheapest)")
        ->capture_default_str();
    map->add_option("--period-tol", spec_.period.tol, "period detection tolerance in the scaled state")
        ->capture_default_str();
    map->add_option("--period-max", spec_.period.max_period,
                    "largest period detected (period.npy: 0 = not periodic)")
        ->capture_default_str();
    map->add_option("--period-window", spec_.period_window,
                    "last sections used for periods and attractors (0 = min(sections, 4 x period-max))")
        ->capture_default_str();
    map->add_option("--attractor-tol", spec_.attractor_tol,
                    "scaled distance below which two starts share an orbit")
        ->capture_default_str();
    adaptive_opt_ =
        map->add_option(
               "--adaptive", adaptive_,
               "on: a pixel whose sections repeat (period <= --settle-max-period) stops early, its "
               "exponents from the Floquet multipliers of one period, and frees its lane for the next "
               "pixel; off: every pixel runs all its revolutions (docs/numerics.md)")
            ->check(CLI::IsMember({"on", "off"}))
            ->capture_default_str();
    map->add_option("--settle-tol", spec_.adaptive.tol,
                    "settling: sections p revolutions apart agree to this, relative to the orbit's size "
                    "(scaled state)")
        ->capture_default_str();
    map->add_option("--settle-max-period", spec_.adaptive.max_period, "settling: largest period that settles")
        ->capture_default_str();
    map->add_option("--settle-repeats", spec_.adaptive.repeats,
                    "settling: consecutive section pairs that must agree")
        ->capture_default_str();
    map->add_option("--tile-rows", spec_.tile_rows, "grid rows per saved tile (0 = about 4096 pixel-starts)")
        ->capture_default_str();
    map->add_option("--batch-lanes", batch_,
                    "lanes per backend call (0 = what the backend prefers: ~4096 on the "
                    "CPU, ~2 x 2048 per SM on a GPU); results do not depend on it")
        ->capture_default_str();
    map->add_flag("--resume", resume_,
                  "continue the map in --out, skipping its saved tiles (settings must match)");
    map->add_flag("--log", log_, "log colour scale for amplitude, max_force and contact_fraction images");
    map->add_option(
        "--shard", shard_text_,
        "I/N: compute only shard I of N (every N-th tile) into --out; rotorsweep merge assembles the "
        "shards' folders into the map");
    add_common(map, common_, true);
    return map;
  }

  int run(const invocation& inv) override {
    const auto& mpi = cluster();
    const bool merging = merge_request().active();
    std::optional<folder_lock> lock;
    std::unique_ptr<backend> be;
    // Every rank checks the job, rank 0 the folder too; under MPI they agree before any work
    // (an error anywhere stops every rank, and one rank says why).
    int verdict = 0;
    std::exception_ptr error;
    try {
      be = prepare(lock);
      if (!be) verdict = finished_verdict;
    } catch (const input_error&) {
      error = std::current_exception();
      verdict = 2;
    }
    verdict = agree_to_start(verdict);
    if (error) std::rethrow_exception(error);
    if (verdict == finished_verdict) return mpi.rank == 0 ? nothing_to_do() : 0;
    if (verdict != 0) return verdict;
    if (mpi.rank != 0) hooks().quiet = true;

    map_progress_printer printer;
    map_run_options ro;
    ro.resume = resume_ || merging;
    ro.overwrite = common_.overwrite;
    ro.batch_lanes = static_cast<std::size_t>(batch_);
    ro.stop = &stop_requested;
    ro.progress = std::ref(printer);
    ro.log = [&](const std::string& m) {
      printer.end_line();
      note("%s\n", input_error::render(m, true).c_str());
    };
    ro.share.shard = shard_;
    ro.compute = !merging;
    ro.import_tiles = merge_request().dirs;
    const auto share = make_tile_share(common_.out, &stop_requested);
    if (share) {
      ro.share.claims = share->claims();
      ro.share.worker = mpi.rank != 0;
    }
    if (!merging) header(*be);
    // The handler stays until the outputs are written (the guard's scope): a stop asked for
    // after the last tile lets them be written (a second signal still stops at once), rather
    // than killing the process silently between its tiles and its files.
    const stop_signals guard;
    map_outcome outcome;
    try {
      outcome = run_map(spec_, *be, common_.out, ro);
    } catch (const std::exception& e) {
      if (share && mpi.rank != 0) share->fail(e.what());
      if (share && mpi.rank == 0) share->leave();
      throw;
    }
    if (share) share->leave();
    printer.end_line();
    const int status = finish(inv, *be, outcome);
    if (share && mpi.rank == 0 && status == 0) note("tiles per rank: %s\n", share->balance().c_str());
    return status;
  }

 private:
  static constexpr int finished_verdict = 3;  // the folder holds this finished map

  // The job checked and its backend made; rank 0 also locks and checks the folder. Null
  // when the folder already holds this finished map.
  std::unique_ptr<backend> prepare(std::optional<folder_lock>& lock) {
    if (batch_ < 0) throw input_error("--batch-lanes must be >= 0 (0 = automatic)");
    spec_.params = model_from(common_);
    spec_.x = parse_axis(x_, spec_.params.base.model);
    spec_.y = parse_axis(y_, spec_.params.base.model);
    check_sets_not_swept(common_, {spec_.x.name, spec_.y.name});
    spec_.observables = parse_observables(observables_);
    if (!continuation_.empty() && continuation_ != "x")
      throw input_error("--continuation: only x is supported (each row is a chain along x), got '" +
                        continuation_ + "'");
    spec_.continuation_x = continuation_ == "x";
    // On by default for independent pixels; a continuation map runs off unless asked.
    const bool asked = adaptive_opt_ && adaptive_opt_->count() > 0;
    spec_.adaptive.enabled = adaptive_ == "on" && (asked || !spec_.continuation_x);
    spec_.prec = parse_precision(common_.precision);
    spec_.lyapunov = {spec_.observes(observable::mle), parse_lyapunov_method(method_), eps_};
    apply_run_options(run_, spec_.start, spec_.integ, spec_.params);
    check_map_spec(spec_);
    shard_ = parse_shard(shard_text_, spec_.tile_count());
    if (shard_.active() && cluster().active())
      throw input_error(
          "--shard: an MPI run shares the tiles among its ranks itself; give --shard without mpirun");
    auto be = merge_request().active() ? recorded_backend(merge_request().backend) : backend_from(common_);
    check_table_fits(*be, spec_.integ.steps_per_rev, spec_.params.base.blades);
    if (cluster().rank != 0) return be;
    ensure_writable_dir(common_.out);
    // Held until the outputs are written: one run at a time writes a folder.
    lock.emplace(common_.out);
    // The folder is checked here too, so that its errors come before the header line.
    const auto job = map_job_json(spec_, *be);
    if (check_folder(common_.out, "map", shard_.active() ? sharded_job(job, shard_) : job,
                     {resume_ || merge_request().active(), common_.overwrite, true}) ==
        folder_state::complete)
      return nullptr;
    return be;
  }

  int nothing_to_do() {
    remove_finished_tiles(common_.out);
    note("%s already holds this finished map; nothing to do\n", common_.out.c_str());
    return 0;
  }

  void header(const backend& be) {
    const auto& mpi = cluster();
    const std::string where = mpi.active() ? " on " + std::to_string(mpi.size) + " MPI ranks, each" : "";
    const std::string part = shard_.active() ? ", shard " + shard_.text() : "";
    note("map %s x %s: %lld x %lld pixels x %d start%s, %d tiles%s, %s lane-steps%s on %s (%s, %d %s, %s)\n",
         spec_.x.name.c_str(), spec_.y.name.c_str(), static_cast<long long>(spec_.x.count),
         static_cast<long long>(spec_.y.count), spec_.start.starts, spec_.start.starts > 1 ? "s" : "",
         spec_.tile_count(), part.c_str(), human(map_lane_steps(spec_)).c_str(), where.c_str(),
         be.name().c_str(), be.instruction_set().c_str(), be.threads(),
         be.name() == "cuda" ? "GPU(s)" : "threads", to_string(spec_.prec).c_str());
  }

  // The outputs, or why there are none yet.
  int finish(const invocation& inv, const backend& be, map_outcome& outcome) {
    if (outcome.status == map_status::already_complete) return nothing_to_do();
    if (outcome.status == map_status::interrupted) {
      note("interrupted: %d of %d tiles saved in %s; run the same command with --resume to continue\n",
           outcome.tiles_done, outcome.tiles_total, common_.out.c_str());
      return 130;
    }
    if (outcome.status == map_status::share_done) {
      // A shard's folder says how it was made, for merge (the job file's options inlined).
      if (shard_.active()) record_invocation(common_.out, job_words(inv), outcome.tiles_total);
      if (shard_.active())
        note(
            "shard %s done: %d of its tiles saved in %s; when every shard is done: rotorsweep merge "
            "SHARD_DIR... --out DIR\n",
            shard_.text().c_str(), outcome.tiles_done + outcome.tiles_resumed, common_.out.c_str());
      return 0;
    }
    const bool merging = merge_request().active();
    map_context ctx{merging ? merge_request().command_line : inv.text(), common_.preset, log_};
    write_map_outputs(common_.out, spec_, outcome, be, ctx);
    finish_map_dir(common_.out);
    std::size_t flagged = 0;
    for (double f : outcome.result.values[observable::flag]) flagged += f != 0;
    if (merging) {
      note("merge done: %d tiles from %zu shards -> %s\n", outcome.tiles_total, merge_request().dirs.size(),
           common_.out.c_str());
      return 0;
    }
    note("map done: %d tiles (%d resumed), %s lane-steps in %.2f s (%s lane-steps/s)%s -> %s\n",
         outcome.tiles_total, outcome.tiles_resumed, human(outcome.lane_steps_run).c_str(),
         outcome.wall_seconds, human(outcome.lane_steps_run / std::max(outcome.wall_seconds, 1e-9)).c_str(),
         flagged ? (", " + std::to_string(flagged) + " lanes flagged").c_str() : "", common_.out.c_str());
    return 0;
  }

  common_opts common_;
  run_opts run_;
  map_spec spec_;
  std::string x_, y_, observables_ = "mle,period", continuation_;
  bool resume_ = false, log_ = false;
  long long batch_ = 0;
  double eps_ = 1e-9;
  std::string method_ = "twin";
  std::string adaptive_ = "on";
  CLI::Option* adaptive_opt_ = nullptr;
  std::string shard_text_;
  shard_spec shard_;
};

}  // namespace

std::unique_ptr<command> make_map_command() { return std::make_unique<map_command>(); }

}  // namespace rotorsweep::cli
