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
is in ``mjcf/planar/README.md``). It is a screen like the paper's: ``vf.sweep``,
``vf.periodic_orbit``, ``vf.operating_point`` and every other capability take it and give its
own answer, its exact periodic orbits piecewise linear with one dead zone per group of panels,
as for the 2-DOF model.

The first figure is the amplitude-frequency curve along the deck (B1, B2 at the centres of
mass): the 2-DOF model's two resonances, at about 0.7 of its amplitudes (B1 7.8 mm and B2
26 mm at the second, against 11.4 and 38.4 mm), roughly the share cos 45 deg of the exciter's
force (at 45 deg to the deck) that acts along the deck. The second shows what the 2-DOF model
cannot: the trajectories of both frames at the feed end, the centre and the discharge end at
116 rad/s, at the measuring points on the deck (the beams' anchor height, 0.03 m above the
centres of mass, not the centres themselves). Because the exciter's line of action misses the
centre of mass, the frames pitch, and the throw differs along the deck: the ellipses at the
feed and discharge ends differ in size and angle. The third figure gives the along- and
normal-to-deck amplitudes at the three places against frequency.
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
result = vf.sweep(planar, np.linspace(10.0, 150.0, 71), method="periodic")
print(result.summary())
for _, event in result.bifurcations:
    print(f"{event.type} at {event.omega:.4f} rad/s")
fig = result.plot(title="paper-planar: the amplitudes along the deck")

# %%
# One orbit
# ---------
# ``vf.periodic_orbit`` is the exact T-periodic response at one frequency, with its Floquet
# multipliers; its six coordinates are x1, w1, theta1, x2, w2, theta2 (``orbit.amplitude``), and
# ``vf.operating_point`` gives its columns of ``sweep.csv``, the measuring points' included.
orbit = vf.periodic_orbit(planar, 115.0)
print(orbit, f"pitch {orbit.amplitude('theta1') * 1e3:.3g} mrad")
point = vf.operating_point(orbit)
print(", ".join(f"{c} {point.value(c):.4g}" for c in ("feed_main_along_mm", "feed_main_normal_mm",
                                                       "discharge_main_normal_mm", "main_pitch_mrad")))

# %%
# Trajectories along the deck
# ---------------------------
# The planar screen's own figures of ``vffs sweep --preset paper-planar``, in
# ``result.figures()`` (``result.write(out)`` saves them): ``trajectories.png`` (the paths a
# designer draws, at the stable orbit three quarters up the grid, 116 rad/s here) and ``deck.png``
# (the amplitudes at the three places against frequency).
figures = result.figures()
fig2 = figures["trajectories.png"](result)

# %%
# The amplitudes at the three places
# ----------------------------------
# Along and normal to the deck, at the feed end, the centre and the discharge end of both frames
# (a figure of its own, so that the page shows it at full width).
fig3 = figures["deck.png"](result)
plt.show()

# sphinx_gallery_thumbnail_number = 2
