"""
The paper's Fig. 11: classical against proposed model
=====================================================

Fig. 11 of the paper compares the amplitude-frequency curves of the classical model of a
vibrating flip-flow screen (two frames on springs, no panels: eq. 20, Fig. 10) with the proposed
model, in which the flip-flow panels pull as dead-zone springs once the relative displacement
exceeds their slack (eq. 9-10), on the paper's screen (Table 2: 8 panels of 121,000 N/m, so
k3 = 484,000 N/m, slack e = 6 mm) from 1 to 98.6 rad/s.

In the figure the two models agree as long as the relative amplitude B2 stays below the slack
(the dotted line at 6 mm): the panels never pull. Above about 80 rad/s they part: the classical
B2 rises much faster, 42 % above the proposed model's at 98.6 rad/s, where the paper measured
the classical model's error as 40.69 % against its test rig. The red star is the paper's
6.44 mm at 80.8 rad/s (Section IV.A.3); the triangles are a MuJoCo stepped up-sweep of the
proposed model, on top of its equivalent-linearization (EL) curve. The bottom panel is Fig. 12's
error of the classical model.
"""

# %%
# Run the study
# -------------
# ``vf.run_study("classical", params)`` varies only the panel count (the given panels against
# ``panels.count = 0``) and keeps every other value. ``quick=True`` steps the time-marching
# sweeps 1.6 rad/s apart instead of 0.4 rad/s (the analytic curves are complete either way); the
# full figure is ``vffs study classical`` (or ``quick=False``), about four times longer.
import matplotlib.pyplot as plt

import vffs_mj as vf

params = vf.Params.preset("paper")
study = vf.run_study("classical", params, quick=True)
print(study.summary())

# %%
# The figure
# ----------
# ``plot()`` draws B1, B2 and the classical model's excess in B2 against the excitation
# frequency and returns the matplotlib figure.
fig = study.plot()
plt.show()
