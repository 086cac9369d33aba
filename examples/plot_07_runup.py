"""
A run-up through the first resonance
====================================

The paper's model prescribes the exciter's speed. A real screen is started by an unbalanced
motor on a frequency converter and runs up through its first resonance (the frames in phase on
the isolation springs, 22.8 rad/s on the paper's screen), where the isolation springs see their
largest transient, before it settles at the operating speed. Here the eccentric blocks
(m0 = 48.78 kg at r = 85.45 mm, Table 2) are a rotor on the main frame turned by an induction
motor (MJCF ``mjcf/exciter/``); the converter ramps from 0 to 98.6 rad/s in 30 s and holds.

In the figure the top panel shows the converter's frequency, the rotor speed a slip below it and
the motor's torque; the middle one the displacements x1 and x2; the bottom one the envelope (half
peak-to-peak of each revolution) against the rotor speed over the exact steady curve. The
run-up passes the first resonance with a B1 3 % above the steady peak, a little above its
frequency (the response lags the sweep), and ends at 96.1 rad/s with the steady amplitudes.
"""

# %%
# The run
# -------
# About 34,000 RK4 steps of 1 ms (the ramp and the hold until steady): under two seconds. The
# command line: ``vffs runup --to 98.6``.
import matplotlib.pyplot as plt

import vffs_mj as vf

params = vf.Params.preset("paper")
run = vf.run_up(params, to_omega=98.6)
print(run.summary())

# %%
# The figure
# ----------
fig = run.plot()

# %%
# The first resonance, closer
# ---------------------------
# The run's arrays are in SI units; the main frame's displacement x1 while the rotor passes the
# first resonance, with the rotor speed on a second axis.
window = (run.time > 4.0) & (run.time < 12.0)
fig2, ax = plt.subplots(figsize=(7.5, 3.2), layout="constrained")
ax.plot(run.time[window], run.x1[window] * 1e3, lw=0.6, color="tab:blue")
ax.set_xlabel("time [s]")
ax.set_ylabel("main frame x1 [mm]", color="tab:blue")
speed = ax.twinx()
speed.plot(run.time[window], run.rotor_speed[window], color="tab:red", lw=1.2)
speed.axhline(22.8, color="tab:red", ls=":", lw=0.8)
speed.set_ylabel("rotor speed [rad/s]", color="tab:red")
ax.set_title("passing the first resonance (22.8 rad/s, dotted)")
plt.show()
