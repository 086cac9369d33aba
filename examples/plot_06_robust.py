"""
Robustness: Monte Carlo over the parameters' scatter
====================================================

Real panels and springs scatter: a slack set to 30 mm may be 28 or 32 mm, the shear springs'
stiffness a few per cent off. In the strong case of Fig. 9 at 115 rad/s the response is
bistable, so the scatter decides which screens can jump. ``vf.robust`` draws seeded samples of
the scattered parameters and finds every periodic orbit at the operating frequency for each one
(on the exact frequency curve, with stability).

In the figure the histograms of the relative amplitude B2, the floating frame's peak
acceleration a3, one panel's peak force and the force on the foundation are split into the
samples with one stable response (blue) and those with two or more (red, jump-prone). The
jump-prone screens sit on the upper branch with B2 near 37-40 mm and 8-12 kN in each panel; the
others on the lower branch, where the panels barely pull.
"""

# %%
# The Monte Carlo run
# -------------------
# ``"panels.slack": 0.002`` is a normal scatter of 2 mm standard deviation (SI units),
# ``"uniform:5%"`` a uniform one of +-5 %. 64 samples run in this process in a few seconds (a
# local dask cluster starts by default only from 256 samples; ``workers=N`` forces one). The
# command line: ``vffs robust --omega 115 --set panels.slack=0.03 --set panels.k3=5e6
# --samples 64 --scatter panels.slack=0.002 --scatter screen.k2x=uniform:5% --seed 0``.
import matplotlib.pyplot as plt

import vffs_mj as vf

strong = vf.Params.preset("paper").replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
mc = vf.robust(strong, 115.0, 64, scatter={"panels.slack": 0.002, "screen.k2x": "uniform:5%"}, seed=0)
print(mc.summary())

# %%
# The samples
# -----------
# The table has one row per sample: the drawn values and the quantities of its stable orbit of
# largest B2.
table = mc.to_pandas()
print(table[["sample", "panels.slack", "screen.k2x", "n_stable", "B2_mm", "F_panel_N"]].head())
fig = mc.plot()
plt.show()
