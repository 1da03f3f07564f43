"""The figures of rotorsweep.paper, each drawn from its runs with the plot functions of
_figures (symbols, units, colour maps) and the paper's own landmarks marked."""

from __future__ import annotations

import numpy as np

from ._figures import SIZES, _axis_values, _pyplot, plot
from ._landmarks import CHAOS, _first_chaotic
from .api import params


def _save(fig, path) -> None:
    fig.savefig(path, dpi=200)
    _pyplot().close(fig)


def _figure(rows: int = 1, cols: int = 1, size: str = "double", height: float | None = None, **kw):
    w, h = SIZES[size]
    return _pyplot().subplots(rows, cols, figsize=(w, height or h), constrained_layout=True, squeeze=False, **kw)


def _paper_line(ax, x: float, text: str, vertical: bool = True) -> None:
    (ax.axvline if vertical else ax.axhline)(x, color="C3", lw=0.8, ls="--", zorder=3)
    ax.annotate(text, (x, 1.0) if vertical else (1.0, x), xycoords=("data", "axes fraction")
                if vertical else ("axes fraction", "data"), xytext=(2, -2), textcoords="offset points",
                color="C3", fontsize="x-small", va="top", ha="left" if vertical else "right")


def fig2c(ds, path) -> None:
    fig, ax = _figure(height=3.0)
    ax = ax[0, 0]
    plot(ds, "poincare", ax=ax, coord="y")
    for x, t in ((0.33, "0.33"), (0.666, "0.666"), (0.74, "0.74")):
        _paper_line(ax, x, t)
    ax.set_title("Fig. 2(c): Poincaré sections along Ω (continuation up)", fontsize="small")
    _save(fig, path)


def fig2d(ds, path) -> None:
    fig, ax = _figure(height=2.8)
    ax = ax[0, 0]
    plot(ds, "mle", ax=ax)
    ax.axhline(-float(ds.attrs["param_c"]) / (2 * float(ds.attrs["param_m"])), color="0.6", lw=0.6, ls=":")
    _paper_line(ax, 0.74, "0.74")
    ax.set_title("Fig. 2(d): largest Lyapunov exponent (twin method)", fontsize="small")
    _save(fig, path)


def fig5(a, b, c, d, path) -> None:
    fig, axes = _figure(2, 2, size="double", height=5.0, sharex=True)
    for ax, ds, title in zip(axes.ravel(), (a, b, c, d),
                             ("(a) k₁ = 1.5·10³ N/m", "(b) k₁ = 1.5·10⁴ N/m", "(c) k₁ = 1.5·10⁶ N/m",
                              "(d) exponential law")):
        plot(ds, "poincare", ax=ax, coord="y")
        ax.set_title(title, fontsize="small")
    for ax in axes[0]:
        ax.set_xlabel("")
    fig.suptitle("Fig. 5: bifurcation diagrams for different ring stiffnesses", fontsize="small")
    _save(fig, path)


def fig6(a, b, c, path) -> None:
    fig, ax = _figure(height=2.8)
    ax = ax[0, 0]
    for ds, label in zip((a, b, c), ("k₁ = 1.5·10³", "k₁ = 1.5·10⁴", "k₁ = 1.5·10⁶")):
        force = np.where(ds["max_force"].values > 0, ds["max_force"].values, np.nan)
        ax.semilogy(ds["omega"].values, force, lw=0.8, label=label + " N/m")
    ax.set_xlabel("Ω")
    ax.set_ylabel("maximum contact force [N]")
    ax.legend(frameon=False, fontsize="small")
    ax.set_title("Fig. 6: maximum contact force against Ω", fontsize="small")
    _save(fig, path)


def _with_lambda(bif, lam, name: str, title: str, paper: float, paper_text: str, path) -> None:
    fig, axes = _figure(2, 1, height=4.4, sharex=True)
    top, bottom = axes[:, 0]
    plot(bif, "poincare", ax=top, coord="y")
    top.set_xlabel("")
    x = lam[name].values
    mle = lam["mle"].values.reshape(len(x), -1)
    for s in range(mle.shape[1]):
        bottom.plot(x, mle[:, s], lw=0.7 if s else 1.0, color="C0" if s == 0 else "0.6",
                    label="from rest" if s == 0 else ("3 drawn starts" if s == 1 else None), zorder=3 - (s > 0))
    bottom.axhline(0, color="0.5", lw=0.6)
    bottom.set_ylabel("λₘₐₓ [1/s]")
    bottom.set_xlabel(_axis_values(lam, name)[1])
    bottom.legend(frameon=False, fontsize="x-small")
    for ax in (top, bottom):
        _paper_line(ax, paper, paper_text)
    top.set_title(title, fontsize="small")
    _save(fig, path)


def fig7a(bif, lam, path) -> None:
    _with_lambda(bif, lam, "k1_over_k", "Fig. 7(a): Ω = 0.74 against the stiffness ratio (4 starts)", 39,
                 "paper: 39", path)


def fig7b(bif, lam, path) -> None:
    # The swept folder's own parameters hold the axis's first value: the preset's is the reference.
    xi = params()["xi"]["value"]
    _with_lambda(bif, lam, "xi", "Fig. 7(b): Ω = 0.74 against the damping ratio (4 starts)", xi,
                 f"inferred ξ = {xi:.2g}", path)


def map_omega_y0(ds, path) -> None:
    fig, axes = _figure(1, 2, height=3.0)
    plot(ds, "mle", ax=axes[0, 0])
    plot(ds, "period", ax=axes[0, 1])
    delta = float(ds.attrs["param_delta"])
    for ax in axes[0]:
        for y, t in ((0.0100000048, "0.0100000048"), (0.010000019, "y0,min")):
            _paper_line(ax, y - delta, t, vertical=False)
    fig.suptitle("λₘₐₓ and period over Ω × y₀ (twin, 100 + 1000 revolutions, split contact steps)",
                 fontsize="small")
    _save(fig, path)


def map_xi_k1(ds, path) -> None:
    fig, ax = _figure(height=3.0)
    ax = ax[0, 0]
    plot(ds, "mle", ax=ax)
    k = ds["k1_over_k"].values
    xi = ds["xi"].values
    onset = np.array([_first_chaotic(k, row) or np.nan for row in ds["mle"].values])
    ax.plot(onset, xi, color="k", lw=1.0, label=f"onset from rest (λ > {CHAOS})")
    _paper_line(ax, 39, "paper: 39")
    ax.legend(frameon=False, fontsize="x-small", loc="upper left")
    ax.set_title("λₘₐₓ over k₁/k × ξ at Ω = 0.74, from rest", fontsize="small")
    _save(fig, path)


# Every figure: the runs it draws (paper.py's job names) and its drawing.
FIGURES = {
    "fig2c": (["fig2c"], fig2c),
    "fig2d": (["fig2d"], fig2d),
    "fig5": (["fig5a", "fig5b", "fig5c", "fig5d"], fig5),
    "fig6": (["fig5a", "fig5b", "fig5c"], fig6),
    "fig7a": (["fig7a", "k1_lambda"], fig7a),
    "fig7b": (["fig7b", "xi_lambda"], fig7b),
    "map_omega_y0": (["map_omega_y0"], map_omega_y0),
    "map_xi_k1": (["map_xi_k1"], map_xi_k1),
}
