"""The paper's figures in one command: `python -m rotorsweep.paper [--out docs/figures]`.

Regenerates Thiery & Aidanpää (2012) Figs. 2(c,d), 5, 6 and 7(a,b), the Ω × y0 map of λ_max
and a ξ × k1/k map at Ω = 0.74 on the best backend present, prints the expected time first
(from a short pilot of every job), then the paper's statements beside what rotorsweep finds
(landmarks.json and landmarks.md in the output folder). docs/paper.md discusses them.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import tempfile
import time

from . import _landmarks
from ._paper_figures import FIGURES
from .api import _engine, bifurcation, lyapunov, map

# Every job: the function and its options at each size (a continuation is one serial chain,
# which a CPU core runs faster than a GPU thread: _backend_for). Sizes: paper = the paper's own
# settings where it states them; quick = a quarter of every axis and shorter averages; tiny =
# seconds, for the tests.
LAMBDA = dict(steps_per_rev=1024, contact_steps="split", transient=100)


def _jobs(size: str) -> dict:
    s = {"paper": 1.0, "quick": 0.25, "tiny": 0.0}[size]

    def n(paper: int, tiny: int) -> int:
        return tiny if s == 0 else max(tiny, int(round(paper * s)))

    small = dict(transient=5, steps_per_rev=256) if s == 0 else {}
    lam = dict(LAMBDA, transient=5, steps_per_rev=256) if s == 0 else LAMBDA
    sections = 8 if s == 0 else 100
    def periods(paper: int) -> int:
        return 10 if s == 0 else paper if s == 1 else max(500, int(paper * s))

    fig5 = dict(sweep=("omega", 0.1, 1.0, n(1000, 6)), continuation=True, sections=sections, **small)
    return {
        "fig2c": (bifurcation, dict(sweep=("omega", 0.1, 1.0, n(5000, 8)), continuation=True,
                                    sections=sections, **small)),
        "fig2d": (lyapunov, dict(sweep=("omega", 0.1, 1.0, n(500, 6)), periods=periods(10000), **lam)),
        "fig5a": (bifurcation, dict(fig5, set={"k1": 1.5e3})),
        "fig5b": (bifurcation, dict(fig5, set={"k1": 1.5e4})),
        "fig5c": (bifurcation, dict(fig5, set={"k1": 1.5e6})),
        "fig5d": (bifurcation, dict(fig5, preset="paper-exp")),
        "fig7a": (bifurcation, dict(sweep=("k1_over_k", 1, 200, n(1000, 6)), starts=4, sections=sections,
                                    set={"omega": 0.74}, **small)),
        "fig7b": (bifurcation, dict(sweep=("xi", 0.01, 0.3, n(1000, 6)), starts=4, sections=sections,
                                    set={"omega": 0.74}, **small)),
        "k1_lambda": (lyapunov, dict(sweep=("k1_over_k", 1, 200, n(797, 6)), starts=4, periods=periods(1000),
                                     set={"omega": 0.74}, **lam)),
        "xi_lambda": (lyapunov, dict(sweep=("xi", 0.01, 0.3, n(291, 6)), starts=4, periods=periods(1000),
                                     set={"omega": 0.74}, **lam)),
        "map_omega_y0": (map, dict(x=("omega", 0.1, 1.0, n(256, 6)), y=("y0", 0.01, 0.0100002, n(256, 5)),
                                   observables="mle,period", sections=periods(1000), **lam)),
        "map_xi_k1": (map, dict(x=("k1_over_k", 20, 80, n(121, 6)), y=("xi", 0.02, 0.2, n(73, 5)),
                                observables="mle,period", sections=periods(1000), set={"omega": 0.74}, **lam)),
    }


def _pilot_options(options: dict, recorded: int) -> dict:
    """The same lanes for 1 + `recorded` revolutions: the job's rate at a small part of its work."""
    pilot = dict(options, transient=1)
    for key in ("sections", "periods"):
        if key in pilot:
            pilot[key] = recorded
    return pilot


def _revolutions(options: dict) -> int:
    return int(options.get("transient", 100)) + int(options.get("sections", options.get("periods", 100)))


def _backend_for(options: dict, backend: str) -> str:
    if backend != "auto":
        return backend
    return "simd" if options.get("continuation") else "auto"


def _run(fn, options: dict, out: pathlib.Path, backend: str):
    opts = dict(options, backend=_backend_for(options, backend))
    return fn(out=out, resume=out.exists(), progress=False, **opts)


def _clock(seconds: float) -> str:
    seconds = max(0.0, seconds)
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.1f} min"


