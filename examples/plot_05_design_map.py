"""
A design map over slack and panel stiffness
===========================================

Fig. 13 and 14 of the paper vary the panels' stiffness and slack one at a time. A design map
varies both: at the operating frequency (115 rad/s, the strong case of Fig. 9) every cell of a
grid of slack e and global panel stiffness k3 gets all its periodic orbits, found by continuing
the exact orbit in e along each row from every orbit at the row's lower bound, with their
stability.

In the figure the left panel is the relative amplitude B2 of the stable orbit of largest B2 in
each cell (the worst case of the coexisting responses), with the target B2 = 30 mm in red; the
middle one counts the stable responses: in the hatched band (e of about 24-33 mm) there are two,
so the screen can jump between them; the right panel is the distance in e to the nearest fold of
the row's curve.
"""

# %%
# The map
# -------
# A map this small runs in the calling process (no dask cluster: that starts by default only
# from 1600 cells, where it pays on this machine; ``workers=N`` forces one). The map here has
# 21 x 7 cells; the command line equivalent with a finer grid is
# ``vffs map --omega 115 --set panels.slack=0.03 --set panels.k3=5e6
# --vary panels.slack=0.02:0.04:41 --vary panels.k3=3e6:6e6:13 --target B2_mm=30``.
import matplotlib.pyplot as plt

import vffs_mj as vf

strong = vf.Params.preset("paper").replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
dmap = vf.design_map(strong, 115.0, vary=["panels.slack=0.02:0.04:21", "panels.k3=3e6:6e6:7"],
                     target="B2_mm=30")
print(dmap.summary())

# %%
# The map as a labelled array
# ---------------------------
# ``to_xarray()`` gives an ``xarray.Dataset`` with the two parameters as coordinates, so a cell
# is selected by value.
ds = dmap.to_xarray()
cell = ds.sel({"panels.slack": 0.03, "panels.k3": 5e6}, method="nearest")
print(f"e = 30 mm, k3 = 5 MN/m: {int(cell['n_stable'])} stable response(s), "
      f"worst-case B2 = {float(cell['B2_mm']):.1f} mm")

fig = dmap.plot()
plt.show()
