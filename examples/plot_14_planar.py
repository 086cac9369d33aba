"""
The screen in its plane: trajectories along the deck
====================================================

The paper's model (eq. 9) moves both frames along one line, the screen surface. The planar
screen gives each frame three degrees of freedom in the screen's vertical plane (along the deck,
normal to it, and pitch), puts the isolation and shear springs at their positions with
stiffnesses along and normal to the deck, runs each panel from a beam of one frame to the next
beam of the other with its own dead zone (eq. 10 per panel), and lets the exciter's force act at
an angle and a point of its own. Preset ``paper-planar`` puts Table 2 on the paper's geometry
(deck 2.7 m at 15 deg, exciter at 45 deg, 0.45 m above the centre of mass; every assumed value
is in ``mjcf/planar/README.md``). Its exact periodic orbits are computed as for the 2-DOF model,
piecewise linear with one dead zone per group of panels.

The first figure is the amplitude-frequency curve along the deck (B1, B2 at the centres of
mass): the 2-DOF model's two resonances, at about 0.7 of its amplitudes (B1 7.8 mm and B2
26 mm at the second, against 11.4 and 38.4 mm), roughly the share cos 45 deg of the exciter's
force (at 45 deg to the deck) that acts along the deck. The second shows what the 2-DOF model
cannot: the trajectories of both frames at the feed end, the centre and the discharge end at
114 rad/s. Because the exciter's line of action misses the centre of mass, the frames pitch,
and the throw differs along the deck: the ellipses at the feed and discharge ends differ in
size and angle. The third figure gives the along- and normal-to-deck amplitudes at the three
places against frequency.
"""

# %%
# The curve
# ---------
# The exact periodic orbits, continued with stability, on 71 frequencies from 10 to 150 rad/s;
# ``vffs sweep --preset paper-planar --method all`` adds the EL, MuJoCo and Newmark-beta.
import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

planar = vf.Params.preset("paper-planar")
result = vf.planar_sweep(planar, np.linspace(10.0, 150.0, 71), method="periodic")
print(result.summary())
_, axes = plt.subplots(1, 2, figsize=(9, 3.4), layout="constrained")
fig = result.plot(ax=axes)

# %%
# One orbit
# ---------
# ``vf.planar_orbit`` is the exact T-periodic response at one frequency, with its Floquet
# multipliers.
orbit = vf.planar_orbit(planar, 115.0)
print(orbit)

# %%
# Trajectories along the deck
# ---------------------------
# The other figures of ``vffs sweep --preset paper-planar``: ``trajectories.png`` (the ellipses a
# designer draws, at the orbit nearest 114 rad/s) and ``deck.png`` (the amplitudes at the three
# places against frequency).
fig2 = result.plot_trajectories(114.0)
fig3 = result.plot_deck()
plt.show()

# sphinx_gallery_thumbnail_number = 2
