"""
A design target: which slack gives the wanted relative amplitude?
=================================================================

The relative amplitude B2 of the two frames is what flips the panels and loosens the material on
them; the paper's Fig. 14 shows how it falls with the panels' slack e. A designer asks the
reverse question: at the operating speed, which slack gives a B2 of 15 mm?

``vf.design`` continues the exact periodic orbit at the operating frequency in the varied
parameter, through its folds and from every orbit at the lower bound, and refines every crossing
of the target (Brent's method, Newton shooting at each trial). Each solution comes with its
Floquet stability, the folds in frequency along its own branch (where the response would jump)
and the sensitivity of the target to the parameter.

In the first figure (the paper's screen at 100 rad/s) B2 rises with the slack until the panels
stop pulling (B2 < e, from about 25 mm on), and the one solution, e = 2.52 mm, is the filled
dot. The second figure is the strong case of Fig. 9 at 115 rad/s with a target on the floating
frame's peak acceleration (a3 = 30 g): the only solution lies on the unstable middle branch of
the S (dashed), so it is not a design, and the result says so and names the nearest stable
orbit instead.
"""

# %%
# One stable solution
# -------------------
import warnings

import matplotlib.pyplot as plt

import vffs_mj as vf

paper = vf.Params.preset("paper")
result = vf.design(paper, 100.0, target="B2_mm=15", vary="panels.slack=0:0.03")
print(result.summary())
fig = result.plot()

# %%
# A target met only on an unstable branch
# ---------------------------------------
# The answer is a result, not an error; the library also issues a ``VffsWarning``, which is
# caught here and printed once.
strong = paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
with warnings.catch_warnings():
    warnings.simplefilter("ignore", vf.VffsWarning)
    unstable = vf.design(strong, 115.0, target="a3_g=30", vary="panels.slack=0.02:0.04")
print(unstable.summary())
print("stable designs:", len(unstable.stable_designs), "| nearest stable orbit:", unstable.nearest_stable())
fig2 = unstable.plot()
plt.show()
