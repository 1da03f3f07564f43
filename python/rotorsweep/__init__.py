"""rotorsweep from Python: output folders as xarray Datasets and publication figures.

    import rotorsweep
    ds = rotorsweep.load("omega-y0")        # any bifurcation, lyapunov or map folder
    rotorsweep.plot(ds, "mle", out="mle.pdf")
"""

from .dataset import load
from ._figures import plot

__all__ = ["load", "plot"]
