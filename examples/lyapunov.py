"""The Lyapunov spectrum along Ω (variational method) and where the motion is chaotic.
python examples/lyapunov.py [OUT_DIR]"""

import pathlib
import sys

import rotorsweep

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
ds = rotorsweep.lyapunov(omega=(0.3, 1.0, 64), method="variational", periods=200, steps_per_rev=512,
                         contact_steps="split", progress=False)
chaotic = ds["omega"].where(ds["mle"] > 0.01, drop=True)
print(f"chaotic at {chaotic.size} of {ds.sizes['omega']} samples; spectrum sums to "
      f"{float(ds['spectrum'].sum('exponent').mean()):.4f} 1/s (−2c/m = {-2 * ds.attrs['param_c'] / ds.attrs['param_m']})")
rotorsweep.plot(ds, "mle", out=out / "lyapunov.pdf")
