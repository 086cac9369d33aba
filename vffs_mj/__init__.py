"""vffs-mj: dynamics of vibrating flip-flow screens with a MuJoCo model and analytic solutions.

The library in one screen::

    import vffs_mj as vf

    params = vf.Params.preset("paper")             # Table 2 of the paper, SI units
    result = vf.sweep(params, method="analytic")    # or "mujoco", "newmark", "all"
    fig = result.plot()                             # a matplotlib Figure; nothing is written
    result.to_csv("sweep.csv")
    series = vf.simulate(params, omega=100.0, duration=1.0)
    study = vf.run_study("slack", params)
    start = vf.run_up(params, to_omega=98.6)       # the screen driven by a rotor on a motor

Subpackages: :mod:`vffs_mj.panel` (one screen panel, Section II) and :mod:`vffs_mj.cli` (the
``vffs`` command, a thin layer on this API).
"""

__version__ = "0.2.0"

from .analytic import AnalyticCurve, amplitude_curve, equivalent_stiffness, linear_response, solve_at_frequency
from .comparison import Comparison, compare
from .errors import ParamError, SimulationError, VffsError
from .exciter import RunResult, run_down, run_up
from .frequency_sweep import METHODS, analytic_curve, sweep
from .model import ScreenModel, build, export_xml
from .mujoco_engine import MujocoSettings, mujoco_sweep, simulate
from .newmark import NewmarkSettings, newmark_sweep
from .params import PRESETS, PanelParams, Params, ScreenParams, load, to_toml
from .recording import log_simulation, log_sweep
from .results import Curve, SweepResult, TimeSeries
from .steady import SteadyState
from .studies import STUDIES, StudyResult, run_study

from . import panel  # noqa: E402  (the subpackage of Section II: vf.panel)

__all__ = [
    "__version__",
    "Params", "ScreenParams", "PanelParams", "PRESETS", "load", "to_toml",
    "ParamError", "SimulationError", "VffsError",
    "ScreenModel", "build", "export_xml",
    "sweep", "METHODS", "analytic_curve", "SweepResult", "Curve",
    "AnalyticCurve", "amplitude_curve", "equivalent_stiffness", "linear_response", "solve_at_frequency",
    "simulate", "TimeSeries", "mujoco_sweep", "MujocoSettings", "newmark_sweep", "NewmarkSettings", "SteadyState",
    "compare", "Comparison",
    "run_study", "STUDIES", "StudyResult",
    "log_sweep", "log_simulation",
    "run_up", "run_down", "RunResult",
    "panel",
]
