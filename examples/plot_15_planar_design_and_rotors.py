"""
The screen in its plane: where the exciter sits, and what turns it
==================================================================

Two questions a designer of a linear-motion screen asks, on the ``paper-planar`` screen at
100 rad/s (just above the paper's 98.6 rad/s).

**Where along the deck must the exciter sit** for a peak acceleration of 4.5 g at the feed end of
the main frame? ``vf.design`` with a planar screen continues the exact periodic orbit in the
exciter's position and finds every position that meets the target, with its stability, the
folds in w along its branch and the sensitivity. Its targets are the planar columns of
``sweep.csv`` (``feed_main_a_g``, ``centre_main_angle_rad``, ``panel_force_max_N``, ...).

**What turns the exciter.** A linear-motion exciter is a pair of counter-rotating eccentric
rotors. Geared together (``planar.exciter_drive = "rotor"``, on the ``[exciter]`` table's
induction motor) they give the force along their line: the exact orbit, at the speed the motor
turns them. Without the gears, each on its own motor (``"twin-motors"``), they keep in phase
only as far as the frame's motion pulls them together. On this screen they settle 90 deg apart,
which turns the force by 45 deg, onto the deck, and the normal component of the throw is gone.
The second figure shows both MuJoCo runs of the MJCF of ``mjcf/planar/`` (``vf.simulate`` with
``drive=``, the screen's other drives), each started in the steady state of the force drive.
"""

# %%
# The exciter's position for 4.5 g at the feed end
# ------------------------------------------------
# ``vffs design --preset paper-planar --omega 100 --target feed_main_a_g=4.5
# --vary planar.exciter_along=-0.3:0.3`` does the same on the command line.
import math

import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

planar = vf.Params.preset("paper-planar")
result = vf.design(planar, 100.0, target="feed_main_a_g=4.5", vary="planar.exciter_along=-0.3:0.3")
print(result.summary())
fig = result.plot()

# %%
# Geared rotors and twin motors
# -----------------------------
# ``vffs simulate --preset paper-planar --set planar.exciter_drive=twin-motors --omega 100
# --duration 4`` is one of these runs; ``simulation.csv`` ends with the rotors' speeds, their
# phase difference and the motors' torque. ``from_rest=False`` starts the run in the steady state
# of the force drive at 100 rad/s, the rotors turning at that speed (from rest, the converter would
# ramp up over ``exciter.ramp_time``).
runs = {drive: vf.simulate(planar, 100.0, 4.0, from_rest=False, drive=drive)
        for drive in ("rotor", "twin-motors")}
fig2, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True, layout="constrained")
for drive, series in runs.items():
    ax[0].plot(series.time, np.degrees(series.rotor[:, 3]), label=drive)
    ax[1].plot(series.time, series.rotor[:, 1], lw=0.6, label=drive)
    ax[2].plot(series.time, series.q[:, 1] * 1e3, lw=0.4, label=drive)
ax[0].set_ylabel("rotor phase\ndifference [deg]")
ax[1].set_ylabel("rotor 1 speed [rad/s]")
ax[2].set_ylabel("main frame normal\nmotion [mm]")
ax[2].set_xlabel("time [s]")
for a in ax:
    a.grid(alpha=0.3)
    a.legend(loc="right", fontsize=8)
fig2.suptitle("paper-planar at a converter frequency of 100 rad/s, started in the force drive's steady state",
              fontsize=10)
for drive, series in runs.items():
    last = series.rotor[-round(2 * math.pi / 100.0 / (series.time[1] - series.time[0])):]
    print(f"{drive}: rotor 1 at {last[:, 1].mean():.2f} rad/s, "
          f"phase difference {math.degrees(last[:, 3].mean()):.1f} deg")
plt.show()

# sphinx_gallery_thumbnail_number = 2
