"""Other models from Python: their parameters as keywords and axes, their state's components
as the `state` coordinate, a basin map's attractor ids, and plots of them."""

import json

import numpy as np
import pytest

pytest.importorskip("xarray")
pytest.importorskip("rotorsweep._rotorsweep", reason="the extension module is not built")
import rotorsweep  # noqa: E402


def test_lorenz_spectrum_has_three_exponents_named_by_the_state():
    ds = rotorsweep.lyapunov(model="lorenz", rho=(27, 28, 2), method="variational", periods=300,
                             steps_per_rev=100, progress=False)
    assert list(ds.state.values) == ["x", "y", "z"]
    assert ds["spectrum"].shape == (2, 3)
    total = ds["spectrum"].sum("exponent").values
    np.testing.assert_allclose(total, -(10 + 1 + 8 / 3), atol=1e-3)
    assert json.loads(ds.attrs["meta_json"])["model"]["name"] == "lorenz"


def test_model_parameters_and_errors():
    table = rotorsweep.params(model="duffing")
    assert set(table) >= {"delta", "alpha", "beta", "gamma", "omega"}
    assert table["omega"]["value"] == pytest.approx(1.2)
    with pytest.raises(ValueError, match="unknown model"):
        rotorsweep.params(model="pendulum")
    with pytest.raises(ValueError, match="unknown parameter"):
        rotorsweep.bifurcation(model="lorenz", sweep=("rho", 20, 30, 3), set={"omega": 1}, progress=False)


def test_a_duffing_basin_map_loads_and_plots(tmp_path):
    ds = rotorsweep.map(model="duffing", gamma=0.2, x=("state.x", -2, 2, 12), y=("state.v", -2, 2, 12),
                        observables="period", steps_per_rev=64, transient=60, sections=64, progress=False,
                        out=tmp_path / "basins")
    ids = ds["attractors"].values
    assert ids.shape == (12, 12)
    assert set(np.unique(ids)) == {1, 2}  # one period-1 orbit in each well
    assert (tmp_path / "basins" / "basins.png").exists()
    rotorsweep.plot(ds, "attractors", out=tmp_path / "basins_attractors.png")
    assert (tmp_path / "basins_attractors.png").stat().st_size > 0
