"""rotorsweep.load and rotorsweep.plot on small runs of the CLI binary (ROTORSWEEP_BIN)."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

xr = pytest.importorskip("xarray")
pytest.importorskip("matplotlib")

ROOT = pathlib.Path(__file__).resolve().parents[2]
import rotorsweep  # noqa: E402

# Where the package under test is, for the children that import it.
PACKAGE_PATH = str(pathlib.Path(rotorsweep.__file__).parents[1])

BIN = os.environ.get("ROTORSWEEP_BIN", str(ROOT / "build" / "rotorsweep"))
SMALL = ["--transient", "10", "--steps-per-rev", "256"]
JOBS = {
    "bifurcation": ["bifurcation", "--sweep", "omega=0.3:0.9:12", "--sections", "8"],
    "starts": ["bifurcation", "--sweep", "omega=0.3:0.9:6", "--starts", "3", "--sections", "8"],
    "lyapunov": ["lyapunov", "--sweep", "omega=0.3:0.9:6", "--method", "variational", "--periods", "20"],
    "map": ["map", "--x", "omega=0.3:0.9:6", "--y", "y0=0.0100000048:0.0100002:4", "--observables",
            "mle,period,amplitude", "--starts", "2", "--sections", "20"],
}


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    if not pathlib.Path(BIN).exists():
        pytest.skip(f"no rotorsweep binary at {BIN} (set ROTORSWEEP_BIN)")
    base = tmp_path_factory.mktemp("runs")
    out = {}
    for name, args in JOBS.items():
        out[name] = base / name
        subprocess.run([BIN, *args, *SMALL, "--out", str(out[name])], check=True, capture_output=True)
    return out


def test_every_kind_loads_with_named_dimensions_and_the_files_values(folders):
    b = rotorsweep.load(folders["bifurcation"])
    assert b["poincare"].dims == ("omega", "section", "state")
    assert list(b["state"].values) == ["x", "y", "vx", "vy"]
    np.testing.assert_array_equal(b["poincare"].values, np.load(folders["bifurcation"] / "poincare.npy"))
    np.testing.assert_array_equal(b["omega"].values, np.load(folders["bifurcation"] / "axis.npy"))
    assert b["section"].values[0] == 11, "sections are numbered by revolution after the transient"
    s = rotorsweep.load(folders["starts"])
    assert s["poincare"].dims == ("omega", "start", "section", "state")
    ly = rotorsweep.load(folders["lyapunov"])
    assert ly["spectrum"].dims == ("omega", "exponent")
    assert ly["mle"].attrs["units"] == "1/s"
    np.testing.assert_array_equal(ly["mle"].values, np.load(folders["lyapunov"] / "mle.npy"))
    m = rotorsweep.load(folders["map"])
    assert m["mle"].dims == ("y0", "omega", "start")
    assert m["attractors"].dims == ("y0", "omega")
    assert m["y0"].attrs["units"] == "m"
    np.testing.assert_array_equal(m["period"].values, np.load(folders["map"] / "period.npy"))
    assert m.attrs["rotorsweep_command"] == "map"
    assert json.loads(m.attrs["meta_json"])["grid"]["x"]["name"] == "omega"


def _has(engine: str) -> bool:
    try:
        for module in {"netcdf4": ["netCDF4"], "h5netcdf": ["h5netcdf", "h5py"]}[engine]:
            __import__(module)
        return True
    except ImportError:
        return False


def test_a_dataset_round_trips_through_netcdf(folders, tmp_path):
    # netCDF-4 (its strings are UTF-8: the attributes carry Ω, λ and δ)
    engine = next((e for e in ("netcdf4", "h5netcdf") if _has(e)), None)
    if engine is None:
        pytest.skip("no netCDF-4 engine (netCDF4 or h5netcdf) installed")
    for name in JOBS:
        ds = rotorsweep.load(folders[name])
        path = tmp_path / f"{name}.nc"
        ds.to_netcdf(path, engine=engine)
        back = xr.load_dataset(path, engine=engine)
        for var in ds.data_vars:
            np.testing.assert_array_equal(back[var].values, ds[var].values)


def test_every_kind_plots_to_png_pdf_and_svg(folders, tmp_path):
    for name in JOBS:
        for ext in ("png", "pdf", "svg"):
            out = tmp_path / f"{name}.{ext}"
            rotorsweep.plot(folders[name], out=out)
            assert out.stat().st_size > 1000, out
    for var in ("period", "attractors", "amplitude"):
        rotorsweep.plot(folders["map"], var, size="slide", out=tmp_path / f"map_{var}.png")
    rotorsweep.plot(folders["bifurcation"], coord="r", out=tmp_path / "r.png")


def test_bad_requests_are_clear_errors(folders, tmp_path):
    with pytest.raises(ValueError, match="not in this output"):
        rotorsweep.plot(folders["bifurcation"], "mle")
    with pytest.raises(ValueError, match="not a rotorsweep output folder"):
        rotorsweep.load(tmp_path)
    cli = subprocess.run([sys.executable, "-m", "rotorsweep.plot", str(folders["map"]), "--var", "nope", "-o",
                          str(tmp_path / "x.png")], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": PACKAGE_PATH})
    assert cli.returncode == 2
    assert cli.stderr.count("\n") == 1 and "error" in cli.stderr
    ok = subprocess.run([sys.executable, "-m", "rotorsweep.plot", str(folders["map"]), "-o",
                         str(tmp_path / "m.pdf")], capture_output=True, text=True,
                        env={**os.environ, "PYTHONPATH": PACKAGE_PATH})
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "m.pdf").exists()
