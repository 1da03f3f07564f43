"""The paper script at its tiny size, the examples, and Ctrl-C in the middle of a run."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import pytest

pytest.importorskip("xarray")
pytest.importorskip("matplotlib")
pytest.importorskip("rotorsweep._rotorsweep", reason="the extension module is not built")
import rotorsweep  # noqa: E402
from rotorsweep._paper_figures import FIGURES  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The children import the package this test imports.
ENV = dict(os.environ, PYTHONPATH=str(pathlib.Path(rotorsweep.__file__).parents[1]), MPLBACKEND="Agg")


def python(*args, **kw):
    return subprocess.run([sys.executable, *args], env=ENV, capture_output=True, text=True, **kw)


def test_the_paper_script_draws_every_figure_and_its_landmarks(tmp_path):
    run = python("-m", "rotorsweep.paper", "--size", "tiny", "-o", str(tmp_path / "figs"), "--format", "png,pdf",
                 "--runs", str(tmp_path / "runs"), timeout=600)
    assert run.returncode == 0, run.stderr
    first = run.stdout.splitlines()[0]
    assert "expected time about" in first
    for fig in FIGURES:
        for ext in ("png", "pdf"):
            assert (tmp_path / "figs" / f"{fig}.{ext}").stat().st_size > 1000, fig
    marks = json.loads((tmp_path / "figs" / "landmarks.json").read_text())
    assert len(marks) == 12 and all({"statement", "paper", "rotorsweep", "agrees", "how"} <= set(m) for m in marks)
    assert "| the paper |" in (tmp_path / "figs" / "landmarks.md").read_text()
    # A rerun with the same runs folder reuses every finished job.
    again = python("-m", "rotorsweep.paper", "--size", "tiny", "-o", str(tmp_path / "figs"), "--only", "fig2d",
                   "--runs", str(tmp_path / "runs"), timeout=600)
    assert again.returncode == 0, again.stderr
    assert "1 jobs (1 already in" in again.stdout
    assert len(json.loads((tmp_path / "figs" / "landmarks.json").read_text())) == 12


def test_the_paper_script_refuses_bad_input_with_one_line(tmp_path):
    for args in (["--only", "fig9"], ["--format", "jpg"]):
        run = python("-m", "rotorsweep.paper", "--size", "tiny", "-o", str(tmp_path / "x"), *args)
        assert run.returncode == 2
        assert run.stderr.count("\n") == 1 and "rotorsweep.paper: error:" in run.stderr
    assert not (tmp_path / "x" / "landmarks.json").exists()


@pytest.mark.parametrize("script, outputs", [
    ("bifurcation.py", ["bifurcation.png"]),
    ("lyapunov.py", ["lyapunov.pdf"]),
    ("map.py", ["map-mle.png", "map-period.svg", "omega-y0.nc", "omega-y0/meta.json"]),
    ("compare_runs.py", ["compare.png"]),
])
def test_each_example_runs_and_writes_its_files(tmp_path, script, outputs):
    pytest.importorskip("h5netcdf") if script == "map.py" else None
    run = python(str(ROOT / "examples" / script), str(tmp_path), timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip()
    for name in outputs:
        assert (tmp_path / name).exists(), name
    if script == "map.py":  # a rerun finds its finished map and redoes nothing
        again = python(str(ROOT / "examples" / script), str(tmp_path), timeout=600)
        assert again.returncode == 0 and again.stdout == run.stdout, again.stderr


def test_ctrl_c_stops_a_run_keeps_python_s_handler_and_the_map_resumes(tmp_path):
    child = textwrap.dedent(f"""
        import signal, sys, rotorsweep
        # Python's own handler, as in a notebook (a shell's background job starts with SIGINT ignored).
        signal.signal(signal.SIGINT, signal.default_int_handler)
        started = []
        def progress(done, total):
            if not started:
                started.append(1)
                print("started", flush=True)
        job = dict(x="omega=0.3:0.9:64", y="y0=0.0100000048:0.0100002:64", steps_per_rev=2048, sections=3000,
                   out={str(tmp_path / "map")!r}, threads=1)
        try:
            rotorsweep.map(progress=progress, **job)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", signal.getsignal(signal.SIGINT) is signal.default_int_handler, flush=True)
        ds = rotorsweep.bifurcation("omega=0.3:0.9:3", sections=3, transient=2, steps_per_rev=256, progress=False)
        print("after", ds.sizes["omega"])
    """)
    proc = subprocess.Popen([sys.executable, "-c", child], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert out.split() == ["interrupted", "True", "after", "3"], out + err
    job = json.loads((tmp_path / "map" / "job.json").read_text())
    assert not job["complete"]
