"""A bifurcation diagram along Ω (the paper's Fig. 2(c) protocol, coarser): run, look at the
periods, draw the sections. python examples/bifurcation.py [OUT_DIR]"""

import pathlib
import sys

import rotorsweep

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
ds = rotorsweep.bifurcation(omega=(0.1, 1.0, 200), continuation=True, steps_per_rev=1024, sections=50,
                            progress=False)
periodic = (ds["period"] > 0).mean().item()
print(f"{ds.sizes['omega']} samples, {periodic:.0%} periodic; sections {dict(ds['poincare'].sizes)}")
rotorsweep.plot(ds, coord="y", size="double", out=out / "bifurcation.png")
