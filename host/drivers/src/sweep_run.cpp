// Running a one-parameter sweep: independent samples in batches of parts, or one chain per
// start through the samples (continuation), parts saved as they finish and reused on resume.
#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <string>

#include "job_identity.hpp"
#include "pass.hpp"
#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/models.hpp"
#include "rotorsweep/output_folder.hpp"
#include "sweep_parts.hpp"

namespace rotorsweep {

namespace fs = std::filesystem;

namespace {

template <class T>
void gather(const ensemble<T>& e, std::size_t lane, std::size_t out, const bifurcation_spec& spec,
            bifurcation_result& r) {
  const int S = e.sections;
  const T* src = e.section_data.data() + lane * S * 4;
  std::copy(src, src + S * 4, r.sections_data.begin() + out * S * 4);
  std::array<double, 4> spectrum{};
  const auto v = detail::observables_of(e, lane, spec.lyapunov, spec.integ.sections,
                                        r.samples[out / r.starts], &spectrum);
  for (const auto& o : observable_table())
    if (o.id != observable::period && r.values.has(o.id)) r.values[o.id][out] = v[int(o.id)];
  if (spec.lyapunov.spectrum()) std::copy(spectrum.begin(), spectrum.end(), r.spectrum.begin() + out * 4);
}

template <class T>
struct sweep_runner {
  const bifurcation_spec& spec;
  backend& be;
  const progress_fn& progress;
  const sweep_run_options& opts;
  sweep_outcome& outcome;
  bifurcation_result& r;
  detail::part_plan plan{spec};
  std::uint64_t job = 0;
  trig_table<T> table = trig_table<T>::make(spec.integ.steps_per_rev, r.samples[0].blades);
  double total = planned_lane_steps(spec), done = 0;

  int K() const { return spec.start.starts; }
  bool stopping() const { return opts.stop && opts.stop->load(); }
  double part_steps(std::int64_t p) const { return total * double(plan.count(p)) / double(plan.samples); }
  std::array<double, 4> start_of(std::size_t sample, int k) const {
    const double* s = r.initial_states.data() + (sample * K() + k) * 4;
    return {s[0], s[1], s[2], s[3]};
  }
  ensemble<T> make_ensemble(std::size_t lanes) const {
    ensemble<T> e;
    e.configure(r.samples[0]);
    e.resize(lanes, spec.keep_sections ? spec.integ.sections : 0, spec.integ.steps_per_rev);
    e.stepping = spec.integ.contact_steps;
    return e;
  }
  bool pass(ensemble<T>& e) {
    return detail::run_pass(
        e, table, be, spec.integ, spec.lyapunov, spec.integ.transient, [&] { return stopping(); },
        [&](double steps) {
          done += steps;
          outcome.lane_steps_run += steps;
          // Parts the other ranks saved count for the whole job's progress.
          if (opts.share.claims.saved_elsewhere)
            for (int p : opts.share.claims.saved_elsewhere())
              done += part_steps(p), outcome.lane_steps_run += part_steps(p);
          if (progress) progress(done, total);
        });
  }
  void save(std::int64_t p) {
    if (!opts.dir.empty()) detail::write_part(opts.dir, job, plan, p, spec, r);
  }
  // Part p from its file, when resuming and it is there and intact.
  bool reuse(std::int64_t p) {
    if (opts.dir.empty() || !opts.resume) return false;
    std::string why;
    const auto state = detail::read_part(opts.dir, job, plan, p, spec, r, &why);
    if (state == detail::part_state::damaged) {
      ++outcome.parts_damaged;
      if (opts.log)
        opts.log(detail::part_path(opts.dir, p).string() + " is not reused (" + why + "); recomputing part " +
                 std::to_string(p));
    }
    if (state != detail::part_state::valid) return false;
    ++outcome.parts_resumed;
    done += part_steps(p);
    return true;
  }

