"""Calibration: screen parameters fitted to measured amplitude-frequency curves on the exact periodic model.

Mathematics
-----------
The data are amplitudes B1_i, B2_i [m] at frequencies w_i, each point from a stepped sweep in a
direction d_i (``up`` or ``down``). The model value of a point is the amplitude of the T-periodic
orbit of eq. (9)-(10) (:func:`vffs_mj.exact.periodic.periodic_orbit`) on the branch that a stepped sweep
in direction d_i reaches: the points of one direction are visited in sweep order and each Newton
iteration starts from the previous point's orbit; where it fails, or converges to an unstable
orbit, the sweep has jumped, and the point takes the stable orbit at w_i of
:func:`vffs_mj.exact.continuation.solutions_at` that is not the branch just left. The fitted
parameters p_k minimise

    S(p) = sum_i (B1_model(w_i; p) - B1_i)^2 + (B2_model(w_i; p) - B2_i)^2

by :func:`scipy.optimize.least_squares` (trust region reflective, within bounds) in scaled
unknowns u_k: u = ln p for a parameter whose lower bound is positive (stiffnesses and dampings
span decades and enter S through ratios), u = p / (upper - lower) for one whose lower bound is
0 (a slack may be 0). The Jacobian is a forward difference in u, each perturbed curve started
from the unperturbed orbits.

Uncertainty. With J the Jacobian of the 2 m residuals in u at the optimum, n parameters and
s^2 = S / (2 m - n), the covariance of u is s^2 (J^T J)^-1; the standard error of p_k is
|dp_k/du_k| times that of u_k, and the 95 % interval p_k +- t_{0.975, 2m-n} se_k (Student's t).

Multimodality. The measurement noise is estimated independently of the model from the data's
own roughness: for a smooth curve sampled densely, the second differences of successive points
are dominated by the noise, var(y_{i+1} - 2 y_i + y_{i-1}) = 6 sigma^2. A fit whose residual s
is more than :data:`POOR_FIT` times that estimate has probably stopped in a local minimum (or the
model does not describe the data): then, and whenever asked for, the fit is restarted from
quasi-random points spread in the bounds, and the best minimum is kept. Two minima are distinct
when their parameters differ by more than 3 standard errors; the result says how many were found.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import Interrupted, ParamError, SimulationError, warn
from ..files import read_csv_rows, write_data_atomic, write_table
from ..protocol import Result
from ..params import Params, to_toml
# _extremes and _fourier are the periodic module's one copy of the amplitude and harmonic integrals.
from ..exact.periodic import STABILITY_MARGIN, PeriodMap, ScreenSystem, _extremes, _fourier, newton, periodic_orbit

__all__ = ["FIT_KEYS", "MEASURES", "CORRELATED", "POOR_FIT", "MeasuredCurve", "FitResult", "read_measured", "parse_bounds", "complete_bounds",
           "model_amplitudes", "fit", "check_keys", "FIT_COLUMNS", "FIT_PARAM_COLUMNS"]

FIT_KEYS = {
    "screen.k1x": "N/m",
    "screen.c1x": "N s/m",
    "screen.k2x": "N/m",
    "screen.c2x": "N s/m",
    "panels.k3": "N/m",
    "panels.stiffness": "N/m",
    "panels.slack": "m",
}
"""The parameters :func:`fit` can fit, with their SI units."""

MEASURES = ("pp", "h1")
"""Amplitude measures: ``pp`` half peak-to-peak (``B1``, ``B2``), ``h1`` first harmonic."""

CORRELATED = 0.99
"""|Correlation| above which two fitted parameters are reported as not separable by the data. The
standard errors already include the correlation; above 0.99 the pair is nearly degenerate (the
data fix one combination of the two, and the errors hinge on a nearly singular J^T J)."""

POOR_FIT = 3.0
"""Residual s above this many times the noise estimated from the data: restart from spread points."""

FIT_COLUMNS = ("omega_rad_s", "direction", "B1_mm", "B2_mm", "B1_fit_mm", "B2_fit_mm", "B1_residual_mm",
               "B2_residual_mm", "branch_jump")
"""Columns of ``fit.csv``: measured and fitted amplitudes, residual = fit - measured, and whether the
model's sweep fell back to the other stable branch at the point (see :func:`model_amplitudes`)."""

FIT_PARAM_COLUMNS = ("key", "value", "stderr", "ci95_low", "ci95_high", "start", "lower", "upper", "unit")
"""First columns of ``fit_params.csv`` (SI units, named in ``unit``); ``corr_<key>`` columns follow,
then ``converged`` (false for a fit cut short by Ctrl-C: the best parameters so far)."""

_REQUIRED = ("omega_rad_s", "B1_mm", "B2_mm")


