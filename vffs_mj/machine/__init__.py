"""The screen driven by its machine.

=================  ==============================================================================
``rotor``          the exciter as a rotor on a motor in MJCF, attached to the screen's model
``exciter``        the integration: run-up, run-down, a run at a held speed
``run``            :class:`RunResult`: a run's samples and what they show, its files and figure
``measurement``    accelerometer records turned into amplitude-frequency curves
=================  ==============================================================================

May import the foundation, exact, marching, mj and sweeps (the steady curve a run is held to).
"""

MAX_OMEGA = 1000.0
"""Largest converter frequency a run accepts [rad/s] (the paper's screen runs at 98.6 rad/s)."""
MAX_RAMP_TIME = 3600.0
"""Longest converter ramp [s]."""
