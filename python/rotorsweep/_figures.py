"""Publication figures of rotorsweep outputs (matplotlib): proper symbols and units,
perceptual colour maps (diverging about 0 for λ_max, qualitative for periods and attractor
counts), colour bars, sized for a journal column or a slide, PNG, PDF or SVG by the file's
extension. `python -m rotorsweep.plot DIR -o FILE` draws one from the command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np
import xarray as xr

from .dataset import OBSERVABLES, PARAMETERS, load

SIZES = {"column": (3.4, 2.6), "double": (7.0, 3.6), "slide": (10.0, 5.6)}


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not sys.stdout.isatty():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _axis_values(ds: xr.Dataset, name: str) -> tuple[np.ndarray, str]:
    """A parameter's values and label; y0 is shown as y0 - delta, its distance past contact."""
    values = np.asarray(ds[name].values, dtype=float)
    symbol, unit = PARAMETERS.get(name, (name, ""))
    if name == "y0" and "param_delta" in ds.attrs:
        return values - float(ds.attrs["param_delta"]), "y₀ − δ [m]"
    return values, f"{symbol} [{unit}]" if unit else symbol


def _label(ds: xr.Dataset, var: str) -> str:
    long_name = ds[var].attrs.get("long_name", var)
    unit = ds[var].attrs.get("units", "")
    return f"{long_name} [{unit}]" if unit else long_name


def _one_start(da: xr.DataArray, start: int) -> xr.DataArray:
    return da.isel(start=start) if "start" in da.dims else da


def _coordinate(ds: xr.Dataset, coord: str) -> tuple[np.ndarray, str]:
    p = ds["poincare"]
    if coord == "r":
        return np.hypot(p.sel(state="x"), p.sel(state="y")).values, "r = √(x² + y²) [m]"
    names = {"x": "x [m]", "y": "y [m]", "vx": "ẋ [m/s]", "vy": "ẏ [m/s]"}
    if coord not in names:
        raise ValueError(f"coord must be one of x, y, vx, vy, r, not '{coord}'")
    return p.sel(state=coord).values, names[coord]


def _bifurcation(ds: xr.Dataset, ax, coord: str) -> None:
    name = ds["poincare"].dims[0]
    xs, xlabel = _axis_values(ds, name)
    values, ylabel = _coordinate(ds, coord)
    flat = values.reshape(values.shape[0], -1)
    size = 1.2 if flat.size < 20000 else 0.6 if flat.size < 500000 else 0.25
    ax.plot(np.repeat(xs, flat.shape[1]), flat.ravel(), ".", ms=size, mew=0, color="0.1", alpha=0.7,
            rasterized=True)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def _along_axis(ds: xr.Dataset, var: str, ax, start: int) -> None:
    name = ds[var].dims[0]  # a sweep's arrays start with the swept parameter
    xs, xlabel = _axis_values(ds, name)
    if var == "mle" and "spectrum" in ds:
        spectrum = _one_start(ds["spectrum"], start)
        for k in range(spectrum.sizes["exponent"]):
            ax.plot(xs, spectrum.isel(exponent=k), lw=1, label="λ" + "₁₂₃₄"[k])
        ax.legend(frameon=False, fontsize="small")
        ylabel = "Lyapunov exponents [1/s]"
    else:
        ax.plot(xs, _one_start(ds[var], start), lw=1, color="C0")
        ylabel = _label(ds, var)
    if var in ("mle", "spectrum"):
        ax.axhline(0.0, color="0.5", lw=0.6, zorder=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def _colours(var: str, data: np.ndarray):
    import matplotlib.colors as mcolors

    finite = data[np.isfinite(data)]
    if var in ("period", "attractors"):
        top = int(finite.max()) if finite.size else 1
        bounds = np.arange(-0.5, top + 1.5)
        plt = _pyplot()
        palette = [c for name in ("tab10", "tab20b", "tab20c") for c in plt.get_cmap(name).colors]
        colours = [(0.85, 0.85, 0.85)] + [palette[i % len(palette)] for i in range(top)]
        cmap = mcolors.ListedColormap(colours)
        ticks = np.arange(0, top + 1) if top <= 12 else np.unique(np.linspace(0, top, 7).round().astype(int))
        return cmap, mcolors.BoundaryNorm(bounds, cmap.N, clip=True), ticks
    if var in ("mle", "spectrum") and finite.size:
        # A few runaway pixels (grazing twins) would wash the rest out: the colours span the
        # 0.2-99.8 percentiles, and the colour bar's ends show what lies beyond.
        lo, hi = (float(v) for v in np.percentile(finite, [0.2, 99.8]))
        if lo < 0 < hi:
            return "RdBu_r", mcolors.TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi), None
        bound = max(abs(lo), abs(hi)) or 1.0
        return "RdBu_r", mcolors.Normalize(-bound, bound), None
    return "viridis", None, None


