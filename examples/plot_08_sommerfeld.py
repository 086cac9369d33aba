"""
The Sommerfeld effect: a weak motor captured at the first resonance
===================================================================

A motor of limited power may not drive the screen through its first resonance: near it the
screen's dampers take so much power that the motor's torque, held at its limit, balances the
resistive torque below the resonance, and the rotor stays there while the converter runs on to
its target (the Sommerfeld effect; Kononenko, *Vibrating Systems with a Limited Power Supply*,
1969). At a steady speed the motor's mean torque equals the mean resistive torque, which for a
harmonic response of amplitudes B1, B2 at w is

.. math:: T_{res}(\\omega) = \\omega (c_{1x} B_1^2 + c_{2x} B_2^2) / 2 + b\\,\\omega,

with b the bearings' damping, the amplitudes taken here from the equivalent-linearization
curve of eq. (17)-(19) of the paper.

In the left panel the converter ramps to 98.6 rad/s in 10 s for several torque limits: up to
10 N m the rotor is captured at 20-22.5 rad/s, on the rising side of the resistive torque's peak
(10.3 N m at 23.2 rad/s); from 10.5 N m it passes and settles where T_res meets the limit. The
right panel puts each run's final speed and the motor's mean torque over its last 2 s on the
steady T_res curve (the horizontal lines are the limits; at 60 N m the motor is not at its
limit and settles at 96 rad/s, a slip below the converter).
"""

# %%
# The runs
# --------
# Six torque limits (the full sweep of twelve is ``python analysis/sommerfeld.py``). A run that
# does not reach its target issues a ``VffsWarning``; here the warnings are silenced and the
# result's own ``speed_warning()``, the same text, is printed instead.
import warnings

import matplotlib.pyplot as plt
import numpy as np

import vffs_mj as vf

params = vf.Params.preset("paper")
limits = (6.0, 9.0, 10.0, 10.5, 16.0, 60.0)
runs = {}
for limit in limits:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vf.VffsWarning)
        limited = params.replace(**{"exciter.torque_limit": limit})
        runs[limit] = vf.run_up(limited, to_omega=98.6, ramp_time=10.0)
    print(f"{limit:5.1f} N m: final speed {runs[limit].final_speed():6.2f} rad/s. "
          f"{runs[limit].speed_warning() or 'reaches its target speed'}")

# %%
# The steady resistive torque
# ---------------------------
# From the EL curve's stable points (``vf.amplitude_curve``: every branch, amplitudes in m).
curve = vf.amplitude_curve(params)
order = np.argsort(curve.response.omega)
w = curve.response.omega[order]
B1, B2 = curve.response.B1[order], curve.response.B2[order]
keep = curve.stable[order]
s, b = params.screen, params.exciter.bearing_damping
t_res = w * (s.c1x * B1 ** 2 + s.c2x * B2 ** 2) / 2 + b * w

# %%
# The figure
# ----------
fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.3), layout="constrained")
colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(limits)))
for (limit, run), color in zip(runs.items(), colors):
    left.plot(run.time, run.rotor_speed, color=color, lw=1.1, label=f"{limit:g} N m")
    captured = run.final_speed() < 48.0
    motor = np.mean(run.motor_torque[run.time > run.time[-1] - 2.0])  # the motor's mean torque, last 2 s
    right.axhline(limit, color="0.85", lw=0.7, zorder=0)
    right.plot(run.final_speed(), motor, "o", mfc="none", ms=7, color="tab:red" if captured else "tab:blue")
left.plot(runs[60.0].time, runs[60.0].converter, color="0.5", ls="--", lw=0.8, label="converter")
left.set_xlabel("time [s]")
left.set_ylabel("rotor speed [rad/s]")
left.set_title("run-up to 98.6 rad/s in 10 s; torque limit")
left.legend(fontsize=8, ncol=2)
left.grid(alpha=0.3)
right.plot(w[keep], t_res[keep], ".", ms=1.5, color="k", label="steady resistive torque (EL, eq. 17-19)")
right.plot([], [], "o", mfc="none", color="tab:red", label="final speed, captured")
right.plot([], [], "o", mfc="none", color="tab:blue", label="final speed, passed")
right.set_xlim(0, 105)
right.set_ylim(0, 30)
right.set_xlabel("rotor speed [rad/s]")
right.set_ylabel("torque [N m]")
right.set_title("stationary speeds: motor torque = resistive torque")
right.legend(fontsize=8, loc="upper left")
right.grid(alpha=0.3)
plt.show()
