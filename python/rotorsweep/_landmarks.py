"""The paper's statements beside what the runs of rotorsweep.paper find: each landmark is
measured from the outputs by a rule written here (docs/paper.md explains each), so that the
comparison is recomputed, never copied."""

from __future__ import annotations

import numpy as np

CHAOS = 0.01  # λ_max above this [1/s] counts as chaotic (the free decay is −c/(2m) = −1 /s)


def _first_band(x: np.ndarray, mask: np.ndarray, min_width: float, after: float = -np.inf):
    """(start, end) of the first run of True in mask, beyond `after`, spanning at least min_width."""
    start = None
    for i, (xi, m) in enumerate(zip(x, mask)):
        if m and xi > after and start is None:
            start = i
        if start is not None and (not m or i == len(x) - 1):
            end = i if m else i - 1
            if x[end] - x[start] >= min_width:
                return float(x[start]), float(x[end])
            start = None
    return None


def _first_chaotic(x: np.ndarray, mle: np.ndarray):
    """The first x whose λ_max (any start, where there are several) is chaotic."""
    chaotic = np.nanmax(mle.reshape(len(x), -1), axis=1) > CHAOS
    return float(x[np.argmax(chaotic)]) if chaotic.any() else None


def _mark(statement, paper, found, agrees, how):
    return {"statement": statement, "paper": paper, "rotorsweep": found, "agrees": agrees, "how": how}


def _near(found, paper, tol):
    return None if found is None else bool(abs(found - paper) <= tol)


def _vibrations(ds) -> list:
    omega = ds["omega"].values
    delta = float(ds.attrs.get("param_delta", 0.01))
    big = ds["amplitude"].values > delta / 100
    first = _first_band(omega, big, 0.1)
    second = _first_band(omega, big, 0.1, after=first[1]) if first else None
    periods = None
    if second:
        near = (omega >= second[0]) & (omega <= second[0] + 0.02)
        periods = sorted({int(p) for p in ds["period"].values[near]})
    how = "Fig. 2(c): first band of Ω wider than 0.1 where the sections' amplitude exceeds δ/100"
    return [
        _mark("higher vibrations start at Ω = 0.33", 0.33, first and first[0], _near(first and first[0], 0.33, 0.02),
              how),
        _mark("a change at Ω = 0.666, period doubling into chaos", 0.666, second and second[0],
              _near(second and second[0], 0.666, 0.015),
              how + f"; the next band's start (periods within 0.02 of it: {periods}, 0 = not periodic)"),
    ]


def _chaos_at_074(ds) -> dict:
    omega = ds["omega"].values
    i = int(np.argmin(abs(omega - 0.74)))
    lam = float(ds["mle"].values[i])
    return _mark("chaotic motion at Ω = 0.74", "λ_max > 0", round(lam, 3), lam > CHAOS,
                 f"Fig. 2(d): λ_max at Ω = {omega[i]:.4f}")


def _k1_onset(ds) -> list:
    k = ds["k1_over_k"].values
    mle = ds["mle"].values
    rest = _first_chaotic(k, mle[:, 0] if mle.ndim > 1 else mle)
    anyone = _first_chaotic(k, mle)
    xi = ds.attrs.get("param_xi")
    return [
        _mark("chaos appears for k1/k = 39 at Ω = 0.74 (from rest)", 39, rest, _near(rest, 39, 1.0),
              f"λ_max along k1/k from rest, ξ = {xi:.3g} (the inferred default damping)"),
        _mark("chaos appears for k1/k = 39 at Ω = 0.74 (any of 4 starts)", 39, anyone, _near(anyone, 39, 1.0),
              "λ_max along k1/k, the first k1/k where any of 4 starts (rest and 3 drawn) is chaotic"),
    ]


def _xi_for_39(ds) -> dict:
    k = ds["k1_over_k"].values
    xis = ds["xi"].values
    mle = ds["mle"].values  # [xi, k1_over_k]
    onset = np.array([_first_chaotic(k, row) or np.nan for row in mle])
    ok = np.isfinite(onset)
    found = None
    if ok.sum() >= 2 and onset[ok].min() <= 39 <= onset[ok].max():
        # The onset moves up with the damping: the crossing of 39 between two rows.
        rows = np.nonzero(ok)[0]
        for a, b in zip(rows[:-1], rows[1:]):
            if (onset[a] - 39) * (onset[b] - 39) <= 0 and onset[a] != onset[b]:
                found = float(xis[a] + (39 - onset[a]) * (xis[b] - xis[a]) / (onset[b] - onset[a]))
                break
    c = None if found is None else 2 * found * np.sqrt(float(ds.attrs["param_k"]) * float(ds.attrs["param_m"]))
    return _mark("(no damping printed) the damping that puts the onset from rest at k1/k = 39", None,
                 found and round(found, 4), None,
                 "ξ × k1/k map of λ_max at Ω = 0.74 from rest: the ξ where the first chaotic k1/k is 39"
                 + ("" if c is None else f" (c = {c:.3g} N s/m)"))


