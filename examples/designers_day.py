"""A designer's day in a notebook, from ``import vffs_mj as vf`` alone (issue #20).

Usage: python examples/designers_day.py [OUT_DIR]

Loads the paper's screen, sweeps it, continues the exact curve through its folds on a stiffer
screen, searches the slack that meets a target, maps two parameters, runs a Monte Carlo and a
run-up, and calibrates the screen on data it computed itself. Every table goes into pandas
(numeric columns) and the map into xarray. Nothing but ``vf.`` names is used, and every
computation runs in this process (no dask cluster, no ``__main__`` guard needed). Writes each
result's files into OUT_DIR (default: results/designers_day) and prints one line per step.
"""

import sys

import numpy as np

import vffs_mj as vf

out = sys.argv[1] if len(sys.argv) > 1 else "results/designers_day"
params = vf.Params.preset("paper")

# 1. The paper's screen over frequency, and its exact periodic orbits.
sweep = vf.sweep(params, np.linspace(10.0, 150.0, 71), method="periodic")
df = sweep.to_pandas()
print(f"sweep: {len(df)} rows, largest B2 {df.B2_mm.max():.2f} mm")
print(sweep.summary(), end="")

# 2. A stiffer screen: the exact curve continued through its folds.
stiff = params.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
curve = vf.periodic_curve(stiff, 50.0, 150.0)
folds = [round(b.omega, 2) for b in curve.events("fold")]
print(f"{curve!r}; folds at {folds} rad/s")

# 3. The slack that gives B2 = 15 mm at 100 rad/s.
design = vf.design(params, 100.0, target="B2_mm=15", vary="panels.slack=0:0.03")
print(design.summary(), end="")

# 4. A small map of slack and panel stiffness, into xarray.
grid = vf.design_map(params, 100.0, vary=["panels.slack=0.004:0.012:4", "panels.k3=3e5:6e5:3"], target="B2_mm=15")
ds = grid.to_xarray()
print(f"map: {dict(ds.sizes)}, B2 from {float(ds.B2_mm.min()):.2f} to {float(ds.B2_mm.max()):.2f} mm")

# 5. The scatter of the operating point.
mc = vf.robust(params, 100.0, 16, scatter={"screen.k2x": "10%", "panels.slack": 0.001}, seed=0)
print(f"{mc!r}; a3 spread {mc.to_pandas().a3_g.std():.3f} g")

# 6. A run-up through the first resonance (a short converter ramp).
run = vf.run_up(params, 98.6, ramp_time=10.0)
print(run.summary(), end="")

# 7. Calibration on its own data: the exact curve of a screen with a stiffer k2x.
truth = params.replace(**{"screen.k2x": 3.0e6})
data = vf.sweep(truth, np.linspace(70.0, 125.0, 12), method="periodic")
fit = vf.fit(data, params, ["screen.k2x"], starts=0)
print(f"fit: k2x = {fit.value('screen.k2x'):.4g} N/m (truth 3e6)")

# Every result writes the files the command line writes for it.
for result in (sweep, curve, design, grid, mc, run, fit):
    result.write(f"{out}/{type(result).__name__}")
print(f"wrote {out}/")
