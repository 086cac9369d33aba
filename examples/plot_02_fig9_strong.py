"""
Fig. 9(b): the strong case through both folds, with stability
=============================================================

Fig. 9(b) of the paper is its case of strong nonlinearity: slack e = 30 mm and a global panel
stiffness k3 = 5e6 N/m, the rest of Table 2 kept. The resonance peak bends to the right, the
curve is multi-valued, and the paper remarks that "it is difficult to track the multi-value
regimes".

Here the exact periodic orbits of eq. (9)-(10) (piecewise linear, solved in closed form per
region and continued by pseudo-arclength) trace the whole S-shaped curve through both folds, and
their Floquet multipliers give each orbit's stability. In the first figure the stable branches
are solid and the middle branch between the folds (111.32 and 121.25 rad/s) is dashed; the
circles are the grazing points where the panels start to pull (B2 = e). The second figure shows
the largest multiplier modulus: it crosses 1 exactly at the folds. In the third, stepped-sine
sweeps of the MuJoCo model and of Newmark-beta, up and down, follow the upper and lower branches
and jump near the folds, while the equivalent linearization (black, eq. 17-19) folds at
117.1 rad/s, 4.2 rad/s short of the exact upper fold.
"""

# %%
# The exact curve, continued through its folds
# --------------------------------------------
import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

strong = vf.Params.preset("paper").replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
curve = vf.periodic_curve(strong, 50.0, 150.0)
print(curve.summary())
fig = curve.plot()

# %%
# Stability along the curve
# -------------------------
# ``curve.max_multiplier`` is the largest modulus of the Floquet multipliers of each orbit (the
# eigenvalues of the monodromy matrix); above 1 the orbit is unstable.
fig2, ax = plt.subplots(figsize=(7, 3.2), layout="constrained")
ax.plot(curve.omega, curve.max_multiplier, color="tab:cyan", lw=1.5)
ax.axhline(1.0, color="0.4", ls=":", lw=1)
for fold in curve.events("fold"):
    lower = fold.omega < 115.0
    ax.axvline(fold.omega, color="tab:red", ls="--", lw=0.8)
    ax.annotate(f"fold {fold.omega:.2f} rad/s", (fold.omega, 1.0), xytext=(-4 if lower else 4, 18),
                textcoords="offset points", fontsize=8, color="tab:red", ha="right" if lower else "left")
ax.set_xlabel(r"excitation frequency $\omega$ [rad/s]")
ax.set_ylabel(r"largest $|\mu|$ [-]")
ax.set_title("Floquet multipliers of the exact orbits: unstable where above 1")
ax.grid(alpha=0.3)

# %%
# Stepped sweeps jump at the folds
# --------------------------------
# ``method="all"`` runs the EL, the exact orbits and stepped sweeps of MuJoCo and Newmark-beta
# in both directions. ``steady="newton"`` finds each stepped point by Newton on the engine's own
# period map, started from the exact orbit of the branch the sweep follows (the result is still
# the engine's response); it is about five times faster than marching each point to its steady
# state. The grid here is 100-130 rad/s in steps of 0.5 rad/s; the paper's whole figure, both
# cases, is ``vffs study nonlinearity``.
grid = np.linspace(100.0, 130.0, 61)
result = vf.sweep(strong, grid, method="all", direction="both", steady="newton")
for c in result.curves:
    if c.method in ("mujoco", "newmark"):
        b2 = c.B2
        k = int(np.argmax(np.abs(np.diff(b2)) / np.minimum(b2[:-1], b2[1:])))
        print(f"{c.label:13s} jumps between {c.omega[k]:.1f} and {c.omega[k + 1]:.1f} rad/s "
              f"(B2 {b2[k] * 1e3:.1f} -> {b2[k + 1] * 1e3:.1f} mm)")
fig3 = result.plot()
plt.show()
