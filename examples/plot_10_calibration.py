"""
Calibration on a measured curve
===============================

Before a model can predict a screen, its uncertain parameters have to be found from a
measurement: the shear springs' stiffness and damping, the panels' global stiffness k3 and their
slack e are the hardest to know from drawings. ``vf.fit`` fits any of them to measured
amplitude-frequency points by nonlinear least squares on the exact periodic orbits of eq.
(9)-(10), with standard errors, 95 % intervals and the correlations of the estimates.

The "measured" curve here is synthetic, so that the truth is known: a MuJoCo up-sweep (30 points,
60-130 rad/s) of the paper's screen with k2x, c2x, k3 and e changed by +20 %, -20 %, +25 % and
+25 %, with 0.1 mm of Gaussian noise on every amplitude, written to a CSV file as a test rig
would. The fit starts from the paper's values (Table 2). In the first figure the fitted curves
go through the points and the residuals below are the noise. The second figure shows each
fitted value against the truth, in per cent, with its 95 % interval and the start: all four are
recovered within a few per cent from starts 17-25 % off. The damping c2x and the slack e cover
the truth; k2x and k3, correlated -0.96 (the table below the fit), err together and miss it by
about 2.5-3 standard errors in this noise draw (the intervals cover random errors only).
"""

# %%
# A measured curve
# ----------------
# The CSV has ``omega_rad_s,B1_mm,B2_mm`` and optionally ``direction`` and ``method``: the
# ``sweep.csv`` of ``vffs measure`` or ``vffs sweep`` reads as it is. It is written into a
# temporary folder and read back with ``vf.read_measured``.
import csv
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

paper = vf.Params.preset("paper")
truth = {"screen.k2x": 3.24e6, "screen.c2x": 2084.0, "panels.k3": 605000.0, "panels.slack": 0.0075}
grid = np.linspace(60.0, 130.0, 30)
rig = vf.sweep(paper.replace(**truth), grid, method="mujoco", direction="up").curve("mujoco", "up")
rng = np.random.default_rng(0)
B1 = rig.B1 + 1e-4 * rng.standard_normal(len(grid))
B2 = rig.B2 + 1e-4 * rng.standard_normal(len(grid))

with tempfile.TemporaryDirectory() as folder:
    path = Path(folder) / "measured.csv"
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["method", "direction", "omega_rad_s", "B1_mm", "B2_mm"])
        for w, b1, b2 in zip(rig.omega, B1, B2):
            writer.writerow(["measured", "up", f"{w:.6f}", f"{b1 * 1e3:.6f}", f"{b2 * 1e3:.6f}"])
    data = vf.read_measured(path)

# %%
# The fit
# -------
# Four parameters from the paper's values; the bounds default to a factor of 10 around the
# start. The command line: ``vffs fit measured.csv --fit screen.k2x,screen.c2x,panels.k3,panels.slack``.
result = vf.fit(data, paper, list(truth))
print(result.summary())
fig = result.plot()

# %%
# Fitted against true values
# --------------------------
# ``param_rows()`` has each parameter's value, standard error and 95 % interval (SI units).
rows = result.param_rows()
fig2, ax = plt.subplots(figsize=(7, 3.2), layout="constrained")
for i, row in enumerate(rows):
    value, low, high, start = (100.0 * (row[c] / truth[row["key"]] - 1.0)
                               for c in ("value", "ci95_low", "ci95_high", "start"))
    ax.errorbar(i, value, yerr=[[value - low], [high - value]], fmt="o", color="tab:blue", capsize=4)
    ax.plot(i, start, "x", color="0.5")
ax.plot([], [], "o", color="tab:blue", label="fitted, 95 % interval")
ax.plot([], [], "x", color="0.5", label="start (paper's value)")
ax.axhline(0.0, color="k", lw=0.8)
ax.set_xticks(range(len(rows)), [r["key"] for r in rows])
ax.set_ylabel("difference from the truth [%]")
ax.set_title("calibrated parameters against the synthetic screen's")
ax.legend(fontsize=8)
ax.grid(alpha=0.3, axis="y")
plt.show()