  // Parts p0..p1-1 integrated together and saved. False when stopped.
  bool run_parts(std::int64_t p0, std::int64_t p1) {
    std::size_t lanes = 0;
    for (std::int64_t q = p0; q < p1; ++q) lanes += static_cast<std::size_t>(plan.count(q)) * K();
    const std::size_t out0 = static_cast<std::size_t>(plan.first(p0)) * K();
    auto e = make_ensemble(lanes);
    for (std::size_t l = 0; l < lanes; ++l) {
      e.set_params(l, r.samples[(out0 + l) / K()]);
      e.set_state(l, start_of((out0 + l) / K(), int((out0 + l) % K())));
    }
    e.fill_padding();
    if (!pass(e)) return false;
    for (std::size_t l = 0; l < lanes; ++l) gather(e, l, out0 + l, spec, r);
    for (std::int64_t q = p0; q < p1; ++q) save(q);
    return !stopping();
  }

  // Independent samples: consecutive unfinished parts batched up to the backend's preferred
  // lanes (or as a coordinator hands them out); lanes never affect each other, so the
  // batches change no byte.
  bool run_independent() {
    const auto& share = opts.share;
    for (const auto& from : opts.import_parts) import_saved_units(from, opts.dir, "parts");
    // 1: saved (or not this shard's), 0: to compute.
    std::vector<char> finished(static_cast<std::size_t>(plan.parts), 0);
    for (std::int64_t p = 0; p < plan.parts && !share.worker; ++p)
      finished[p] = !share.shard.owns(p) || reuse(p);
    if (!opts.compute) {
      std::string list;
      int missing = 0;
      for (std::int64_t p = 0; p < plan.parts; ++p)
        if (!finished[p] && missing++ < 8) list += (list.empty() ? "" : ", ") + std::to_string(p);
      if (missing)
        throw input_error(std::to_string(missing) + " of " + std::to_string(plan.parts) +
                          " parts are missing (" + list + (missing > 8 ? ", ..." : "") + ")");
    }
    const std::size_t want = std::max<std::size_t>(1, be.preferred_lanes());
    if (share.claims.claim) {
      if (share.claims.announce && !share.worker) {
        std::vector<int> pending;
        std::vector<std::size_t> lanes;
        for (std::int64_t p = 0; p < plan.parts; ++p)
          if (!finished[p]) pending.push_back(int(p)), lanes.push_back(std::size_t(plan.count(p)) * K());
        share.claims.announce(pending, lanes);
      }
      for (auto batch = share.claims.claim(want); !batch.empty(); batch = share.claims.claim(want)) {
        if (!run_parts(batch.front(), batch.back() + 1)) return false;
        for (int p : batch) finished[p] = 2;
      }
      if (stopping()) return false;
      if (share.worker) return outcome.share_done = true;
      share.claims.wait_saved();
      if (share.claims.saved_elsewhere)  // the last parts the others saved
        for (int p : share.claims.saved_elsewhere())
          done += part_steps(p), outcome.lane_steps_run += part_steps(p);
      // The other ranks' parts, from the files they saved.
      for (std::int64_t p = 0; p < plan.parts; ++p) {
        std::string why;
        if (!finished[p] &&
            detail::read_part(opts.dir, job, plan, p, spec, r, &why) != detail::part_state::valid)
          throw std::runtime_error("part " + std::to_string(p) + " of the sweep is not readable in " +
                                   opts.dir + (why.empty() ? "" : " (" + why + ")"));
      }
      return true;
    }
    for (std::int64_t p = 0; p < plan.parts;) {
      if (finished[p]) {
        ++p;
        continue;
      }
      const std::int64_t p0 = p;
      std::size_t lanes = 0;
      while (p < plan.parts && !finished[p] && (p == p0 || lanes + plan.count(p) * K() <= want))
        lanes += static_cast<std::size_t>(plan.count(p++)) * K();
      if (!run_parts(p0, p)) return false;
    }
    if (share.shard.active()) outcome.share_done = true;
    return true;
  }

