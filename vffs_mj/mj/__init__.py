"""The MuJoCo screen: the MJCF model built through MjSpec (model), its stepped sweeps and simulations
with mujoco.rollout (engine), and its own periodic orbits by shooting and continuation (periodic).

May import the foundation, analytic, exact and marching; never machine, sizing, calibration,
output or cli.
"""
