"""Calibration: screen parameters fitted to a measured amplitude-frequency curve by nonlinear least
squares on the exact periodic model, with standard errors and intervals.

=============  ==================================================================================
``measured``   the measured points (:class:`MeasuredCurve`) and reading them from CSV
``model``      the keys a fit can vary, and the exact periodic amplitudes at the measured points
``result``     :class:`FitResult`: fitted values, uncertainty, the fitted curve, its files
``fitting``    bounds, the optimiser, the statistics: :func:`fit`
=============  ==================================================================================

May import the foundation and exact.
"""
