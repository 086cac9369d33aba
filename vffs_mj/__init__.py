"""vffs-mj: dynamics of vibrating flip-flow screens with a MuJoCo model and analytic solutions.

The library in one screen::

    import vffs_mj as vf

    params = vf.Params.preset("paper")             # Table 2 of the paper, SI units
    result = vf.sweep(params, method="analytic")    # or "periodic", "mujoco", "newmark", "all"
    fig = result.plot()                             # a matplotlib Figure; nothing is written
    result.to_csv("sweep.csv")
    curve = vf.periodic_curve(params, 1.0, 150.0)   # the exact orbits, stability, bifurcations
    series = vf.simulate(params, omega=100.0, duration=1.0)
    study = vf.run_study("slack", params)
    start = vf.run_up(params, to_omega=98.6)       # the screen driven by a rotor on a motor
    planar = vf.sweep(vf.Params.preset("paper-planar"), method="periodic")  # the same calls, any screen

Every capability takes any screen model (:mod:`vffs_mj.screens`: the paper's 2-DOF screen, the
planar screen of a ``[planar]`` table, a model added later): ``vf.screen_model(params)`` is the
one place that picks it, and every function above works on its coordinates, dead zones and MJCF.

Every capability is a name of this package (``vffs_mj.__all__``), loaded when first used (PEP 562),
so that ``import vffs_mj`` stays light (mujoco, dask and matplotlib come in with the functions that
need them). The code lives in subpackages by concept, the data flowing one way (each may import
only those listed before it):

=================  =============================================================================
``vffs_mj``        errors, params, physics (eq. 9-10 once), peaks, files, protocol (the result
                   protocol), progress, interrupts, plotting
``planar``         the planar screen's own parts: geometry, matrices, MJCF, measuring points, figures
``screens``        the screen protocol and its implementations (the 2-DOF and the planar screen),
                   their modes
(top level)        results (curves, sweeps, time series: a screen's columns), analytic (the paper's
                   equivalent linearization in closed form), linearization (any screen's, and the
                   choice between them), comparison (method against method)
``exact``          the exact periodic orbits, their operating quantities, the continuation, the chart
``marching``       the steady-state contract, Newmark-beta, shooting, the scipy reference
``mj``             the MuJoCo model of any screen, its stepped sweeps and its own periodic orbits
``machine``        the screen on its rotors and motors: run-up and run-down; accelerometers to curves
``sizing``         design targets, maps, robustness, parameter curves (on dask)
``calibration``    parameters fitted to measured curves
``output``         rerun recordings
``panel``          one screen panel (Section II), driven by the screen's stretches
(top level)        sweeps (every method over a frequency grid), studies
``cli``            the ``vffs`` command, a thin layer on all of the above
=================  =============================================================================

The modules' former flat paths (``vffs_mj.continuation``, ``vffs_mj.design``, ...) still import for
this release, with a ``DeprecationWarning`` (:mod:`vffs_mj._compat`).
"""

from importlib import import_module as _import_module

from . import _compat

__version__ = "0.2.0"

_NAMES = {
    # parameters, errors, the equations
    "params": ("Params", "ScreenParams", "PanelParams", "LoadParams", "BedParams", "PRESETS", "load", "to_toml"),
    "errors": ("ParamError", "SimulationError", "VffsError", "VffsWarning", "Interrupted"),
    "physics": ("equations", "Equations", "panel_force"),
    # the screen models
    "screens": ("Screen", "TwoDofScreen", "PlanarScreen", "SCREENS", "Motion", "screen_model"),
    "screens.modes": ("Modes", "modes", "natural_frequencies"),
    "protocol": ("Result", "ResultProtocol", "RESULT_CLASSES"),
    # curves over frequency, every method
    "sweeps": ("sweep", "METHODS", "analytic_curve"),
    "results": ("Curve", "SweepResult", "TimeSeries"),
    "analytic": ("AnalyticCurve", "amplitude_curve", "equivalent_stiffness", "linear_response",
                 "solve_at_frequency"),
    "comparison": ("Comparison", "compare"),
    "studies": ("STUDIES", "StudyResult", "run_study"),
    # the exact periodic orbits
    "exact.periodic": ("PeriodicOrbit", "periodic_orbit"),
    "exact.continuation": ("ContinuationResult", "SolutionsAt", "solutions_at", "continue_parameter",
                           "continue_frequency", "operating_point"),
    "exact.operating": ("OperatingPoint",),
    "exact.chart": ("OperatingChart", "operating_chart"),
    # time marching and the MuJoCo model
    "marching.steady": ("SteadyState",),
    "marching.newmark": ("NewmarkSettings", "newmark_sweep"),
    "mj.model": ("ScreenModel", "build", "export_xml"),
    "mj.engine": ("MujocoSettings", "mujoco_sweep", "simulate"),
    # the machine, design, calibration, output
    "machine.run": ("RunResult",),
    "machine.exciter": ("run_up", "run_down"),
    "machine.synchronisation": ("SyncResult", "synchronisation"),
    "particles.result": ("BedResult", "bed"),
    "particles.screen_result": ("ScreenBedResult",),
    "output.bed": ("log_bed",),
    "machine.measurement": ("Measurement", "AccelerationRecord", "measure", "read_accelerations"),
    "sizing.targets": ("DesignResult", "design"),
    "sizing.maps": ("DesignMap", "design_map"),
    "sizing.robustness": ("RobustResult", "robust"),
    "sizing.parameter_curves": ("ParameterCurve", "parameter_curve"),
    "sizing.bed_studies": ("BedMap", "BedRobust", "BedRuns", "bed_map", "bed_robust"),
    "calibration.result": ("FitResult",),
    "calibration.measured": ("MeasuredCurve", "read_measured"),
    "calibration.fitting": ("fit",),
    "output.rerun": ("log_sweep", "log_simulation", "log_run", "log_orbit"),
}
_WHERE = {name: module for module, names in _NAMES.items() for name in names}
_RENAMED = {"periodic_curve": ("exact.continuation", "continue_frequency")}
"""Top-level names that are a clearer name of a function kept under its own name."""

__all__ = ["__version__", "panel", *_WHERE, *_RENAMED]


def __getattr__(name: str):
    """Load a public name on first use (PEP 562); the former flat module paths through the aliases."""
    if name in _WHERE:
        value = getattr(_import_module(f"{__name__}.{_WHERE[name]}"), name)
    elif name in _RENAMED:
        module, attr = _RENAMED[name]
        value = getattr(_import_module(f"{__name__}.{module}"), attr)
    elif name in ("panel", "cli", "planar", "screens", *_compat.SUBPACKAGES):
        value = _import_module(f"{__name__}.{name}")
    elif name in _compat.ALIASES:
        return _compat.alias(name)  # not cached: each use of a former path warns
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


_compat.install()
