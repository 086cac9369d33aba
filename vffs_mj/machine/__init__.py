"""The screen driven by its machine: the rotor on a motor in MJCF, run-up and run-down (exciter), and
accelerometer records turned into amplitude-frequency curves (measurement).

May import the foundation, exact, marching, mj and sweeps (the steady curve a run is held to).
"""

MAX_OMEGA = 1000.0
"""Largest converter frequency a run accepts [rad/s] (the paper's screen runs at 98.6 rad/s)."""
MAX_RAMP_TIME = 3600.0
"""Longest converter ramp [s]."""
