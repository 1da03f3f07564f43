"""numpy.load must read every NPY file rotorsweep writes, with the shapes and dtypes of DESIGN 4."""
import json
import sys

import numpy as np


def check(d, count, starts, sections, dtype):
    lane = (count,) if starts == 1 else (count, starts)
    meta = json.load(open(f"{d}/meta.json"))
    p = np.load(f"{d}/poincare.npy")
    assert p.shape == lane + (sections, 4), p.shape
    assert p.dtype == dtype, p.dtype
    assert np.isfinite(p).all()
    a = np.load(f"{d}/axis.npy")
    assert a.shape == (count,) and a.dtype == np.float64
    ax = meta["grid"]["axes"][0]
    assert np.isclose(a[0], ax["from"]) and np.isclose(a[-1], ax["to"])
    assert np.load(f"{d}/starts.npy").shape == lane + (4,)
    for name in ("max_force", "amplitude"):
        v = np.load(f"{d}/{name}.npy")
        assert v.shape == lane and v.dtype == dtype, (name, v.shape, v.dtype)
    f = np.load(f"{d}/flag.npy")
    assert f.dtype == np.uint8 and f.shape == lane and not f.any()
    c = np.load(f"{d}/contact_fraction.npy")
    assert ((0 <= c) & (c <= 1)).all()
    assert meta["integrator"]["sections"] == sections


def check_map(d, nx, ny, starts, dtype):
    meta = json.load(open(f"{d}/meta.json"))
    x, y = np.load(f"{d}/x.npy"), np.load(f"{d}/y.npy")
    assert x.shape == (nx,) and y.shape == (ny,) and x.dtype == np.float64
    assert np.isclose(x[0], meta["grid"]["x"]["from"]) and np.isclose(y[-1], meta["grid"]["y"]["to"])
    shape = (ny, nx, starts)
    for name in ("mle", "amplitude", "max_force"):
        v = np.load(f"{d}/{name}.npy")
        assert v.shape == shape and v.dtype == dtype, (name, v.shape, v.dtype)
        assert np.isfinite(v).all(), name
    p = np.load(f"{d}/period.npy")
    assert p.dtype == np.int32 and p.shape == shape and (p >= 0).all()
    f = np.load(f"{d}/flag.npy")
    assert f.dtype == np.uint8 and f.shape == shape
    c = np.load(f"{d}/contact_fraction.npy")
    assert c.dtype == np.float64 and ((0 <= c) & (c <= 1)).all()
    a = np.load(f"{d}/attractors.npy")
    assert a.dtype == np.int32 and a.shape == (ny, nx) and ((1 <= a) & (a <= starts)).all()
    assert np.load(f"{d}/starts.npy").shape == shape + (4,)
    assert meta["command"] == "map"


check(sys.argv[1], 5, 1, 4, np.float64)
check(sys.argv[2], 3, 2, 4, np.float32)
check_map(sys.argv[3], 5, 3, 2, np.float32)
print("numpy loaded every file: 3 passed, 0 failed")
