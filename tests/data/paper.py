"""Published values of the paper (Nonlinear Model of Vibrating Flip-Flow Screens That Considers
the Effects of Screen Panels), typed once, each with the place it comes from.

Tests take their expectations from here or from an independent method, never from a run of the
code under test.
"""

# Table 2: the investigated screen [SI units].
TABLE_2 = dict(m1=916.0, m2=310.0, m3=39.0, m0=48.78, r=0.08545, k1x=630000.0, c1x=9866.0, k2x=2.7e6, c2x=2605.0)

# Section II.C.3 and IV.A.3: one panel's stiffness, 8 panels, slack 6 mm, global k3 = 4 x 121,000.
PANEL_STIFFNESS_N_PER_M = 121000.0
PANEL_COUNT = 8
SLACK_M = 0.006
K3_N_PER_M = 484000.0

# Section IV.B.2 (Fig. 14), k3 = 484,000 N/m: e [mm] -> (w at the B1 peak [rad/s], B1 peak [mm],
# B2 peak [mm]); the listed "second-order natural frequencies" are where B1 peaks on the
# equivalent-linearization curve (docs/equations.md).
SLACK_PEAKS = {
    6: (115.7, 11.36, 38.45),
    12: (113.9, 11.22, 37.87),
    18: (112.0, 11.09, 37.29),
    24: (110.2, 10.96, 36.73),
}
# The paper prints these to 4 significant digits (0.05 % of the smallest, 10.96 mm, is 0.005 mm):
# a reproduction agrees to the rounding of the last printed digit, 0.5 units in it.
SLACK_PEAKS_PRINTED_REL = 0.5 * 0.01 / 10.96  # the coarsest: 0.01 mm in 10.96 mm

# Section IV.A.3: the proposed model's relative amplitude at 80.8 rad/s (e = 6 mm), printed to
# three significant digits.
B2_AT_80_8_MM = 6.44

# Table 1: the panel.
TABLE_1 = dict(length_mm=328.0, width_mm=800.0, thickness_mm=4.0, density_kg_m3=1200.0, slot_mm=(3.0, 20.0),
               shore_a=89.0, youngs_modulus_mpa=17.22, c10_mpa=2.3, c01_mpa=0.57)

# Section II.C.1 (Fig. 4): A2 = 6 mm at 12 Hz; e [mm] -> PSD of the fixed-end force at 12 Hz [N^2/Hz].
FIG4_PSD_12HZ = {-6: 3.65e5, -3: 2.71e5, 0: 1.37e5, 3: 0.31e5, 6: 0.13e5}
# Section II.C.2 (Fig. 5): e = 6 mm; A2 [mm] -> PSD at 12 Hz and at 24 Hz [N^2/Hz].
FIG5_PSD = {8: (0.31e5, 0.16e5), 10: (0.53e5, 0.26e5), 12: (1.79e5, 0.39e5)}

# Fig. 9: the weak and strong nonlinearity cases (e = 30 mm).
FIG9_SLACK_M = 0.03
FIG9_K3_WEAK = 5e5
FIG9_K3_STRONG = 5e6
