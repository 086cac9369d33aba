"""A tour of the Python API, as a notebook would use it (run: python examples/api_tour.py [OUT]).

Every step returns a result object; nothing is written until asked (the last lines write into
OUT, default ``api_tour_out``).
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

out = Path(sys.argv[1] if len(sys.argv) > 1 else "api_tour_out")

# The paper's screen (Table 2, 8 panels of 121,000 N/m, e = 6 mm), in SI units.
params = vf.Params.preset("paper")
print(params.to_toml())

# The analytic curve (equivalent linearization, every branch): a SweepResult.
result = vf.sweep(params, method="analytic")
print(result.peak_table())

# A stiffer panel, a wider slack: parameters are frozen; replace() gives a new set.
stiff = params.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
curve = vf.amplitude_curve(stiff)
print("strong case, multi-valued between", curve.multivalued_range, "rad/s")

# MuJoCo and Newmark stepped sweeps on a small grid, and their comparison with the analytic curve.
grid = np.linspace(60.0, 120.0, 13)
both = vf.sweep(params, grid, method="all", direction="up")
comparison = vf.compare(both)
print("\n".join(comparison.summary_lines()))

# One run of the MuJoCo model at 100 rad/s from its steady state.
series = vf.simulate(params, omega=100.0, duration=0.5, from_rest=False)
print(f"x2 over the run: {series.x2.min() * 1e3:.2f} to {series.x2.max() * 1e3:.2f} mm")

# Any screen takes the same calls: the planar screen, its frames pitching in their plane, with
# its own columns (the measuring points at the feed end, centre and discharge end of the deck).
planar = vf.sweep(vf.Params.preset("paper-planar"), grid, method="periodic")
curve, k = planar.operating_row()
print(f"planar screen at {curve.omega[k]:g} rad/s: main frame {curve.quantity('feed_main_a_g')[k]:.2f} g "
      f"at the feed end, {curve.quantity('discharge_main_a_g')[k]:.2f} g at the discharge end")

# Figures draw into your axes (or new ones) and are returned; the backend is yours.
fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
both.plot(ax=axes)
fig2 = series.plot()

# Files only when asked.
out.mkdir(parents=True, exist_ok=True)
both.to_csv(out / "sweep.csv")
comparison.to_csv(out / "compare.csv")
series.to_csv(out / "simulation.csv")
fig.savefig(out / "sweep.png")
fig2.savefig(out / "simulation.png")
vf.log_sweep(both, out / "sweep.rrd")
planar.write(out / "planar")  # sweep.csv, trajectories.png, deck.png, ... of the planar screen
print("wrote", ", ".join(sorted(p.name for p in out.iterdir())))