  // Continuation: one chain per start; a chain that ran away restarts from its start state.
  // A resume continues after the leading saved parts, from the chain's saved next start.
  bool run_continuation() {
    std::int64_t p = 0;
    while (p < plan.parts && reuse(p)) ++p;
    auto e = make_ensemble(static_cast<std::size_t>(K()));
    const auto from = static_cast<std::size_t>(plan.first(p));
    const auto count = static_cast<std::size_t>(plan.samples);
    for (int k = 0; k < K() && from > 0; ++k) {
      e.set_state(k, start_of(from, k));
      e.flag[k] = r.values[observable::flag][(from - 1) * K() + k] != 0;
    }
    for (std::size_t i = from; i < count; ++i) {
      for (int k = 0; k < K(); ++k) {
        e.set_params(k, r.samples[i]);
        if (i == 0 || e.flag[k]) e.set_state(k, start_of(0, k));
        e.flag[k] = 0;
      }
      e.fill_padding();
      if (!pass(e)) return false;
      for (int k = 0; k < K(); ++k) {
        gather(e, k, i * K() + k, spec, r);
        // Later samples of the chain start where this one ended (also in initial_states).
        if (i + 1 < count) {
          double* next = r.initial_states.data() + ((i + 1) * K() + k) * 4;
          const auto s = e.state(k);
          std::copy(s.begin(), s.end(), next);
        }
      }
      if (std::int64_t(i) + 1 == plan.first(p) + plan.count(p)) {
        save(p++);
        if (stopping() && i + 1 < count) return false;
      }
    }
    return true;
  }
};

}  // namespace

bifurcation_result run_bifurcation(const bifurcation_spec& spec, backend& be, const progress_fn& progress,
                                   const sweep_run_options& opts, sweep_outcome* outcome_out) {
  check_spec(spec);
  bifurcation_result r;
  r.samples = sample_params(spec.params, spec.axis);
  r.axis_values = spec.axis.values();
  r.count = spec.axis.count;
  r.starts = spec.start.starts;
  r.sections = spec.integ.sections;
  const std::size_t out = static_cast<std::size_t>(r.count) * r.starts;
  if (!spec.keep_sections) r.sections = 0;
  r.sections_data.assign(out * r.sections * 4, 0.0);
  const bool force = model_of(spec.params.base).has_force;
  for (const auto& o : observable_table())
    if (computed(o.id, spec.lyapunov.enabled, spec.keep_sections) && (force || !needs_contact_force(o.id)))
      r.values.allocate(o.id, out);
  if (spec.lyapunov.spectrum()) r.spectrum.assign(out * 4, 0.0);
  r.initial_states = start_states(spec, r.samples);
  sweep_outcome local;
  sweep_outcome& outcome = outcome_out ? *outcome_out : local;
  outcome = {};
  const auto t0 = std::chrono::steady_clock::now();
  auto run = [&](auto zero) {
    using T = decltype(zero);
    sweep_runner<T> s{spec, be, progress, opts, outcome, r};
    s.job = detail::fnv1a(sweep_job_json(spec, be));
    outcome.parts = static_cast<int>(s.plan.parts);
    return spec.continuation ? s.run_continuation() : s.run_independent();
  };
  outcome.complete = spec.prec == precision::float64 ? run(double{}) : run(float{});
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.lane_steps = planned_lane_steps(spec);
  r.lane_steps_run = outcome.lane_steps_run;
  if (outcome.complete && r.values.has(observable::period)) {
    const auto periods = detect_periods(r.sections_data, r.sections, r.samples, r.starts, spec.period);
    std::copy(periods.begin(), periods.end(), r.values[observable::period].begin());
  }
  return r;
}

int sweep_parts(const bifurcation_spec& spec) { return static_cast<int>(detail::part_plan(spec).parts); }

void remove_sweep_parts(const std::string& dir) {
  std::error_code ec;
  fs::remove_all(fs::path(dir) / "parts", ec);
}

}  // namespace rotorsweep
