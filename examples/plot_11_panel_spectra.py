"""
One screen panel: force spectra against the slack (Fig. 4)
==========================================================

Section II of the paper studies one flip-flow panel by finite elements (Table 1: polyurethane,
328 x 800 x 4 mm, Shore A 89): one end is clamped to a fixed beam, the other moves along the
span as x2 = A2 sin(w t) at 12 Hz, and the force at the fixed end is analysed by Welch's method
(Hamming window of 4096 samples at 2000 Hz, 50 % overlap, nfft 8192). Here the panel is a MuJoCo
chain of 24 rigid links with axial and bending springs, under gravity (``mjcf/panel/``). Its
slotted sheet's stiffness comes from a finite-element cell, and its damping is the
polyurethane's, Kelvin-Voigt with the loss factor ``panels.loss_factor`` (0.1 at 12 Hz).

Fig. 4 varies the slack e from -6 mm (pre-stretched: always taut) to +6 mm (always slack) at
A2 = 6 mm. In the figure (left) the force is a smooth 12 Hz wave when the panel is always
stretched, and turns into pulls with flexural motion between them as the slack grows. Its power
spectral density (right) has mainly the 12 Hz peak at e = -6 mm, and clear 24 and 36 Hz
harmonics at e = -3, 0 and 3 mm, where the panel is both taut and slack. The fundamental falls
step by step as the slack grows, as in the paper: there it falls from 3.65e5 to 0.13e5 N^2/Hz.
The model's fundamental is 9-27 % below the paper's for e = -6 ... 3 mm. Always slack
(e = 6 mm), the damped panel hardly pulls, and what force there is comes at half the drive
frequency (6, 18 and 30 Hz). The paper's 0.13e5 there is not reproduced
(``docs/guide/panel.md``).
"""

# %%
# The study
# ---------
# Slacks and amplitudes in metres. Where the panel goes slack its force can be chaotic (here at
# e = 3 mm), so a spectrum is a statistic of the record: the shaded bands are the 16-84 % spread of the
# Welch segments' periodograms. The records here are 3.07 s long (two Welch segments) to keep
# the example short; ``vffs panel spectrum --slack-mm -6,-3,0,3,6 --amplitude-mm 6 --freq-hz 12``
# uses 10.24 s (nine segments).
import matplotlib.pyplot as plt

import vffs_mj as vf

study = vf.panel.spectrum_study([-0.006, -0.003, 0.0, 0.003, 0.006], [0.006], duration=3.072, transient=0.5)
print(study.summary())
fig = study.plot()
plt.show()