@dataclass(frozen=True)
class MeasuredCurve:
    """Measured amplitude-frequency points.

    Attributes
    ----------
    omega : ndarray
        Excitation frequency [rad/s].
    direction : ndarray of str
        ``up`` or ``down``: the sweep each point comes from (``up`` where the file says none).
    B1, B2 : ndarray
        Amplitudes of x1 and x2 [m].
    method : str
        The ``method`` of the rows taken from a file with several, or ``""``.
    source : str
        The file read, or ``""``.
    """

    omega: np.ndarray
    direction: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    method: str = ""
    source: str = ""

    def __post_init__(self):
        n = len(self.omega)
        if n < 2:
            raise ParamError(f"{self._where()}{n} measured point(s): a fit needs at least 2")
        for name in ("direction", "B1", "B2"):
            if len(getattr(self, name)) != n:
                raise ParamError(f"{self._where()}{name} has {len(getattr(self, name))} values, omega {n}")
        for name, arr in (("omega_rad_s", self.omega), ("B1", self.B1), ("B2", self.B2)):
            bad = ~(np.isfinite(arr) & (arr > 0))
            if bad.any():
                i = int(np.argmax(bad))
                raise ParamError(f"{self._where()}{name} = {float(arr[i])!r} [SI] at point {i + 1}: must be a finite number > 0")
        bad = ~np.isin(self.direction, ("up", "down"))
        if bad.any():
            raise ParamError(f"{self._where()}direction '{self.direction[np.argmax(bad)]}': allowed: up, down")

    def _where(self) -> str:
        return f"{self.source}: " if self.source else ""

    def __len__(self) -> int:
        return len(self.omega)


def read_measured(path: str | Path, method: str | None = None) -> MeasuredCurve:
    """Read measured points from a CSV with ``omega_rad_s,B1_mm,B2_mm`` (``direction``, ``method`` optional).

    Parameters
    ----------
    path : str or Path
        A file of ``vffs measure`` or ``vffs sweep`` (``sweep.csv``), or any CSV with these columns.
    method : str, optional
        Take the rows of this ``method``. By default: ``measured`` if the file has such rows, else
        the only method, else the first time-marching method (``mujoco``, ``newmark``), else the
        first method of the file.

    Raises
    ------
    ParamError
        For a missing or unreadable file, a missing column, a value that is not a number, an
        amplitude or frequency that is not > 0, an unknown direction or fewer than two points.
    """
    path = Path(path)
    table = read_csv_rows(path, "measured file ")
    # As csv.DictReader reads: blank lines skipped, missing fields None.
    header = table[0] if table else []
    rows = [{h: (r[i] if i < len(r) else None) for i, h in enumerate(header)} for r in table[1:] if r]
    columns = set(rows[0]) if rows else set()
    missing = [c for c in _REQUIRED if c not in columns]
    if missing:
        if not rows:
            raise ParamError(f"{path}: no data rows (expected columns {','.join(_REQUIRED)})")
        raise ParamError(f"{path}: missing column(s) {', '.join(missing)}; needs {','.join(_REQUIRED)} "
                         "(direction, method optional)")
    methods = list(dict.fromkeys((r.get("method") or "").strip() for r in rows)) if "method" in columns else [""]
    if method is None:
        for choice in ("measured", "mujoco", "newmark"):
            if choice in methods:
                method = choice
                break
        else:
            method = methods[0]
    elif method not in methods:
        raise ParamError(f"{path}: no rows of method '{method}'; the file has: {', '.join(m or '(none)' for m in methods)}")
    if "method" in columns:
        rows = [r for r in rows if (r.get("method") or "").strip() == method]
    rows = _steady_rows(rows, path)

    def number(r, i, col):
        text = (r.get(col) or "").strip()
        try:
            return float(text)
        except ValueError:
            raise ParamError(f"{path}: {col} '{text}' in data row {i + 1} is not a number") from None

    values = {}
    for col in _REQUIRED:
        values[col] = np.array([number(r, i, col) for i, r in enumerate(rows)])
        bad = ~(np.isfinite(values[col]) & (values[col] > 0))
        if bad.any():
            i = int(np.argmax(bad))
            raise ParamError(f"{path}: {col} = {rows[i][col].strip()} in data row {i + 1}: must be a finite number > 0")
    omega, B1, B2 = values["omega_rad_s"], values["B1_mm"] * 1e-3, values["B2_mm"] * 1e-3
    direction = np.array([(r.get("direction") or "").strip() or "up" for r in rows], dtype=object)
    return MeasuredCurve(omega=omega, direction=direction, B1=B1, B2=B2, method=method, source=str(path))


def _steady_rows(rows, path):
    """The exact periodic method's rows as a steady measurement: its ``direction=grid`` rows (every
    orbit at each grid frequency; the continued curve's rows, direction empty, left out), the
    stable ones, at the frequencies where one orbit is stable. Where two are, a steady measurement
    cannot say which was measured: those frequencies are left out, with a warning. Other files
    pass unchanged."""
    if not any((r.get("direction") or "").strip() == "grid" for r in rows):
        return rows
    grid = [r for r in rows if (r.get("direction") or "").strip() == "grid"
            and (r.get("stable") or "true").strip().lower() == "true"]
    by_omega: dict[str, list] = {}
    for r in grid:
        by_omega.setdefault((r.get("omega_rad_s") or "").strip(), []).append(r)
    single = [dict(group[0], direction="up") for group in by_omega.values() if len(group) == 1]
    dropped = sum(1 for group in by_omega.values() if len(group) > 1)
    if dropped:
        warn(f"{path}: {dropped} frequency(ies) of the periodic rows have two stable orbits; a steady "
             "measurement cannot say which was measured, so they are left out")
    return single


