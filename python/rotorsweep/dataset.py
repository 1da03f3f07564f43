"""rotorsweep output folders as xarray Datasets: named dimensions, coordinates with units,
and the run's metadata as attributes."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import xarray as xr

STATE = ["x", "y", "vx", "vy"]
STATE_UNITS = {"x": "m", "y": "m", "vx": "m/s", "vy": "m/s"}

# The model's parameters: (symbol, unit), as `rotorsweep params` lists them.
PARAMETERS = {
    "omega": ("Ω", ""),
    "y0": ("y₀", "m"),
    "c": ("c", "N s/m"),
    "xi": ("ξ", ""),
    "k": ("k", "N/m"),
    "k1": ("k₁", "N/m"),
    "k1_over_k": ("k₁/k", ""),
    "mu": ("μ", ""),
    "m": ("m", "kg"),
    "L": ("L", "m"),
    "R": ("R", "m"),
    "delta": ("δ", "m"),
    "exp_a": ("a", "N"),
    "exp_b": ("b", "1/m"),
    "exp_c": ("c′", "N"),
    "exp_d": ("d", "1/m"),
    "blades": ("blades", ""),
}

# Per-lane observables: (file stem, long name, unit).
OBSERVABLES = {
    "mle": ("λₘₐₓ", "1/s"),
    "period": ("period", "revolutions"),
    "amplitude": ("amplitude", "m"),
    "max_force": ("maximum contact force", "N"),
    "contact_fraction": ("contact fraction", ""),
    "flag": ("flag", ""),
}


def _read_json(path: pathlib.Path) -> dict:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{path.parent}: not a rotorsweep output folder (no {path.name})") from None


def _coordinate(name: str, values: np.ndarray) -> xr.DataArray:
    symbol, unit = PARAMETERS.get(name, (name, ""))
    return xr.DataArray(values, dims=[name], attrs={"long_name": symbol, "units": unit})


def _attributes(meta: dict, job: dict) -> dict:
    """Scalars and strings only, so that to_netcdf and to_zarr take them as they are."""
    attrs = {
        "rotorsweep_command": meta.get("command", job.get("command", "")),
        "command_line": meta.get("command_line", ""),
        "rotorsweep_version": meta.get("rotorsweep_version", ""),
        "created_utc": meta.get("created_utc", ""),
        "preset": meta.get("preset", ""),
    }
    params = meta.get("parameters", {})
    for key, value in params.items():
        if isinstance(value, dict):
            for k, v in value.items():
                attrs[f"param_{k}"] = v
        else:
            attrs[f"param_{key}"] = value
    integ = meta.get("integrator", {})
    for key in ("steps_per_rev", "contact_steps", "transient_revolutions", "recorded_revolutions", "mode"):
        if key in integ:
            attrs[key] = integ[key]
    backend = meta.get("backend", {})
    for key in ("name", "instruction_set", "precision"):
        if key in backend:
            attrs[f"backend_{key}"] = backend[key]
    if "lyapunov" in meta:
        attrs["lyapunov_method"] = meta["lyapunov"].get("method", "")
    attrs["meta_json"] = json.dumps(meta)
    return attrs


def _observables(ds: xr.Dataset, folder: pathlib.Path, lane_dims: list[str]) -> None:
    for stem, (long_name, unit) in OBSERVABLES.items():
        path = folder / f"{stem}.npy"
        if path.exists():
            ds[stem] = xr.DataArray(np.load(path), dims=lane_dims, attrs={"long_name": long_name, "units": unit})
    if (folder / "spectrum.npy").exists():
        ds["spectrum"] = xr.DataArray(
            np.load(folder / "spectrum.npy"),
            dims=lane_dims + ["exponent"],
            attrs={"long_name": "Lyapunov spectrum, descending", "units": "1/s"},
        )


def _state_names(meta: dict) -> tuple[list[str], str]:
    """The state's components and units of the run's model (meta.json's "model"; the rotor's
    x, y, vx, vy where a folder predates it)."""
    model = meta.get("model")
    if not model:
        return STATE, "m, m, m/s, m/s"
    return [c["name"] for c in model["state"]], ", ".join(c["unit"] for c in model["state"])


def _state_coord(ds: xr.Dataset, meta: dict) -> xr.Dataset:
    names, units = _state_names(meta)
    return ds.assign_coords(state=xr.DataArray(names, dims=["state"], attrs={"units": units}))


def _sweep(folder: pathlib.Path, meta: dict, job: dict) -> xr.Dataset:
    axis = meta["grid"]["axes"][0]
    name = axis["name"]
    starts = int(meta.get("starts", {}).get("count", 1))
    lane_dims = [name] + (["start"] if starts > 1 else [])
    ds = xr.Dataset(coords={name: _coordinate(name, np.load(folder / "axis.npy"))}, attrs=_attributes(meta, job))
    if starts > 1:
        ds = ds.assign_coords(start=np.arange(starts))
    if (folder / "poincare.npy").exists():
        integ = meta.get("integrator", {})
        sections = np.load(folder / "poincare.npy")
        first = int(integ.get("transient_revolutions", 0)) + 1
        ds["poincare"] = xr.DataArray(
            sections,
            dims=lane_dims + ["section", "state"],
            attrs={"long_name": "Poincaré sections", "units": _state_names(meta)[1]},
        )
        ds = ds.assign_coords(
            section=xr.DataArray(np.arange(first, first + sections.shape[-2]), dims=["section"],
                                 attrs={"long_name": "revolution"}))
    ds = _state_coord(ds, meta)
    _observables(ds, folder, lane_dims)
    if "spectrum" in ds:
        ds = ds.assign_coords(exponent=np.arange(1, ds["spectrum"].shape[-1] + 1))
    if (folder / "starts.npy").exists():
        ds["initial_state"] = xr.DataArray(np.load(folder / "starts.npy"), dims=lane_dims + ["state"],
                                           attrs={"long_name": "initial state", "units": _state_names(meta)[1]})
    return ds


def _map(folder: pathlib.Path, meta: dict, job: dict) -> xr.Dataset:
    gx, gy = meta["grid"]["x"], meta["grid"]["y"]
    starts = int(meta.get("starts", {}).get("count", 1))
    pixel_dims = [gy["name"], gx["name"]]
    lane_dims = pixel_dims + (["start"] if starts > 1 else [])
    coords = {gx["name"]: _coordinate(gx["name"], np.load(folder / "x.npy")),
              gy["name"]: _coordinate(gy["name"], np.load(folder / "y.npy"))}
    ds = xr.Dataset(coords=coords, attrs=_attributes(meta, job))
    if starts > 1:
        ds = ds.assign_coords(start=np.arange(starts))
    ds = _state_coord(ds, meta)
    _observables(ds, folder, lane_dims)
    if "spectrum" in ds:
        ds = ds.assign_coords(exponent=np.arange(1, ds["spectrum"].shape[-1] + 1))
    if (folder / "attractors.npy").exists():
        basin = "basins" in meta
        ds["attractors"] = xr.DataArray(
            np.load(folder / "attractors.npy"), dims=pixel_dims,
            attrs={"long_name": "attractor id, matched across the map (0: flagged)" if basin
                   else "distinct attractors among the starts", "units": ""})
    if (folder / "starts.npy").exists():
        ds["initial_state"] = xr.DataArray(np.load(folder / "starts.npy"), dims=lane_dims + ["state"],
                                           attrs={"long_name": "initial state", "units": _state_names(meta)[1]})
    return ds


def load(folder) -> xr.Dataset:
    """The outputs of a finished `bifurcation`, `lyapunov` or `map` run in `folder`."""
    folder = pathlib.Path(folder)
    job = _read_json(folder / "job.json")
    if not job.get("complete", False):
        raise ValueError(f"{folder}: the run is not finished (job.json: complete is false); "
                         "continue it with --resume")
    meta = _read_json(folder / "meta.json")
    command = job.get("command")
    if command in ("bifurcation", "lyapunov"):
        return _sweep(folder, meta, job)
    if command == "map":
        return _map(folder, meta, job)
    raise ValueError(f"{folder}: a '{command}' folder; load reads bifurcation, lyapunov and map outputs")