def _extend(norm, data: np.ndarray) -> str:
    """Which ends of the colour bar stand for values beyond its range."""
    if norm is None or not hasattr(norm, "vmin"):
        return "neither"
    finite = data[np.isfinite(data)]
    low = finite.size and finite.min() < norm.vmin
    high = finite.size and finite.max() > norm.vmax
    return {(False, False): "neither", (True, False): "min", (False, True): "max"}.get((bool(low), bool(high)), "both")


def _map(ds: xr.Dataset, var: str, ax, start: int) -> None:
    da = _one_start(ds[var], start)
    if "exponent" in da.dims:
        da = da.isel(exponent=0)
    yname, xname = da.dims[:2]
    xs, xlabel = _axis_values(ds, xname)
    ys, ylabel = _axis_values(ds, yname)
    data = np.asarray(da.values, dtype=float)
    if var == "period":
        data = np.where(data > 0, data, 0)
    cmap, norm, ticks = _colours(var, data)
    mesh = ax.pcolormesh(xs, ys, data, cmap=cmap, norm=norm, shading="nearest", rasterized=True)
    bar = ax.figure.colorbar(mesh, ax=ax, ticks=ticks, extend="neither" if var in ("period", "attractors")
                             else _extend(norm, data))
    bar.set_label(_label(ds, var) + (" (0: not periodic)" if var == "period" else ""))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def default_variable(ds: xr.Dataset) -> str:
    if ds.attrs.get("rotorsweep_command") == "bifurcation" and "poincare" in ds:
        return "poincare"
    for v in ("mle", "period", "amplitude", "max_force", "contact_fraction", "attractors"):
        if v in ds:
            return v
    raise ValueError("the dataset holds nothing to plot")


def plot(data, var: str | None = None, *, ax=None, size: str = "column", coord: str = "y", start: int = 0,
         out=None, dpi: int = 300):
    """A figure of `var` (default: the sections of a bifurcation, else λ_max, else the first
    observable) from a Dataset or an output folder; written to `out` (PNG, PDF or SVG by its
    extension) when given. Returns the matplotlib Figure."""
    ds = data if isinstance(data, xr.Dataset) else load(data)
    var = var or default_variable(ds)
    if var not in ds:
        have = ", ".join(v for v in ds.data_vars if v not in ("initial_state",))
        raise ValueError(f"'{var}' is not in this output (it has: {have})")
    if size not in SIZES:
        raise ValueError(f"size must be one of {', '.join(SIZES)}, not '{size}'")
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=SIZES[size], constrained_layout=True)
    else:
        fig = ax.figure
    if var == "poincare":
        _bifurcation(ds, ax, coord)
    elif ds.attrs.get("rotorsweep_command") == "map":
        _map(ds, var, ax, start)
    else:
        _along_axis(ds, var, ax, start)
    if out is not None:
        fig.savefig(out, dpi=dpi)
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rotorsweep.plot", description="A figure of a rotorsweep output folder.")
    parser.add_argument("folder", help="a rotorsweep output folder (bifurcation, lyapunov or map)")
    parser.add_argument("-o", "--out", required=True, help="the figure: .png, .pdf or .svg")
    parser.add_argument("--var", help="what to draw: poincare, " + ", ".join(OBSERVABLES) + ", attractors, spectrum")
    parser.add_argument("--size", default="column", choices=sorted(SIZES))
    parser.add_argument("--coord", default="y", choices=["x", "y", "vx", "vy", "r"],
                        help="the sections' coordinate up a bifurcation diagram")
    parser.add_argument("--start", type=int, default=0, help="which start to draw where there are several")
    args = parser.parse_args(argv)
    try:
        plot(args.folder, args.var, size=args.size, coord=args.coord, start=args.start, out=args.out)
    except ValueError as e:
        print(f"rotorsweep.plot: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