def _estimate(jobs: dict, backend: str, scratch: pathlib.Path) -> dict:
    """Seconds per job: two pilots of 3 and 9 revolutions timed, their line (a fixed cost and a
    cost per revolution) carried to the job's revolutions."""
    estimate = {}
    for name, (fn, options) in jobs.items():
        times = []
        for recorded in (2, 8):
            t0 = time.perf_counter()
            _run(fn, _pilot_options(options, recorded), scratch / f"{name}-{recorded}", backend)
            times.append(time.perf_counter() - t0)
        per_rev = (times[1] - times[0]) / 6
        if per_rev <= 0:  # too short to tell the fixed cost apart
            per_rev, fixed = times[1] / 9, 0.0
        else:
            fixed = max(0.0, times[0] - 3 * per_rev)
        estimate[name] = fixed + per_rev * _revolutions(options)
    return estimate


def reproduce(out, *, size: str = "paper", backend: str = "auto", runs=None, only=None, formats=("png",),
              log=print) -> dict:
    """Runs the jobs (kept in `runs` when given: a rerun reuses finished ones), draws the
    figures into `out` and returns the landmarks."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = _jobs(size)
    wanted = set(only or FIGURES)
    unknown = wanted - set(FIGURES)
    if unknown:
        raise ValueError(f"unknown figure(s) {', '.join(sorted(unknown))}; known: {', '.join(FIGURES)}")
    needed = sorted({j for f in wanted for j in FIGURES[f][0]}, key=list(jobs).index)
    jobs = {name: jobs[name] for name in needed}
    info = _engine().info()
    with tempfile.TemporaryDirectory(prefix="rotorsweep-paper-") as tmp:
        # One folder per size: a run of another size never meets these jobs' folders.
        runs = (pathlib.Path(runs) if runs else pathlib.Path(tmp) / "runs") / size
        runs.mkdir(parents=True, exist_ok=True)
        todo = {n: j for n, j in jobs.items() if not (runs / n / "meta.json").exists()}
        est = _estimate(todo, backend, pathlib.Path(tmp) / "pilot")
        log(f"rotorsweep.paper: {len(jobs)} jobs ({len(jobs) - len(todo)} already in {runs}), size {size}, "
            f"backend {backend} (best here: {info['default_backend']}, {info['instruction_set']}); "
            f"expected time about {_clock(sum(est.values()))}")
        data, timing = {}, {}
        for name, (fn, options) in jobs.items():
            t0 = time.perf_counter()
            data[name] = _run(fn, options, runs / name, backend)
            timing[name] = time.perf_counter() - t0
            if name in est:
                log(f"  {name:13s} {_clock(timing[name]):>8s}  (expected {_clock(est[name])}) "
                    f"on {data[name].attrs.get('backend_name', '?')}")
        for fig in sorted(wanted, key=list(FIGURES).index):
            names, draw = FIGURES[fig]
            for ext in formats:
                draw(*(data[n] for n in names), out / f"{fig}.{ext}")
        marks = _landmarks.landmarks(data)
        if not only:  # a part of the figures leaves the whole table as it was
            (out / "landmarks.json").write_text(json.dumps(marks, indent=1, default=float) + "\n")
            (out / "landmarks.md").write_text(_landmarks.table(marks))
        log(_landmarks.table(marks))
        log(f"rotorsweep.paper: figures in {out} ({', '.join(sorted(wanted, key=list(FIGURES).index))}); "
            f"{_clock(sum(timing.values()))} of runs")
        return marks


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rotorsweep.paper", description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--out", default="docs/figures", help="folder for the figures (default docs/figures)")
    parser.add_argument("--size", default="paper", choices=["paper", "quick", "tiny"],
                        help="paper: the paper's settings (13 min on 2 CPU cores); quick: a quarter of "
                             "each axis, shorter averages (1.5 min); tiny: seconds, a smoke test")
    parser.add_argument("--backend", default="auto", help="auto | scalar | simd | cuda (auto: the best per job)")
    parser.add_argument("--runs", help="keep the runs' output folders here; a rerun reuses finished ones")
    parser.add_argument("--only", help="comma-separated figures: " + ", ".join(FIGURES))
    parser.add_argument("--format", default="png", help="comma-separated: png, pdf, svg")
    args = parser.parse_args(argv)
    formats = [f.strip() for f in args.format.split(",") if f.strip()]
    bad = [f for f in formats if f not in ("png", "pdf", "svg")]
    try:
        if bad:
            raise ValueError(f"--format {','.join(bad)}: png, pdf or svg")
        reproduce(args.out, size=args.size, backend=args.backend, runs=args.runs,
                  only=args.only.split(",") if args.only else None, formats=formats)
    except ValueError as e:
        print(f"rotorsweep.paper: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rotorsweep.paper: stopped" + (f"; rerun with --runs {args.runs} to continue" if args.runs else ""),
              file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
