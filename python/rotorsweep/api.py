"""The jobs from Python, with the CLI's names: every keyword is the option of the same name
(`steps_per_rev=1024` is `--steps-per-rev 1024`), `set={"y0": 0.01000002}` the `--set`s.
A model parameter given as a keyword is a `--set` (`mu=0.2`), or an axis when its value is
(from, to, count) or "FROM:TO:COUNT" (`omega=(0.1, 1.0, 500)`; a map's first such keyword is
its x axis, the second its y). Results come back as xarray Datasets (rotorsweep.load); with
`out=` the folder stays, and a map there is resumable exactly as on the command line
(`resume=True`). `progress=True` draws a tqdm bar (where tqdm is installed), a callable gets
(lane-steps done, total); `verbose=True` prints the run's header and summary lines."""

from __future__ import annotations

import json
import pathlib
import sys
import tempfile

from .dataset import PARAMETERS, load

try:
    from . import _rotorsweep
except ImportError as e:  # the package imported from the source tree without its build
    _rotorsweep = None
    _import_error = e


def _engine():
    if _rotorsweep is None:
        raise ImportError(f"rotorsweep's engine is not built ({_import_error}); install with pip install .")
    return _rotorsweep


def _axis(value, what: str) -> str:
    """'omega=0.1:1:500', or ("omega", 0.1, 1.0, 500)."""
    if isinstance(value, str):
        return value
    try:
        name, start, stop, count = value
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be 'NAME=FROM:TO:COUNT' or (name, from, to, count), not {value!r}") from None
    return f"{name}={start!r}:{stop!r}:{int(count)}"


# Model parameters that are not numbers (`rotorsweep params` lists the numeric ones).
_DISCRETE = ("contact", "blades")


def _is_parameter(name: str, model: str = "rotor") -> bool:
    if model != "rotor":
        return name in _model_parameters(model)
    return name in _DISCRETE or name in PARAMETERS


def _model_parameters(model: str) -> dict:
    return _engine().params("paper", model)


def _is_axis_value(value) -> bool:
    return (isinstance(value, str) and value.count(":") == 2) or (
        isinstance(value, (tuple, list)) and len(value) == 3)


def _parameter_keywords(options: dict, axes_wanted: list[str]) -> dict:
    """Moves model-parameter keywords into axes (in the order given) and --sets."""
    options = dict(options)
    sets = dict(options.pop("set", None) or {})
    free = [a for a in axes_wanted if options.get(a) is None]
    model = options.get("model") or "rotor"
    for name in [k for k in options if k != "model" and _is_parameter(k, model)]:
        value = options.pop(name)
        if _is_axis_value(value):
            if not free:
                raise ValueError(f"{name}={value!r}: an axis, but this job has no free axis "
                                 f"({', '.join(axes_wanted)} already given)")
            options[free.pop(0)] = (name, *value) if isinstance(value, (tuple, list)) else f"{name}={value}"
        else:
            if name in sets:
                raise ValueError(f"{name} is given twice (as a keyword and in set=)")
            sets[name] = value
    if sets:
        options["set"] = sets
    return options


def _words(options: dict) -> list[str]:
    words = []
    for key, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if key == "set":
            for name, v in dict(value).items():
                words += ["--set", f"{name}={v!r}" if isinstance(v, float) else f"{name}={v}"]
        elif value is True:
            words.append(flag)
        elif isinstance(value, (list, tuple)):
            words += [flag, ",".join(str(v) for v in value)]
        else:
            words += [flag, repr(value) if isinstance(value, float) else str(value)]
    return words


def _progress(progress):
    """The callable given, or a tqdm bar when tqdm is installed and progress=True."""
    if progress is not True:
        return (progress if callable(progress) else None), None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=1.0, unit="", bar_format="{l_bar}{bar}| {elapsed}<{remaining}")

    def update(done, total):
        bar.total = total or 1.0
        bar.n = done
        bar.refresh()

    return update, bar


def _note(line: str) -> None:
    print(f"rotorsweep: {line}", file=sys.stderr)


def _job(command: str, out, progress, options: dict):
    callback, bar = _progress(progress)
    note = _note if options.pop("verbose", False) else None
    try:
        if out is not None:
            words = [command, *_words(options), "--out", str(out)]
            _engine().run(words, callback, True, note)
            return load(out)
        with tempfile.TemporaryDirectory(prefix="rotorsweep-") as tmp:
            _engine().run([command, *_words(options), "--out", str(pathlib.Path(tmp) / "run")], callback, True, note)
            return load(pathlib.Path(tmp) / "run").load()
    finally:
        if bar is not None:
            bar.close()


def _with_axes(options: dict, names: list[str]) -> dict:
    options = _parameter_keywords(options, names)
    for name in names:
        if options.get(name) is None:
            raise ValueError(f"{name} is missing: give it as {name}='omega=0.1:1:500', "
                             f"{name}=('omega', 0.1, 1.0, 500) or a parameter keyword omega=(0.1, 1.0, 500)")
        options[name] = _axis(options[name], name)
    return options


def bifurcation(sweep=None, *, out=None, progress=True, **options):
    """Poincaré sections along one parameter: `bifurcation("omega=0.1:1:500", transient=100)`
    or `bifurcation(omega=(0.1, 1.0, 500), mu=0.2)`."""
    return _job("bifurcation", out, progress, _with_axes({"sweep": sweep, **options}, ["sweep"]))


def lyapunov(sweep=None, *, out=None, progress=True, **options):
    """λ_max (and with method="variational" the spectrum) along one parameter."""
    return _job("lyapunov", out, progress, _with_axes({"sweep": sweep, **options}, ["sweep"]))


def map(x=None, y=None, *, out=None, progress=True, **options):  # noqa: A001  (the CLI's name)
    """A 2-D map: `map(("omega", 0.3, 0.9, 256), "y0=0.0100000048:0.0100002:256", steps_per_rev=1024)`
    or `map(omega=(0.3, 0.9, 256), y0=(0.0100000048, 0.0100002, 256))`."""
    return _job("map", out, progress, _with_axes({"x": x, "y": y, **options}, ["x", "y"]))


def bench(**options) -> list[dict]:
    """`rotorsweep bench`: its rows (backend, precision, mode, lanes, lane-steps/s, ...)."""
    with tempfile.TemporaryDirectory(prefix="rotorsweep-") as tmp:
        path = pathlib.Path(tmp) / "bench.json"
        _engine().run(["bench", *_words(options), "--json", str(path)], None)
        return json.loads(path.read_text())["rows"]


def info() -> dict:
    """What `rotorsweep info` prints: version, the backends usable here (best first), the
    default backend with its instruction set and threads, the GPUs."""
    return _engine().info()


def params(preset: str = "paper", model: str = "rotor") -> dict:
    """Every numeric parameter of a model (the rotor's in a preset): {name: {unit, value,
    meaning, derived}}; `state.NAME` rows are the initial state's components."""
    return _engine().params(preset, model)


def version() -> str:
    return _engine().version()
