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


check(sys.argv[1], 5, 1, 4, np.float64)
check(sys.argv[2], 3, 2, 4, np.float32)
print("numpy loaded every file: 2 passed, 0 failed")
