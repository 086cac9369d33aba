"""Calibration: screen parameters fitted to a measured amplitude-frequency curve by nonlinear least
squares on the exact periodic model, with standard errors and intervals (fitting).

May import the foundation and exact.
"""
