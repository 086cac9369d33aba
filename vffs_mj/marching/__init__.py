"""Time marching to the steady state: the one steady-state contract (steady), Newmark-beta on
eq. (9)-(10) in numpy (newmark), Newton shooting on any period map (shooting), and the independent
scipy integration the tests hold the solvers to (reference, written from the paper, not from physics).

May import the top-level foundation, analytic and exact (the shooting's period map); never mj,
machine, sizing, calibration, output or cli; never mujoco.
"""
