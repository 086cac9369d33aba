"""The screen driven by its machine: the rotor on a motor in MJCF, run-up and run-down (exciter), and
accelerometer records turned into amplitude-frequency curves (measurement).

May import the foundation, exact, marching, mj and sweeps (the steady curve a run is held to).
"""