def _damping(ds) -> dict:
    xi = ds["xi"].values
    mle = ds["mle"].values.reshape(len(xi), -1)
    chaotic = np.nanmax(mle, axis=1) > CHAOS
    last = float(xi[np.nonzero(chaotic)[0].max()]) if chaotic.any() else None
    stabilises = bool(chaotic.any() and not chaotic[xi > last].any()) if last is not None else None
    return _mark("increasing damping stabilises (Ω = 0.74)", "stabilising", last, stabilises,
                 "λ_max along ξ (4 starts): the largest ξ with a chaotic start; none above it")


def _lowest_for_good(y: np.ndarray, rows: np.ndarray):
    """The lowest y from which every row above has the property (isolated rows below ignored)."""
    if not rows[-1]:
        return None
    j = len(rows) - 1
    while j > 0 and rows[j - 1]:
        j -= 1
    return float(y[j])


def _eccentricity(ds) -> list:
    omega, y0 = ds["omega"].values, ds["y0"].values
    mle = ds["mle"].values  # [y0, omega]
    spacing = float(np.diff(y0).mean()) if len(y0) > 1 else 0.0
    chaotic = (mle > CHAOS).any(axis=1)
    lowest = float(y0[np.argmax(chaotic)]) if chaotic.any() else None
    range4 = _lowest_for_good(y0, (mle[:, omega > 0.666] > CHAOS).any(axis=1))
    range2 = _lowest_for_good(y0, (mle[:, (omega > 0.4) & (omega < 0.666)] > CHAOS).any(axis=1))
    rows = f"rows of the Ω × y0 map (row spacing {spacing:.2g} m)"
    return [
        _mark("below y0 = 0.0100000048 no significant dynamics", 0.0100000048, lowest,
              _near(lowest, 0.0100000048, spacing), f"the lowest of the {rows} with a chaotic pixel"),
        _mark("chaotic range 4 (Ω > 0.666) from y0,min = 0.010000019", 0.010000019, range4,
              _near(range4, 0.010000019, 2 * spacing),
              f"the lowest of the {rows} from which every row has a chaotic pixel at Ω > 0.666"),
        _mark("between 0.0100000048 and y0,min the first chaotic range (2) alone", "range 2 below range 4",
              range2, None if range2 is None or range4 is None else range2 < range4,
              f"the same for range 2 (0.4 < Ω < 0.666): it must start below range 4"),
    ]


def _stiffness(runs: dict) -> list:
    marks = []
    if "fig5a" in runs:
        p = runs["fig5a"]["period"].values
        frac = float(np.mean(p > 0))
        marks.append(_mark("k1 = 1.5e3: only periodic motion over the whole range", 1.0, round(frac, 3),
                           frac == 1.0, "Fig. 5(a): the fraction of Ω samples with a period ≤ 32"))
    peaks = {k: float(runs[k]["max_force"].max()) for k in ("fig5a", "fig5b", "fig5c") if k in runs}
    if len(peaks) == 3:
        ratio = peaks["fig5a"] / peaks["fig5c"]
        marks.append(_mark("peak contact forces differ by 1/100 from k1 = 1.5e3 to 1.5e6", 0.01, ratio,
                           bool(0.003 <= ratio <= 0.03),
                           "Fig. 6: peak max_force over Ω, N: " + ", ".join(f"{v:.3g}" for v in peaks.values())))
    return marks


def landmarks(runs: dict) -> list:
    """Every landmark whose runs are present in `runs` (job name -> Dataset)."""
    marks = []
    if "fig2c" in runs:
        marks += _vibrations(runs["fig2c"])
    if "fig2d" in runs:
        marks.append(_chaos_at_074(runs["fig2d"]))
    if "k1_lambda" in runs:
        marks += _k1_onset(runs["k1_lambda"])
    if "map_xi_k1" in runs:
        marks.append(_xi_for_39(runs["map_xi_k1"]))
    if "xi_lambda" in runs:
        marks.append(_damping(runs["xi_lambda"]))
    if "map_omega_y0" in runs:
        marks += _eccentricity(runs["map_omega_y0"])
    return marks + _stiffness(runs)


def _text(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        # Eccentricities differ from δ in the 8th digit: all of them shown.
        return f"{v:.10g}" if 0.0099 < v < 0.0101 else f"{v:.4g}"
    return str(v)


def table(marks: list) -> str:
    """The landmarks as a Markdown table."""
    lines = ["| the paper | paper | rotorsweep | agrees | measured as |", "|---|---|---|---|---|"]
    for m in marks:
        agrees = {True: "yes", False: "**no**", None: "—"}[m["agrees"]]
        lines.append(f"| {m['statement']} | {_text(m['paper'])} | {_text(m['rotorsweep'])} | {agrees} | {m['how']} |")
    return "\n".join(lines) + "\n"
