"""
From accelerometers to amplitude-frequency curves
=================================================

The paper measured its screen with two accelerometers at the frames' centroids while a converter
swept the motor from 0 to 98.6 rad/s, and integrated their signals twice (Section IV.A, Fig. 8).
``vf.measure`` is that pipeline: each acceleration (the main frame's a1, and the relative
a2 = a1 - a3) is high-passed at 1 Hz, integrated, high-passed, integrated and high-passed again;
then over windows of three revolutions a mean, a trend and four harmonics of the rotor's phase
are fitted, and half the peak-to-peak of the periodic part is the amplitude at the window's mean
speed.

The accelerations here are synthetic: the simulated run-up of the paper's screen (converter ramp
of 30 s), with what a real sensor adds, white noise of 0.005 g RMS and offsets of +0.05 g and
-0.03 g, and without the rotor speed, which the pipeline estimates from the zero crossings of
the relative displacement. In the figure the measured points lie on the exact steady curve to
within a few per cent; what is left is mostly the run-up's own distance from the steady state
(a swept response lags: B1's resonance peak comes out a little late and high).
"""

# %%
# A record of accelerations
# -------------------------
# The run-up's table has the accelerations in g; the file the pipeline reads has ``time_s``,
# ``a1_g`` and ``a3_g`` (a ``rotor_speed_rad_s`` column would be used where present). It goes
# into a temporary folder.
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

params = vf.Params.preset("paper")
run = vf.run_up(params, to_omega=98.6)
table = run.to_pandas()

rng = np.random.default_rng(12)
noise = 0.005  # [g] RMS
a1 = table["a1_g"] + 0.05 + noise * rng.standard_normal(len(table))
a3 = table["a3_g"] - 0.03 + noise * rng.standard_normal(len(table))

with tempfile.TemporaryDirectory() as folder:
    path = Path(folder) / "accelerometers.csv"
    np.savetxt(path, np.column_stack([table["time_s"], a1, a3]), delimiter=",", fmt="%.9g",
               header="time_s,a1_g,a3_g", comments="")
    record = vf.read_accelerations(path)
print(f"{len(record.time)} samples over {record.time[-1]:.1f} s, speed column: {record.speed is not None}")

# %%
# The pipeline
# ------------
# The command line: ``vffs measure accelerometers.csv``.
measured = vf.measure(record, params)
print(measured.summary())
fig = measured.plot()

# %%
# The signals, a few revolutions
# ------------------------------
# What the sensors gave near 60 rad/s: the floating frame's acceleration is the larger one.
window = (record.time > 18.0) & (record.time < 18.5)
fig2, ax = plt.subplots(figsize=(7.5, 3.0), layout="constrained")
ax.plot(record.time[window], record.a1[window] / 9.80665, lw=0.8, label="a1, main frame")
ax.plot(record.time[window], record.a3[window] / 9.80665, lw=0.8, label="a3, floating frame")
ax.set_xlabel("time [s]")
ax.set_ylabel("acceleration [g]")
ax.set_title("the accelerometers' signals (noise and offsets included)")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
plt.show()
