"""Two runs of one job compared: fixed against split contact steps at the same N, and each
against a fine reference, sample by sample. python examples/compare_runs.py [OUT_DIR]"""

import pathlib
import sys

import matplotlib.pyplot as plt
import numpy as np

import rotorsweep

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
job = dict(omega=(0.3, 0.9, 32), transient=100, sections=8, progress=False)
fixed = rotorsweep.bifurcation(steps_per_rev=512, contact_steps="fixed", **job)
split = rotorsweep.bifurcation(steps_per_rev=512, contact_steps="split", **job)
fine = rotorsweep.bifurcation(steps_per_rev=8192, contact_steps="split", **job)

# The last section's distance from the fine run, relative to the clearance; periodic samples
# only (a chaotic orbit's sections separate whatever the step).
delta = fine.attrs["param_delta"]
periodic = (fine["period"] > 0).values


def error(ds):
    return np.abs(ds["poincare"].isel(section=-1) - fine["poincare"].isel(section=-1)).max("state") / delta


for name, ds in (("fixed", fixed), ("split", split)):
    print(f"{name}: median error {float(np.median(error(ds)[periodic])):.2e} of δ over {periodic.sum()} periodic samples")
fig, ax = plt.subplots(figsize=(3.4, 2.6), constrained_layout=True)
for name, ds in (("fixed", fixed), ("split", split)):
    ax.semilogy(ds["omega"], error(ds).where(periodic), ".", label=f"{name}, N = 512")
ax.set_xlabel("Ω")
ax.set_ylabel("section error / δ")
ax.legend(frameon=False, fontsize="small")
fig.savefig(out / "compare.png", dpi=200)
