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

import numpy as np

from ..checks import integer, positive
from ..errors import Interrupted, ParamError, SimulationError
from ..params import Params
from .measured import MeasuredCurve, as_measured, read_measured, _steady_rows  # noqa: F401  (this module's former contents)
from .model import FIT_KEYS, MEASURES, _get, check_keys, model_amplitudes  # noqa: F401
from .result import FIT_COLUMNS, FIT_PARAM_COLUMNS, FitResult  # noqa: F401

__all__ = ["FIT_KEYS", "MEASURES", "CORRELATED", "POOR_FIT", "MeasuredCurve", "FitResult", "read_measured", "parse_bounds", "complete_bounds",
           "model_amplitudes", "fit", "check_keys", "FIT_COLUMNS", "FIT_PARAM_COLUMNS"]

CORRELATED = 0.99
"""|Correlation| above which two fitted parameters are reported as not separable by the data. The
standard errors already include the correlation; above 0.99 the pair is nearly degenerate (the
data fix one combination of the two, and the errors hinge on a nearly singular J^T J)."""

POOR_FIT = 3.0
"""Residual s above this many times the noise estimated from the data: restart from spread points."""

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
    """Bounds of every fitted key: those ``given`` ({key: (min, max)} [SI]), the rest the range the key
    allows where it is bounded (a planar angle, a planar position: :meth:`Params.allowed_range`),
    else a factor of 10 around the start.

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
        elif start.allowed_range(key) is not None:
            lo, hi = start.allowed_range(key)
        elif p0 > 0:
            lo, hi = p0 / 10.0, p0 * 10.0
        else:
            raise ParamError(f"{key} = {p0:g}: a start of 0 needs bounds for {key} (min, max)")
        bounds[key] = (lo, hi)
    return bounds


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


def fit(data, start: Params, keys, bounds: dict | None = None, measure: str = "pp",
        starts: int | None = None, seed: int = 0, step: float = 1e-6, tol: float = 1e-8) -> FitResult:
    """Fit the parameters ``keys`` of ``start`` to the measured curve ``data`` by nonlinear least squares.

    Parameters
    ----------
    data : MeasuredCurve, str, Path or SweepResult
        Measured points: a :class:`MeasuredCurve`, the path of a CSV (:func:`read_measured`), or
        the :class:`~vffs_mj.results.SweepResult` of a sweep (its rows as ``sweep.csv`` reads).
    start : Params
        Known parameters, and the start of the fitted ones.
    keys : sequence of str
        Parameters to fit, from :func:`~vffs_mj.calibration.model.fit_keys` of ``start`` (:data:`FIT_KEYS`,
        and a planar screen's ``planar.*`` of :data:`~vffs_mj.calibration.model.PLANAR_FIT_KEYS`).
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
        The fitted values with standard errors, 95 % intervals and correlations, the fitted
        curve at the measured points, and warnings about what the data cannot determine.

    Raises
    ------
    ParamError
        For a key that cannot be fitted, bad bounds, an unknown measure, or too few points.
    SimulationError
        When the model has no stable orbit at a measured frequency.
    Interrupted
        On Ctrl-C; ``partial`` is a FitResult of the best parameters so far (``converged=False``).

    Notes
    -----
    The model value of a point is the amplitude of the exact periodic orbit of eq. (9)-(10) on the
    branch a stepped sweep in the point's direction reaches. The fit minimises
    S = sum_i (B1_model - B1_i)^2 + (B2_model - B2_i)^2 with
    :func:`scipy.optimize.least_squares` in scaled unknowns (ln p, or p over its range where the
    lower bound is 0); the covariance is s^2 (J^T J)^-1 with s^2 = S / (2 m - n), the intervals
    from Student's t. A residual above :data:`POOR_FIT` times the noise of the data (from its
    second differences) restarts the fit from spread points. The details are in
    :mod:`vffs_mj.calibration.fitting`.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> start = vf.Params.preset("paper")
    >>> result = vf.fit("measured.csv", start, ["panels.slack", "panels.k3"])  # doctest: +SKIP
    >>> print(result.summary())  # doctest: +SKIP
    """
    from scipy.optimize import least_squares
    from scipy.stats import qmc, t as student_t

    t0 = time.perf_counter()
    data = as_measured(data)
    keys = check_keys(keys, start)
    if measure not in MEASURES:
        raise ParamError(f"measure '{measure}': allowed: {', '.join(MEASURES)}", "measure")
    if starts is not None:
        starts = integer(starts, "starts", 0, 100)
    seed = integer(seed, "seed", 0)
    step = positive(step, "step", "of the scaled unknowns", high=0.1)
    tol = positive(tol, "tol", "relative", high=0.1)
    if tol < 1e-15:
        raise ParamError(f"tol = {tol:g}: must be >= 1e-15 (least squares stops at machine precision)", "tol")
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
        warnings.append(f"the residuals' robust scale (from the median of r^2, as the noise is: "
                        f"{_robust(r) * 1e3:.3g} mm) is {_robust(r) / noise:.1f} times "
                        f"the noise of the data ({noise * 1e3:.3g} mm): a local minimum, or the model does not "
                        "describe the data")
    B1f, B2f, _, jump = model_amplitudes(prob.params(u), data, measure)
    return FitResult(keys=tuple(keys), values=values, stderr=se, ci_low=values - q * se, ci_high=values + q * se,
                     start=p0, lower=prob.lo, upper=prob.hi, correlation=corr, params=prob.params(u), data=data,
                     B1_fit=B1f, B2_fit=B2f, jump=jump, measure=measure, rms=s, noise=noise,
                     minima=len(minima), starts=len(results), evaluations=prob.evaluations,
                     seconds=time.perf_counter() - t0, warnings=tuple(warnings))
