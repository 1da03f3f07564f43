"""The jobs run from Python: the same bytes as the CLI's files, errors as ValueError with the
CLI's message, progress callbacks, stops, and maps resumable with out=."""

import json
import os
import pathlib
import subprocess
import time

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
pytest.importorskip("xarray")
engine = pytest.importorskip("rotorsweep._rotorsweep", reason="the extension module is not built")
import rotorsweep  # noqa: E402

BIN = os.environ.get("ROTORSWEEP_BIN", str(ROOT / "build" / "rotorsweep"))
SMALL = dict(transient=10, steps_per_rev=256)


def cli(tmp, *words):
    if not pathlib.Path(BIN).exists():
        pytest.skip(f"no rotorsweep binary at {BIN}")
    subprocess.run([BIN, *words, "--out", str(tmp)], check=True, capture_output=True)
    return tmp


def test_arrays_equal_the_cli_files_byte_for_byte(tmp_path):
    ds = rotorsweep.bifurcation("omega=0.3:0.9:9", sections=6, progress=False, **SMALL)
    ref = cli(tmp_path / "b", "bifurcation", "--sweep", "omega=0.3:0.9:9", "--sections", "6", "--transient", "10",
              "--steps-per-rev", "256")
    assert ds["poincare"].values.tobytes() == np.load(ref / "poincare.npy").tobytes()
    ly = rotorsweep.lyapunov(("omega", 0.3, 0.9, 5), method="tangent", periods=20, progress=False, **SMALL)
    ref = cli(tmp_path / "l", "lyapunov", "--sweep", "omega=0.3:0.9:5", "--method", "tangent", "--periods", "20",
              "--transient", "10", "--steps-per-rev", "256")
    assert ly["mle"].values.tobytes() == np.load(ref / "mle.npy").tobytes()
    m = rotorsweep.map("omega=0.3:0.9:6", ("y0", 0.0100000048, 0.0100002, 4), sections=20,
                       set={"mu": 0.2}, progress=False, **SMALL)
    ref = cli(tmp_path / "m", "map", "--x", "omega=0.3:0.9:6", "--y", "y0=0.0100000048:0.0100002:4", "--sections",
              "20", "--set", "mu=0.2", "--transient", "10", "--steps-per-rev", "256")
    assert m["mle"].values.tobytes() == np.load(ref / "mle.npy").tobytes()


def test_adaptive_off_and_on_reach_the_map(tmp_path):
    kw = dict(sections=40, progress=False, **SMALL)
    on = rotorsweep.map("omega=0.3:0.5:4", "y0=0.0100001:0.0100002:2", **kw)
    off = rotorsweep.map("omega=0.3:0.5:4", "y0=0.0100001:0.0100002:2", adaptive="off", **kw)
    ref = cli(tmp_path / "m", "map", "--x", "omega=0.3:0.5:4", "--y", "y0=0.0100001:0.0100002:2", "--sections",
              "40", "--adaptive", "off", "--transient", "10", "--steps-per-rev", "256")
    assert off["mle"].values.tobytes() == np.load(ref / "mle.npy").tobytes()
    assert "adaptive" in json.loads(on.attrs["meta_json"]) and "adaptive" not in json.loads(off.attrs["meta_json"])
    assert (on["period"].values == off["period"].values).all()


def test_bad_input_raises_value_error_with_the_cli_message():
    with pytest.raises(ValueError, match="steps"):
        rotorsweep.bifurcation("omega=0.3:0.9:5", steps_per_rev=2, progress=False)
    with pytest.raises(ValueError, match="precision double"):
        rotorsweep.lyapunov("omega=0.3:0.9:5", precision="float", progress=False)
    with pytest.raises(ValueError, match="sweep must be"):
        rotorsweep.bifurcation(("omega", 0.3), progress=False)


def test_progress_is_reported_and_an_exception_in_it_stops_the_run():
    seen = []
    rotorsweep.bifurcation("omega=0.3:0.9:5", sections=4, progress=lambda d, t: seen.append((d, t)), **SMALL)
    assert seen and seen[-1][0] == seen[-1][1]

    class Enough(Exception):
        pass

    def stop(done, total):
        raise Enough

    with pytest.raises(Enough):
        rotorsweep.bifurcation("omega=0.3:0.9:400", steps_per_rev=4096, sections=100, progress=stop)


def test_a_map_with_out_is_kept_and_resumable(tmp_path):
    out = tmp_path / "map"
    a = rotorsweep.map("omega=0.3:0.9:6", "y0=0.0100000048:0.0100002:4", sections=20, out=out, progress=False,
                       **SMALL)
    assert (out / "meta.json").exists()
    b = rotorsweep.map("omega=0.3:0.9:6", "y0=0.0100000048:0.0100002:4", sections=20, out=out, resume=True,
                       progress=False, **SMALL)
    assert a["mle"].values.tobytes() == b["mle"].values.tobytes()


def test_parameter_keywords_are_axes_or_sets_and_give_the_same_bytes():
    a = rotorsweep.map("omega=0.3:0.9:6", ("y0", 0.0100000048, 0.0100002, 4), sections=20, set={"mu": 0.2},
                       progress=False, **SMALL)
    b = rotorsweep.map(omega=(0.3, 0.9, 6), y0="0.0100000048:0.0100002:4", mu=0.2, sections=20, progress=False,
                       **SMALL)
    assert a["mle"].values.tobytes() == b["mle"].values.tobytes()
    assert list(b["mle"].dims) == ["y0", "omega"]
    with pytest.raises(ValueError, match="no free axis"):
        rotorsweep.bifurcation("omega=0.3:0.9:5", mu=(0.1, 0.2, 3), progress=False)
    with pytest.raises(ValueError, match="given twice"):
        rotorsweep.bifurcation(omega=(0.3, 0.9, 5), mu=0.2, set={"mu": 0.1}, progress=False)
    with pytest.raises(ValueError, match="y is missing"):
        rotorsweep.map(omega=(0.3, 0.9, 5), progress=False)


def test_info_and_params_are_the_cli_s():
    info = rotorsweep.info()
    assert info["version"] == rotorsweep.version() and info["default_backend"] in info["backends"]
    assert "scalar" in info["backends"] and info["threads"] >= 1
    params = rotorsweep.params()
    assert params["k1"]["value"] == 15000 and params["k1"]["unit"] == "N/m" and params["xi"]["derived"]
    assert rotorsweep.params("paper-exp")["exp_b"]["value"] == 10.36
    with pytest.raises(ValueError, match="preset"):
        rotorsweep.params("nope")


def test_verbose_prints_the_cli_s_lines(capfd):
    rotorsweep.bifurcation("omega=0.3:0.9:3", sections=3, progress=False, verbose=True, **SMALL)
    err = capfd.readouterr().err
    assert "rotorsweep: bifurcation omega: 3 samples" in err
    rotorsweep.bifurcation("omega=0.3:0.9:3", sections=3, progress=False, **SMALL)
    assert capfd.readouterr().err == ""


def test_the_gil_is_released_while_a_job_integrates():
    import threading

    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    seen = []
    counter.start()
    try:
        rotorsweep.bifurcation("omega=0.3:0.9:64", sections=200, steps_per_rev=2048, threads=1,
                               progress=lambda d, t: seen.append(len(ticks)))
    finally:
        done.set()
        counter.join()
    # The other thread went on between the job's progress reports.
    assert len(seen) >= 2 and seen[-1] - seen[0] > 20