def parse_bounds(items, keys, start: Params) -> dict[str, tuple[float, float]]:
    """The command line's ``KEY=MIN:MAX`` items [SI], read into :func:`complete_bounds`.

    Raises
    ------
    ParamError
        For a malformed item, and as :func:`complete_bounds`.
    """
    given: dict[str, tuple[float, float]] = {}
    for text in items:
        key, sep, rng = str(text).partition("=")
        key = key.strip()
        parts = rng.split(":")
        if not sep or len(parts) != 2:
            raise ParamError(f"bounds '{text}': expected KEY=MIN:MAX, e.g. panels.slack=0:0.02 (SI units)", "bounds")
        try:
            given[key] = (float(parts[0]), float(parts[1]))
        except ValueError:
            raise ParamError(f"bounds '{text}': MIN and MAX must be numbers (SI units)", "bounds") from None
    return complete_bounds(given, keys, start)


def complete_bounds(given: dict | None, keys, start: Params) -> dict[str, tuple[float, float]]:
    """Bounds of every fitted key: those ``given`` ({key: (min, max)} [SI]), the rest a factor of
    10 around the start.

    Raises
    ------
    ParamError
        For a key that is not fitted, min >= max, a value the key does not allow, a start outside
        its bounds, or a start of 0 without bounds. The messages name the parameter
        (``bounds['panels.slack']``), not a command-line option.
    """
    given = dict(given or {})
    for key, pair in given.items():
        if key not in keys:
            raise ParamError(f"bounds['{key}']: '{key}' is not fitted; fitted: {', '.join(keys)}")
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ParamError(f"bounds['{key}'] = {pair!r}: expected (min, max), numbers in SI units") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
            raise ParamError(f"bounds['{key}'] = ({lo:g}, {hi:g}): need finite min < max")
        for v in (lo, hi):
            try:
                start.replace(**{key: v})
            except ParamError as exc:
                raise ParamError(f"bounds['{key}']: {exc}") from None
        given[key] = (lo, hi)
    bounds = {}
    for key in keys:
        p0 = _get(start, key)
        if key in given:
            lo, hi = given[key]
            if not lo <= p0 <= hi:
                raise ParamError(f"{key} = {p0:g}: the start lies outside its bounds {lo:g}:{hi:g}; "
                                 "start it inside or widen the bounds")
        elif p0 > 0:
            lo, hi = p0 / 10.0, p0 * 10.0
        else:
            raise ParamError(f"{key} = {p0:g}: a start of 0 needs bounds for {key} (min, max)")
        bounds[key] = (lo, hi)
    return bounds


def _get(params: Params, key: str) -> float:
    table, _, name = key.partition(".")
    if key == "panels.k3":
        return params.panels.k3
    return float(getattr(getattr(params, table), name))


