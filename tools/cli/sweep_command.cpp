// `rotorsweep bifurcation` and `rotorsweep lyapunov`: one swept parameter.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>

#include "cli.hpp"
#include "cluster.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/meta.hpp"
#include "rotorsweep/output.hpp"
#include "rotorsweep/output_folder.hpp"
#include "rotorsweep/plot.hpp"

namespace rotorsweep::cli {

namespace {

double max_scaled_difference(const bifurcation_result& a, const bifurcation_result& b) {
  double worst = 0;
  const std::size_t per = std::size_t(a.starts) * a.sections * 4;
  for (std::int64_t i = 0; i < a.count; ++i) {
    const auto scales = section_scale(a.samples[i]);
    for (std::size_t k = 0; k < per; ++k) {
      const double scale = scales[k % 4];
      const double diff = std::fabs(a.sections_data[i * per + k] - b.sections_data[i * per + k]) / scale;
      if (std::isfinite(diff)) worst = std::max(worst, diff);
    }
  }
  return worst;
}

class sweep_command final : public command {
 public:
  explicit sweep_command(bool lyapunov) : lyapunov_(lyapunov) {}

  CLI::App* add(CLI::App& app) override {
    auto* sc = lyapunov_
                   ? app.add_subcommand("lyapunov", "largest Lyapunov exponent along one swept parameter")
                   : app.add_subcommand("bifurcation", "Poincare sections along one swept parameter");
    sc->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    sc->footer(
        lyapunov_
            ? "Examples:\n"
              "  rotorsweep lyapunov --sweep omega=0.1:1.0:500 --periods 2000 --out fig2d\n"
              "  rotorsweep lyapunov --sweep omega=0.6:0.8:200 --method variational --out spectrum\n"
              "  rotorsweep lyapunov --sweep k1_over_k=10:60:100 --set omega=0.74 --method tangent "
              "--precision float --out k1\n"
              "Model parameters: rotorsweep params. Options also come from a TOML job file (--config)."
            : "Examples:\n"
              "  rotorsweep bifurcation --sweep omega=0.1:1.0:1000 --out fig2c\n"
              "  rotorsweep bifurcation --sweep omega=0.7:0.8:400 --continuation --set y0=0.01000002 "
              "--out zoom\n"
              "  rotorsweep bifurcation --sweep omega=0.3:0.9:300 --starts 8 --plot r --out starts\n"
              "Model parameters: rotorsweep params. Options also come from a TOML job file (--config).");
    sc->add_option("--sweep", sweep_,
                   std::string("NAME=FROM:TO:COUNT, inclusive ends, e.g. omega=0.1:1.0:") +
                       (lyapunov_ ? "1000" : "5000"))
        ->required();
    sc->add_flag("--continuation", spec_.continuation,
                 "seed each sample with the final state of the previous one (the paper's method)");
    add_run_options(sc, spec_.integ, spec_.start, run_, "sample");
    add_common(sc, common_, true);
    sc->add_flag("--resume", resume_,
                 "continue the sweep in --out, reusing its saved parts (settings must match)");
    sc->add_option(
        "--shard", shard_text_,
        "I/N: compute only shard I of N (every N-th part) into --out; rotorsweep merge assembles the "
        "shards' folders into the sweep");
    if (lyapunov_) {
      sc->add_option("--periods,--sections", periods_, "revolutions averaged after the transient")
          ->capture_default_str();
      sc->add_option("--eps", eps_, "twin distance in the scaled state (x/delta, v/(delta w_n))")
          ->capture_default_str();
      sc->add_option("--method", method_,
                     "twin (the paper's renormalised twin) | variational (4 tangent vectors, QR every "
                     "revolution: the full spectrum) | tangent (1 tangent vector: the largest exponent, the "
                     "cheapest)")
          ->capture_default_str();
    } else {
      sc->add_option("--sections", spec_.integ.sections, "recorded Poincare sections (phase 2 pi)")
          ->capture_default_str();
      sc->add_option("--plot", plot_,
                     "coordinate up the diagram: x | y | vx | vy | r (default y; another model: its "
                     "components' names or r, default its first)");
      sc->add_option("--period-tol", period_tol_,
                     "period detection tolerance in the scaled state (x/delta, v/(delta w_n))")
          ->capture_default_str();
      sc->add_option("--period-max", period_max_, "largest period detected (period.npy: 0 = not periodic)")
          ->capture_default_str();
      sc->add_flag("--check-convergence", check_convergence_,
                   "also run at 2N steps per revolution and report the largest section difference");
    }
    return sc;
  }

