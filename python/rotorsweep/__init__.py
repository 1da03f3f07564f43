"""rotorsweep from Python: the jobs (bifurcation, lyapunov, map, bench) with the CLI's names,
output folders as xarray Datasets, and publication figures.

    import rotorsweep
    ds = rotorsweep.map(("omega", 0.3, 0.9, 64), "y0=0.0100000048:0.0100002:64", steps_per_rev=1024)
    rotorsweep.plot(ds, "mle", out="mle.pdf")
    ds = rotorsweep.load("omega-y0")        # any bifurcation, lyapunov or map folder
"""

from ._figures import plot
from .api import bench, bifurcation, info, lyapunov, map, params, version
from .dataset import load

__all__ = ["bench", "bifurcation", "info", "load", "lyapunov", "map", "params", "plot", "version"]
