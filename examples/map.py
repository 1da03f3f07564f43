"""A resumable Ω × y0 map of λ_max and periods, kept in a folder (rerun: nothing to redo), then
saved as netCDF. python examples/map.py [OUT_DIR]"""

import pathlib
import sys

import rotorsweep

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
folder = out / "omega-y0"
ds = rotorsweep.map(omega=(0.3, 0.9, 24), y0=(0.0100000048, 0.0100002, 16), observables="mle,period",
                    steps_per_rev=512, transient=50, sections=200, out=folder, resume=folder.exists(),
                    progress=False)
print(f"λ_max from {float(ds['mle'].min()):.3f} to {float(ds['mle'].max()):.3f} 1/s; "
      f"period-1 pixels: {int((ds['period'] == 1).sum())} of {ds['period'].size}")
rotorsweep.plot(ds, "mle", out=out / "map-mle.png")
rotorsweep.plot(rotorsweep.load(folder), "period", out=out / "map-period.svg")
ds.to_netcdf(out / "omega-y0.nc")