  int run(const invocation& inv) override {
    // Everything is checked before any integration starts.
    const std::string name = lyapunov_ ? "lyapunov" : "bifurcation";
    auto& spec = spec_;
    if (lyapunov_) {
      const auto lyapunov_method = parse_lyapunov_method(method_);
      if (periods_ < 1) throw input_error("--periods must be >= 1, got " + std::to_string(periods_));
      spec.integ.sections = periods_;
      spec.keep_sections = false;
      spec.lyapunov = {true, lyapunov_method, eps_};
    }
    spec.params = model_from(common_);
    spec.axis = parse_axis(sweep_, spec.params.base.model);
    check_sets_not_swept(common_, {spec.axis.name});
    spec.prec = parse_precision(common_.precision);
    apply_run_options(run_, spec.start, spec.integ, spec.params);
    const auto coord = parse_plot_coord(plot_, spec.params.base.model);
    spec.period = {period_tol_, period_max_};
    check_spec(spec);
    // The convergence run at 2N is checked now, not after the first run has taken its time.
    auto fine = spec;
    fine.integ.steps_per_rev *= 2;
    if (check_convergence_) {
      try {
        check_spec(fine);
      } catch (const input_error& e) {
        throw input_error(std::string("--check-convergence runs again at N = ") +
                          std::to_string(fine.integ.steps_per_rev) + ": " + e.message());
      }
    }
    // Under MPI every rank checks the job, rank 0 owns the folder; they agree before any work.
    const auto& mpi = cluster();
    const bool merging = merge_request().active();
    shard_ = parse_shard(shard_text_, sweep_parts(spec));
    if (shard_.active() && spec.continuation)
      throw input_error("--shard: a continuation is one chain (per start) and cannot be cut into shards");
    if (shard_.active() && check_convergence_)
      throw input_error("--shard and --check-convergence exclude each other");
    if (shard_.active() && mpi.active())
      throw input_error(
          "--shard: an MPI run shares the parts among its ranks itself; give --shard without mpirun");
    std::unique_ptr<backend> be;
    std::optional<folder_lock> lock;
    auto state = folder_state::empty;
    int verdict = 0;
    std::exception_ptr error;
    try {
      be = merging ? recorded_backend(merge_request().backend) : backend_from(common_);
      check_table_fits(*be, (check_convergence_ ? fine : spec).integ.steps_per_rev, spec.params.base.blades);
      if (mpi.rank == 0) {
        ensure_writable_dir(common_.out);
        // Held until the outputs are written: one run at a time writes a folder.
        lock.emplace(common_.out);
        state =
            check_folder(common_.out, name, manifest_job(*be), {resume_ || merging, common_.overwrite, true});
      }
    } catch (const input_error&) {
      error = std::current_exception();
      verdict = 2;
    }
    constexpr int finished = 3;
    verdict = agree_to_start(verdict == 0 && state == folder_state::complete ? finished : verdict);
    if (error) std::rethrow_exception(error);
    if (verdict == finished) {
      if (mpi.rank != 0) return 0;
      note("%s already holds this finished %s; nothing to do\n", common_.out.c_str(), name.c_str());
      remove_sweep_parts(common_.out);
      return 0;
    }
    if (verdict != 0) return verdict;
    // Independent samples are shared among the ranks part by part; a continuation is one
    // chain (per start), which rank 0 runs alone.
    const bool shared = mpi.active() && !spec.continuation && !check_convergence_;
    if (mpi.rank != 0 && !shared) return 0;
    if (mpi.rank != 0) hooks().quiet = true;
    if (mpi.rank == 0) {
      if (resume_ && state == folder_state::empty)
        note("--resume: no %s in %s yet; starting it\n", name.c_str(), common_.out.c_str());
      begin_folder(common_.out, name, manifest_job(*be), common_.overwrite);
      if (mpi.active() && !shared)
        note("%s on %d MPI ranks: %s runs on rank 0 alone, the others have nothing to do\n", name.c_str(),
             mpi.size, spec.continuation ? "a continuation is one chain per start" : "--check-convergence");
    }
    const std::string where = shared            ? " on " + std::to_string(mpi.size) + " MPI ranks, each"
                              : shard_.active() ? ", shard " + shard_.text() + ","
                                                : "";
    if (!merging)
      note("%s %s: %lld samples x %d start%s, %s lane-steps%s on %s (%s, %d %s, %s)\n", name.c_str(),
           spec.axis.name.c_str(), static_cast<long long>(spec.axis.count), spec.start.starts,
           spec.start.starts > 1 ? "s" : "", human(planned_lane_steps(spec)).c_str(), where.c_str(),
           be->name().c_str(), be->instruction_set().c_str(), be->threads(),
           be->name() == "cuda" ? "GPU(s)" : "threads", to_string(spec.prec).c_str());
    progress_line progress;
    sweep_run_options ro;
    ro.dir = common_.out;
    ro.resume = resume_ || merging;
    ro.stop = &stop_requested;
    ro.log = [&](const std::string& m) { note("%s\n", m.c_str()); };
    ro.share.shard = shard_;
    ro.compute = !merging;
    ro.import_parts = merge_request().dirs;
    const auto share = shared ? make_tile_share(common_.out, &stop_requested, "part") : nullptr;
    if (share) {
      ro.share.claims = share->claims();
      ro.share.worker = mpi.rank != 0;
    }
    // Until the outputs are written, as for maps: a stop keeps the finished parts.
    const stop_signals guard;
    sweep_outcome outcome;
    bifurcation_result result;
    try {
      result = run_bifurcation(spec, *be, std::ref(progress), ro, &outcome);
    } catch (const std::exception& e) {
      if (share && mpi.rank != 0) share->fail(e.what());
      if (share && mpi.rank == 0) share->leave();
      throw;
    }
    if (share) share->leave();
    if (outcome.share_done && shard_.active()) {
      // A shard's folder says how it was made, for merge (the job file's options inlined).
      record_invocation(common_.out, job_words(inv), outcome.parts);
      note(
          "shard %s done: its parts saved in %s; when every shard is done: rotorsweep merge SHARD_DIR... "
          "--out DIR\n",
          shard_.text().c_str(), common_.out.c_str());
    }
    if (outcome.share_done) return 0;
    if (resume_ && !merging && outcome.parts_resumed > 0)
      note("resumed %d of %d parts saved in %s\n", outcome.parts_resumed, outcome.parts, common_.out.c_str());
    if (!outcome.complete) {
      note("interrupted: finished parts saved in %s; run the same command with --resume to continue\n",
           common_.out.c_str());
      return 130;
    }
    run_context ctx{name, merging ? merge_request().command_line : inv.text(), common_.preset,
                    to_string(coord)};
    if (check_convergence_) {
      note("convergence check at N = %d\n", fine.integ.steps_per_rev);
      progress_line p2;
      const auto r2 = run_bifurcation(fine, *be, std::ref(p2));
      ctx.convergence_max_diff = max_scaled_difference(result, r2);
      note("largest section difference N vs 2N: %.3g (scaled state)\n", ctx.convergence_max_diff);
    }
    if (lyapunov_)
      write_lyapunov_outputs(common_.out, spec, result, *be, ctx);
    else
      write_bifurcation_outputs(common_.out, spec, result, *be, ctx, coord);
    finish_folder(common_.out);
    remove_sweep_parts(common_.out);
    if (merging) {
      note("merge done: %d parts from %zu shards -> %s\n", outcome.parts, merge_request().dirs.size(),
           common_.out.c_str());
      return 0;
    }
    std::size_t flagged = 0;
    for (double f : result.values[observable::flag]) flagged += f != 0;
    note(
        "%s %s: %lld samples x %d starts, %s lane-steps in %.2f s (%s lane-steps/s, %s %s, "
        "%d threads)%s -> %s\n",
        name.c_str(), spec.axis.name.c_str(), static_cast<long long>(result.count), result.starts,
        human(outcome.lane_steps_run).c_str(), result.wall_seconds,
        human(outcome.lane_steps_run / std::max(result.wall_seconds, 1e-9)).c_str(), be->name().c_str(),
        to_string(spec.prec).c_str(), be->threads(),
        flagged ? (", " + std::to_string(flagged) + " lanes flagged").c_str() : "", common_.out.c_str());
    return 0;
  }

 private:
  bool lyapunov_;
  common_opts common_;
  run_opts run_;
  bifurcation_spec spec_;
  std::string sweep_, plot_;  // empty: y of the rotor, a plain model's first component
  bool check_convergence_ = false, resume_ = false;
  double period_tol_ = 1e-6;
  int period_max_ = 32;
  int periods_ = 10000;
  double eps_ = 1e-9;
  std::string method_ = "twin";
  std::string shard_text_;
  shard_spec shard_;

  // The manifest's identity: the job's, with the shard where it is one.
  std::string manifest_job(const backend& be) const {
    const auto job = sweep_job_json(spec_, be);
    return shard_.active() ? sharded_job(job, shard_) : job;
  }
};

}  // namespace

std::unique_ptr<command> make_sweep_command(bool lyapunov) {
  return std::make_unique<sweep_command>(lyapunov);
}

}  // namespace rotorsweep::cli
