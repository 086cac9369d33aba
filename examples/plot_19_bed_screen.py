"""
The material on the deck: a bed riding the screen's flexible panels
====================================================================

``vf.bed(params, omega, deck="screen")`` puts a particle bed on the planar screen's own deck: the
flexible panels (chains of links clamped between the beams) and the beams, in the screen's MJCF,
two-way coupled. The feed drops particles at the feed end at a feed rate, they ride the panels to
the discharge end, and the fines pass the panels' slots with Gaudin's probability at each contact
(``docs/guide/bed.md``). Here the default bed (5 t/h over the panel's 0.8 m, 2.5 and 8 mm
particles at 20 / 80 % by mass) at 100 rad/s for 1.2 s after the empty screen's warm-up.
"""

# %%
# The run and what a designer reads from it
# -----------------------------------------
import matplotlib.pyplot as plt

import vffs_mj as vf

params = vf.Params.preset("paper-planar")  # its panels are taken flexible for the bed
result = vf.bed(params, 100.0, deck="screen", duration=1.2, warmup=0.5)
print(result.summary())
row = result.summary_row()
print(f"throw index of the panels at the feed, centre and discharge: {row['throw_index_feed']:.1f}, "
      f"{row['throw_index_centre']:.1f}, {row['throw_index_discharge']:.1f}; of the frames: {row['deck_throw_index']:.2f}")

# %%
# The figure
# ----------
# Top left the panels and the bed at the last sample, the particles by size; top right the bed
# panel by panel; bottom left the frames with and without the bed; bottom right the cumulative
# screening efficiency along the deck.
result.plot()
plt.show()

# %%
# What the figure says
# --------------------
# The flip-flow panels, not the frames, throw the material: the frames move the deck at a throw
# index below 3 and the panels' mid-spans at 3-40. So the bed is in flight most of the time and
# reaches tens of centimetres above the panels, and a bed of this size barely changes the
# frames' amplitudes; as an added mass it is small (the bed in flight adds almost none), its
# damping a few hundred N s/m. 1.2 s is short for the means (``vffs bed`` runs 2 s by
# default); the spreads of ``analysis/bed_screen_yade.py`` say how far they are from steady.
