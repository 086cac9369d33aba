"""
The equivalent linearization against the exact periodic orbits
==============================================================

The paper solves eq. (9)-(10) by equivalent linearization (EL, eq. 11-19): the dead-zone panel
force is replaced by a linear spring k_e(B2) chosen for a harmonic relative motion of amplitude
B2, and eq. (19) gives every frequency at which the curve has that amplitude. The screen's
equations are piecewise linear, so their periodic orbits can also be computed exactly (closed
form in each region, Newton shooting on the period map). This example measures the EL's error
against those exact orbits.

The first figure is the paper's screen (Table 2, e = 6 mm): the curves lie on top of each other
and the bottom panel gives the EL's difference, at most about 1.6 % in B1 (around its
antiresonance near 90 rad/s, where B1 is only about 1 mm) and 0.5 % in B2. The second figure compares
the three screens of the paper: the paper's, and the weak and strong cases of Fig. 9
(e = 30 mm, k3 = 5e5 and 5e6 N/m). The error grows with the nonlinearity: in the strong case
the EL is up to 8 % off in B1 on the upper branch, and it has no solution at all between its
own upper fold (117.1 rad/s) and the exact one (121.25 rad/s).
"""

# %%
# The paper's screen
# ------------------
# One sweep of each method, put into one ``SweepResult``; ``vf.compare`` takes every EL point
# to the stable exact orbit at the same frequency nearest in B2.
import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf


def el_and_exact(params, grid):
    """The EL curve and the exact orbits on ``grid``, in one SweepResult."""
    el = vf.sweep(params, grid, method="analytic")
    exact = vf.sweep(params, grid, method="periodic")
    return vf.SweepResult(params=params, curves=el.curves + exact.curves, bifurcations=exact.bifurcations)


paper = vf.Params.preset("paper")
grid = np.linspace(1.0, 150.0, 300)
comparison = vf.compare(el_and_exact(paper, grid))
print("\n".join(comparison.summary_lines()))
fig = comparison.plot()

# %%
# Weak and strong nonlinearity
# ----------------------------
# The same comparison for the two cases of Fig. 9, from the comparison's table (``to_pandas``:
# one row per EL solution, ``B*_periodic_diff_pct`` its difference from the exact orbit in %).
cases = {
    "paper's screen (e = 6 mm, k3 = 4.84e5 N/m)": paper,
    "weak case (e = 30 mm, k3 = 5e5 N/m)": paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e5}),
    "strong case (e = 30 mm, k3 = 5e6 N/m)": paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6}),
}
grid = np.linspace(60.0, 150.0, 181)
fig2, axes = plt.subplots(2, 1, sharex=True, figsize=(7.5, 5.5), layout="constrained")
for (label, params), color in zip(cases.items(), ("k", "tab:blue", "tab:red")):
    table = vf.compare(el_and_exact(params, grid)).to_pandas()
    el = table[table["method"] == "analytic"].sort_values("omega_rad_s")
    for ax, q in zip(axes, ("B1", "B2")):
        ax.plot(el["omega_rad_s"], el[f"{q}_periodic_diff_pct"], ".", ms=3, color=color, label=label)
    worst = el[["B1_periodic_diff_pct", "B2_periodic_diff_pct"]].abs().max()
    print(f"{label}: largest |EL - exact| B1 {worst.iloc[0]:.2f} %, B2 {worst.iloc[1]:.2f} %")
for ax, q in zip(axes, ("B1", "B2")):
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_ylabel(f"EL - exact, {q} [%]")
    ax.grid(alpha=0.3)
axes[0].set_title("equivalent linearization against the exact periodic orbits (stable branches)")
axes[0].legend(fontsize=8)
axes[1].set_xlabel(r"excitation frequency $\omega$ [rad/s]")
plt.show()