def check_keys(keys) -> list[str]:
    keys = [k.strip() for k in keys]
    if not keys or any(not k for k in keys):
        raise ParamError(f"keys '{','.join(keys)}': name at least one parameter; allowed: {', '.join(FIT_KEYS)}", "keys")
    for k in keys:
        if k not in FIT_KEYS:
            import difflib

            close = difflib.get_close_matches(k, list(FIT_KEYS), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ParamError(f"keys: '{k}' cannot be fitted{hint}; allowed: {', '.join(FIT_KEYS)}", "keys")
    if len(set(keys)) != len(keys):
        raise ParamError(f"keys '{','.join(keys)}': a key is named twice", "keys")
    if "panels.k3" in keys and "panels.stiffness" in keys:
        raise ParamError("keys: panels.k3 and panels.stiffness are the same parameter; fit one of them", "keys")
    return keys


def _amp(orbit, measure: str) -> tuple[float, float]:
    return (orbit.B1, orbit.B2) if measure == "pp" else (orbit.B1_h1, orbit.B2_h1)


def _jump_target(params: Params, w: float, left_B2: float):
    """The stable orbit at w other than the branch the sweep just left (nearest B2 ``left_B2``)."""
    from ..exact.continuation import solutions_at

    orbits = [o for o in solutions_at(params, [w]).orbits[0] if o.stable]
    if not orbits:
        raise SimulationError(f"no stable periodic orbit at w = {w:.4f} rad/s for {_short(params)}")
    if len(orbits) == 1:
        return orbits[0]
    # Two stable branches: the one the sweep left is the one nearest its last amplitude.
    return max(orbits, key=lambda o: abs(o.B2 - left_B2))


def _short(params: Params) -> str:
    s, p = params.screen, params.panels
    return f"k2x = {s.k2x:.4g}, k3 = {p.k3:.4g}, e = {p.slack:.4g}"


def model_amplitudes(params: Params, data: MeasuredCurve, measure: str = "pp", warm=None):
    """The model's amplitudes at the measured points, each on the branch its sweep direction reaches.

    Parameters
    ----------
    params : Params
    data : MeasuredCurve
    measure : {"pp", "h1"}
    warm : ndarray (n, 4), optional
        Newton starts per point (e.g. the orbits of nearby parameters); a start whose orbit is
        not converged and stable is replaced by the sweep's own start.

    Returns
    -------
    B1, B2 : ndarray
        Amplitudes [m] in the order of ``data``.
    states : ndarray (n, 4)
        The orbits' states at phase 0.
    jump : ndarray of bool
        Points where Newton from the previous orbit failed or found an unstable orbit, so that
        the point took the other stable orbit of :func:`solutions_at`. (Where Newton lands on
        the other stable branch by itself, because the one it left has ended at a fold, the jump
        is not flagged.)
    """
    n = len(data)
    B1, B2 = np.empty(n), np.empty(n)
    states = np.empty((n, 4))
    jump = np.zeros(n, dtype=bool)
    system = ScreenSystem(params)
    for d in ("up", "down"):
        idx = np.flatnonzero(data.direction == d)
        idx = idx[np.argsort(data.omega[idx], kind="stable")]
        if d == "down":
            idx = idx[::-1]
        prev = None  # (state, B2) of the previous point of this sweep
        for i in idx:
            w = float(data.omega[i])
            point = None
            if warm is not None:
                point = _symmetric_point(system, w, warm[i], measure)
            if point is None:
                point = _symmetric_point(system, w, None if prev is None else prev[0], measure)
            if point is None:
                # Newton failed or found an unstable orbit: the sweep jumps.
                fallback = periodic_orbit(params, w, state0=None if prev is None else prev[0], symmetric=True)
                orbit = _jump_target(params, w, prev[1] if prev is not None else fallback.B2)
                point = (*_amp(orbit, measure), orbit.state0, orbit.B2)
                jump[i] = prev is not None
            B1[i], B2[i], states[i] = point[0], point[1], point[2]
            prev = (point[2], point[3])
    return B1, B2, states, jump


def _symmetric_point(system, w: float, y0, measure: str):
    """(B1, B2, state0, B2 half peak-to-peak) of the stable symmetric orbit Newton finds from y0, or None.

    The same orbit as :func:`vffs_mj.exact.periodic.periodic_orbit` with ``symmetric=True``, at a third
    of its cost: an orbit with y(t + T/2) = -y(t) has its extremes and its first harmonic on half
    a period (the odd harmonics' integrals over the two halves are equal), and its multipliers
    are the squares of the eigenvalues of the half-period monodromy (:func:`newton`).
    """
    pmap = PeriodMap(system, w)
    y, G, _, ok, _ = newton(pmap, pmap.guess() if y0 is None else y0, symmetric=True)
    if not ok:
        return None
    if np.max(np.abs(np.linalg.eigvals(-G)) ** 2) >= 1.0 - STABILITY_MARGIN:
        return None
    _, _, segments = pmap.flow(y, record=True, t_end=0.5 * pmap.T)
    (h1, l1), (h2, l2) = _extremes(pmap, segments, 0), _extremes(pmap, segments, 1)
    pp = (max(h1, -l1), max(h2, -l2))
    if measure == "pp":
        return pp[0], pp[1], y, pp[1]
    coef = 2.0 * sum(_fourier(pmap, seg, (1,)) for seg in segments)
    return 2.0 * abs(coef[0, 0]), 2.0 * abs(coef[1, 0]), y, pp[1]


@dataclass(frozen=True)
class FitResult(Result):
    """Parameters fitted to a measured curve, with their uncertainty and the fitted curve.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is the measured and fitted
    curves (:data:`FIT_COLUMNS`); ``write(out)`` makes ``fit.csv``, ``fit.toml`` (the fitted
    parameters, for ``--config``), ``fit_params.csv`` and ``fit.png``.

    Attributes
    ----------
    keys : tuple of str
        Fitted parameters (dotted keys of :data:`FIT_KEYS`).
    values, stderr, ci_low, ci_high : ndarray
        Fitted values, standard errors and 95 % intervals [SI units of :data:`FIT_KEYS`].
    start, lower, upper : ndarray
        Start and bounds of each parameter.
    correlation : ndarray (n, n)
        Correlation matrix of the estimates.
    params : Params
        The start's parameters with the fitted values.
    data : MeasuredCurve
    B1_fit, B2_fit : ndarray
        The fitted model's amplitudes at the measured points [m].
    jump : ndarray of bool
        Points where the model's sweep jumped to the other stable branch.
    measure : str
        ``pp`` (half peak-to-peak) or ``h1`` (first harmonic).
    rms : float
        Residual standard deviation s = sqrt(S / (2m - n)) [m].
    noise : float
        Noise of the data estimated from its second differences [m] (see the module docstring).
    minima : int
        Distinct local minima among the starts tried.
    starts : int
        Starts tried.
    evaluations : int
        Model curves computed (residual and Jacobian columns).
    seconds : float
        Wall time of the fit [s].
    warnings : tuple of str
        Parameters the data cannot separate, and other doubts.
    converged : bool
        False for a fit cut short by Ctrl-C: ``values`` are the best evaluated so far, without
        standard errors, intervals or correlations (NaN).
    """

    keys: tuple
    values: np.ndarray
    stderr: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray
    start: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    correlation: np.ndarray
    params: Params
    data: MeasuredCurve
    B1_fit: np.ndarray
    B2_fit: np.ndarray
    jump: np.ndarray
    measure: str
    rms: float
    noise: float
    minima: int
    starts: int
    evaluations: int
    seconds: float
    warnings: tuple = field(default_factory=tuple)
    converged: bool = True

    CSV_NAME = "fit.csv"
    PNG_NAME = "fit.png"

    def value(self, key: str) -> float:
        """The fitted value of ``key``."""
        return float(self.values[self.keys.index(key)])

    def rows(self) -> list[dict]:
        """Rows of ``fit.csv`` (:data:`FIT_COLUMNS`), in millimetres."""
        d = self.data
        return [{"omega_rad_s": f"{d.omega[i]:.6f}", "direction": str(d.direction[i]),
                 "B1_mm": d.B1[i] * 1e3, "B2_mm": d.B2[i] * 1e3,
                 "B1_fit_mm": self.B1_fit[i] * 1e3, "B2_fit_mm": self.B2_fit[i] * 1e3,
                 "B1_residual_mm": (self.B1_fit[i] - d.B1[i]) * 1e3,
                 "B2_residual_mm": (self.B2_fit[i] - d.B2[i]) * 1e3, "branch_jump": bool(self.jump[i])}
                for i in range(len(d))]

    def table_columns(self) -> tuple[str, ...]:
        return FIT_COLUMNS

    def param_rows(self) -> list[dict]:
        """Rows of ``fit_params.csv`` (:data:`FIT_PARAM_COLUMNS` and the correlations)."""
        rows = []
        for k, key in enumerate(self.keys):
            row = {"key": key, "value": self.values[k], "stderr": self.stderr[k], "ci95_low": self.ci_low[k],
                   "ci95_high": self.ci_high[k], "start": self.start[k], "lower": self.lower[k],
                   "upper": self.upper[k], "unit": FIT_KEYS[key]}
            row.update({f"corr_{other}": self.correlation[k, j] for j, other in enumerate(self.keys)})
            row["converged"] = str(self.converged).lower()
            rows.append(row)
        return rows

    def params_to_csv(self, path: str | Path) -> Path:
        """Write ``fit_params.csv``: each value, its standard error, 95 % interval and correlations."""
        return write_table(path, list(FIT_PARAM_COLUMNS) + [f"corr_{k}" for k in self.keys] + ["converged"],
                           self.param_rows())

    def to_toml(self) -> str:
        """The fitted parameters as TOML that ``--config`` reads back."""
        head = "" if self.converged else "# interrupted: the best parameters so far, the fit had not converged\n"
        return head + to_toml(self.params)

    def summary(self) -> str:
        """The fitted values, standard errors, intervals and correlations (:meth:`table`)."""
        return self.table()

    def __repr__(self) -> str:
        """One line: what was fitted, on how many points, how well."""
        fitted = ", ".join(f"{k} = {v:.4g}" for k, v in zip(self.keys, self.values))
        return (f"<FitResult on {len(self.data)} points: {fitted}; s = {self.rms * 1e3:.3g} mm"
                + ("" if self.converged else ", not converged") + ">")

    def table(self) -> str:
        """The fitted values, standard errors, intervals and correlations as a text table."""
        lines = [f"{'parameter':<18} {'value':>12} {'std. error':>11} {'95 % interval':>27} {'start':>11}  unit"]
        for k, key in enumerate(self.keys):
            lines.append(f"{key:<18} {self.values[k]:12.5g} {self.stderr[k]:11.3g} "
                         f"{'[' + format(self.ci_low[k], '.5g') + ', ' + format(self.ci_high[k], '.5g') + ']':>27} "
                         f"{self.start[k]:11.4g}  {FIT_KEYS[key]}")
        if len(self.keys) > 1:
            lines.append("correlation:")
            short = [k.split(".")[1] for k in self.keys]
            lines.append(" " * 18 + "".join(f"{s:>10}" for s in short))
            for k, s in enumerate(short):
                lines.append(f"{s:<18}" + "".join(f"{c:10.3f}" for c in self.correlation[k]))
        lines.append(f"{len(self.data)} points ({self.data.method or 'no method column'}), measure "
                     f"{'half peak-to-peak' if self.measure == 'pp' else 'first harmonic'}; residual "
                     f"s = {self.rms * 1e3:.4g} mm, noise from the data ~ {self.noise * 1e3:.3g} mm; "
                     f"{self.starts} start(s), {self.minima} distinct minimum(s); {self.evaluations} curves "
                     f"in {self.seconds:.2f} s")
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """B1 and B2 against w (measured markers, fitted lines) and their residuals below.

        Parameters
        ----------
        ax : sequence of four matplotlib Axes, optional
            (B1, B2, B1 residual, B2 residual); a new 2 x 2 figure when omitted.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting import new_axes

        fig, axes = new_axes(ax, 2, 2, figsize=(10, 6), sharex="col",
                             gridspec_kw={"height_ratios": [3, 1]}) if ax is None else new_axes(ax, 2, 2)
        d = self.data
        styles = {"up": dict(marker="^", color="tab:blue"), "down": dict(marker="v", color="tab:orange")}
        for col, (name, meas, fitted) in enumerate((("B1", d.B1, self.B1_fit), ("B2", d.B2, self.B2_fit))):
            top, bottom = axes[col], axes[2 + col]
            for direction in ("up", "down"):
                sel = np.flatnonzero(d.direction == direction)
                if not len(sel):
                    continue
                sel = sel[np.argsort(d.omega[sel])]
                st = styles[direction]
                top.plot(d.omega[sel], meas[sel] * 1e3, ls="none", ms=4, mfc="none", label=f"measured, {direction}", **st)
                top.plot(d.omega[sel], fitted[sel] * 1e3, "-", color=st["color"], lw=1.2, label=f"fit, {direction}")
                bottom.plot(d.omega[sel], (fitted[sel] - meas[sel]) * 1e3, ls="none", ms=3, **st)
            if name == "B2" and self.params.panels.count:
                top.axhline(self.params.panels.slack * 1e3, color="gray", ls=":", lw=1, label="slack e")
            bottom.axhline(0.0, color="k", lw=0.8)
            top.set_ylabel(f"${name[0]}_{name[1]}$ [mm]")
            bottom.set_ylabel("fit - measured [mm]")
            bottom.set_xlabel("excitation frequency $\\omega$ [rad/s]")
            top.grid(alpha=0.3)
            bottom.grid(alpha=0.3)
            top.legend(fontsize=8, loc="upper left")
        fitted_text = ", ".join(f"{k.split('.')[1]} = {v:.4g}" for k, v in zip(self.keys, self.values))
        fig.suptitle(f"fit on {len(d)} points: {fitted_text}", fontsize=9)
        return fig

    def other_files(self, out: Path) -> list[Path]:
        return [write_data_atomic(out / "fit.toml", self.to_toml()), self.params_to_csv(out / "fit_params.csv")]


def _noise(data: MeasuredCurve) -> float:
    """Noise of the amplitudes from their second differences along each sweep [m]."""
    parts = []
    for d in ("up", "down"):
        idx = np.flatnonzero(data.direction == d)
        idx = idx[np.argsort(data.omega[idx])]
        for arr in (data.B1, data.B2):
            if len(idx) >= 3:
                parts.append(np.diff(arr[idx], 2))
    if not parts:
        return float("nan")
    dd = np.concatenate(parts)
    # The median of squares is robust to the few large second differences near a resonance or a
    # jump; for Gaussian noise median(z^2) = 0.455 var(z).
    return float(math.sqrt(np.median(dd ** 2) / 0.455 / 6.0))


def _robust(r) -> float:
    """Robust scale of residuals, the same estimator as :func:`_noise` (median of squares)."""
    return float(math.sqrt(np.median(np.asarray(r) ** 2) / 0.455))


def _poor(r, noise: float) -> bool:
    """Whether residuals ``r`` are well above the noise of the data (:data:`POOR_FIT`)."""
    return bool(math.isfinite(noise) and noise > 0 and _robust(r) > POOR_FIT * noise)


class _Problem:
    """The least-squares problem in scaled unknowns u, with warm starts between evaluations."""

    def __init__(self, start: Params, data: MeasuredCurve, keys, bounds, measure: str, step: float):
        self.start, self.data, self.keys, self.measure, self.step = start, data, list(keys), measure, step
        self.lo = np.array([bounds[k][0] for k in keys])
        self.hi = np.array([bounds[k][1] for k in keys])
        self.log = self.lo > 0
        self.scale = np.where(self.log, 1.0, self.hi - self.lo)
        self.target = np.concatenate([data.B1, data.B2])
        self.evaluations = 0
        self._last = None  # (u, residual, states) of the last unperturbed evaluation
        self.best = None  # (cost, u, residual, jump) of the best unperturbed evaluation so far

    def to_u(self, p):
        p = np.asarray(p, dtype=float)
        return np.where(self.log, np.log(np.where(self.log, p, 1.0)), p / self.scale)

    def to_p(self, u):
        u = np.asarray(u, dtype=float)
        return np.where(self.log, np.exp(u), u * self.scale)

    def dp_du(self, u):
        return np.where(self.log, np.exp(u), self.scale)

    def params(self, u) -> Params:
        p = np.clip(self.to_p(u), self.lo, self.hi)
        return self.start.replace(**{k: float(v) for k, v in zip(self.keys, p)})

    def curve(self, u, warm=None):
        self.evaluations += 1
        B1, B2, states, jump = model_amplitudes(self.params(u), self.data, self.measure, warm=warm)
        return np.concatenate([B1, B2]), states, jump

    def residual(self, u):
        model, states, jump = self.curve(u)
        r = model - self.target
        self._last = (np.array(u, dtype=float), r, states)
        cost = float(r @ r)
        if self.best is None or cost < self.best[0]:
            self.best = (cost, np.array(u, dtype=float), r, jump)
        return r

    def jacobian(self, u):
        u = np.asarray(u, dtype=float)
        if self._last is None or not np.array_equal(self._last[0], u):
            self.residual(u)
        _, r0, states = self._last
        J = np.empty((len(r0), len(u)))
        uhi = self.to_u(self.hi)
        steps, shifted = [], []
        for k in range(len(u)):
            h = self.step * max(1.0, abs(u[k])) if not self.log[k] else self.step
            # Step inside the bounds: backwards at the upper bound.
            if u[k] + h > uhi[k]:
                h = -h
            up = u.copy()
            up[k] += h
            steps.append(h)
            shifted.append(self.params(up))
        # Each column's curve starts from the unperturbed orbits: Newton needs one or two steps.
        # (Two processes for the columns did not pay on 2 cores: see analysis/fit_benchmark.py.)
        columns = [model_amplitudes(p, self.data, self.measure, warm=states) for p in shifted]
        columns = [np.concatenate([c[0], c[1]]) for c in columns]
        self.evaluations += len(columns)
        for k, (h, col) in enumerate(zip(steps, columns)):
            J[:, k] = (col - self.target - r0) / h
        return J


def _interrupted_fit(prob: _Problem, data: MeasuredCurve, keys, p0, measure: str, noise: float, starts: int,
                     t0: float) -> FitResult | None:
    """Ctrl-C during a fit: the best evaluation so far as a result flagged not converged (no statistics)."""
    if prob.best is None:
        return None
    cost, u, r, jump = prob.best
    n, m = len(keys), len(prob.target)
    nan = np.full(n, np.nan)
    model = r + prob.target
    values = np.clip(prob.to_p(u), prob.lo, prob.hi)
    return FitResult(keys=tuple(keys), values=values, stderr=nan, ci_low=nan, ci_high=nan, start=p0, lower=prob.lo,
                     upper=prob.hi, correlation=np.full((n, n), np.nan), params=prob.params(u), data=data,
                     B1_fit=model[:m // 2], B2_fit=model[m // 2:], jump=np.asarray(jump, bool), measure=measure,
                     rms=math.sqrt(cost / max(m - n, 1)), noise=noise, minima=0, starts=starts,
                     evaluations=prob.evaluations, seconds=time.perf_counter() - t0,
                     warnings=("interrupted: the best parameters so far, the fit had not converged",),
                     converged=False)


def fit(data: MeasuredCurve, start: Params, keys, bounds: dict | None = None, measure: str = "pp",
        starts: int | None = None, seed: int = 0, step: float = 1e-6, tol: float = 1e-8) -> FitResult:
    """Fit the parameters ``keys`` of ``start`` to the measured curve ``data`` by nonlinear least squares.

    Parameters
    ----------
    data : MeasuredCurve
        Measured points (see :func:`read_measured`).
    start : Params
        Known parameters, and the start of the fitted ones.
    keys : sequence of str
        Parameters to fit, from :data:`FIT_KEYS`.
    bounds : dict, optional
        ``{key: (min, max)}`` [SI]; default a factor of 10 around the start (:func:`complete_bounds`).
    measure : {"pp", "h1"}
        Amplitude measure of the data: half peak-to-peak or first harmonic.
    starts : int, optional
        Further starts spread in the bounds. Default: none unless the fit from ``start`` leaves a
        residual above :data:`POOR_FIT` times the noise of the data, then 4.
    seed : int
        Seed of the spread starts.
    step : float
        Forward-difference step in the scaled unknowns.
    tol : float
        ``ftol`` and ``xtol`` of :func:`scipy.optimize.least_squares` (relative change of the sum of
        squares and of the scaled unknowns at which it stops).

    Returns
    -------
    FitResult

    Raises
    ------
    ParamError
        For a key that cannot be fitted, bad bounds, an unknown measure, or too few points.
    SimulationError
        When the model has no stable orbit at a measured frequency.

    Notes
    -----
    The method, the scaling, the covariance s^2 (J^T J)^-1 and the test for several minima are
    described in the module docstring.
    """
    from scipy.optimize import least_squares
    from scipy.stats import qmc, t as student_t

    t0 = time.perf_counter()
    keys = check_keys(keys)
    if measure not in MEASURES:
        raise ParamError(f"measure '{measure}': allowed: {', '.join(MEASURES)}", "measure")
    if starts is not None and starts < 0:
        raise ParamError(f"starts = {starts}: must be >= 0")
    if 2 * len(data) <= len(keys):
        raise ParamError(f"{len(data)} measured point(s) give {2 * len(data)} amplitudes: too few for "
                         f"{len(keys)} parameter(s) (need more amplitudes than parameters)")
    if any(k.startswith("panels.") for k in keys) and start.panels.count == 0:
        raise ParamError("panels.count = 0: a screen without panels has no panel parameter to fit")
    bounds = complete_bounds(bounds, keys, start)
    prob = _Problem(start, data, keys, bounds, measure, step)
    p0 = np.array([_get(start, k) for k in keys])
    ulo, uhi = prob.to_u(prob.lo), prob.to_u(prob.hi)

    def solve(u0):
        u0 = np.clip(u0, ulo, uhi)
        res = least_squares(prob.residual, u0, jac=prob.jacobian, bounds=(ulo, uhi), method="trf",
                            x_scale=1.0, xtol=tol, ftol=tol, gtol=tol, max_nfev=100)
        return res

    noise = _noise(data)
    m, n = len(prob.target), len(keys)
    results = []
    failed = 0
    try:
        results.append(solve(prob.to_u(p0)))
        if starts is None:
            starts = 4 if _poor(results[0].fun, noise) else 0
        if starts:
            sampler = qmc.Halton(d=n, scramble=True, seed=seed)
            for z in sampler.random(starts):
                try:
                    results.append(solve(ulo + z * (uhi - ulo)))
                except SimulationError:
                    # A start far from the data may reach parameters without a stable orbit at some
                    # measured frequency: that start is dropped, the others stand.
                    failed += 1
    except KeyboardInterrupt:
        raise Interrupted(_interrupted_fit(prob, data, keys, p0, measure, noise, len(results) + 1, t0)) from None
    best = min(results, key=lambda r: r.cost)
    u = best.x
    prob.residual(u)
    r = prob._last[1]
    J = prob.jacobian(u)
    s2 = float(r @ r) / max(m - n, 1)
    warnings = []
    try:
        cov_u = s2 * np.linalg.inv(J.T @ J)
        if not np.all(np.isfinite(cov_u)) or np.any(np.diag(cov_u) < 0):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:
        cov_u = np.full((n, n), np.nan)
        warnings.append(f"the data cannot determine {', '.join(keys)} together: J^T J is singular at the optimum")
    se_u = np.sqrt(np.diag(cov_u))
    corr = cov_u / np.outer(se_u, se_u)
    values = np.clip(prob.to_p(u), prob.lo, prob.hi)
    se = prob.dp_du(u) * se_u
    q = float(student_t.ppf(0.975, max(m - n, 1)))
    for i in range(n):
        for j in range(i + 1, n):
            if abs(corr[i, j]) > CORRELATED:
                warnings.append(f"{keys[i]} and {keys[j]} are correlated {corr[i, j]:+.3f}: the data cannot "
                                "separate them (fix one of them: leave it out of the fitted keys)")
    if any(k in keys for k in ("panels.slack", "panels.k3", "panels.stiffness")):
        params = prob.params(u)
        B2max = float(np.max(data.B2))
        if B2max < params.panels.slack:
            warnings.append(f"no measured B2 exceeds the fitted slack ({B2max * 1e3:.3g} mm < "
                            f"e = {params.panels.slack * 1e3:.3g} mm): panels.slack and the panel stiffness "
                            "are unidentifiable (the panels never pull)")
    for k in range(n):
        if np.isclose(u[k], ulo[k], rtol=0, atol=1e-6) or np.isclose(u[k], uhi[k], rtol=0, atol=1e-6):
            warnings.append(f"{keys[k]} = {values[k]:.4g} ended at its bound "
                            f"[{prob.lo[k]:g}, {prob.hi[k]:g}]: widen its bounds")
    # Distinct minima: parameters more than 3 standard errors apart (in u).
    minima = []
    for res in sorted(results, key=lambda r: r.cost):
        if not any(np.all(np.abs(res.x - o) <= 3 * np.where(np.isfinite(se_u), se_u, 0) + 1e-9) for o in minima):
            minima.append(res.x)
    s = math.sqrt(s2)
    if failed:
        warnings.append(f"{failed} of {starts} spread start(s) reached parameters without a stable orbit at a "
                        "measured frequency and were dropped")
    if _poor(r, noise):
        warnings.append(f"the residual (robust scale {_robust(r) * 1e3:.3g} mm) is {_robust(r) / noise:.1f} times "
                        f"the noise of the data ({noise * 1e3:.3g} mm): a local minimum, or the model does not "
                        "describe the data")
    B1f, B2f, _, jump = model_amplitudes(prob.params(u), data, measure)
    return FitResult(keys=tuple(keys), values=values, stderr=se, ci_low=values - q * se, ci_high=values + q * se,
                     start=p0, lower=prob.lo, upper=prob.hi, correlation=corr, params=prob.params(u), data=data,
                     B1_fit=B1f, B2_fit=B2f, jump=jump, measure=measure, rms=s, noise=noise,
                     minima=len(minima), starts=len(results), evaluations=prob.evaluations,
                     seconds=time.perf_counter() - t0, warnings=tuple(warnings))
