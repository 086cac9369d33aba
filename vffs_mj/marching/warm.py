"""Engine sweeps started from the exact periodic orbits, and the accuracy of engine points next to folds.

A stepped sweep's point is the engine's steady state at w, reached from the previous point's.
Where the exact piecewise-linear model (:mod:`vffs_mj.exact`) knows the branch the sweep follows,
the engine's periodic orbit on that branch can be found without waiting for the previous point:

1. **The followed branch** (:func:`followed_orbits`). The exact curve continued over the grid's
   range (:func:`~vffs_mj.exact.continuation.continue_frequency`, in arclength order) is walked in
   the sweep's direction: a sweep stays on the piece of curve along which w moves its way and the
   orbit is stable; where that piece ends (a fold, or a loss of stability), it jumps to the next
   piece of the curve that reaches the new w. Each grid point gets the exact orbit there (Newton at
   that w from the curve's interpolated state) and its monodromy, or nothing: the points within
   ``window`` of an exact fold or stability change (where the engine's own fold may lie on the
   other side of the point), and those whose exact orbit on the followed branch is unstable.
2. **Newton on the engine's period map** (:func:`newton_points`): from the exact orbit, with the
   exact monodromy as the first Jacobian and Broyden's update after each iteration, every point of
   a direction at once: one batched evaluation an iteration (for MuJoCo, one ``mujoco.rollout``
   call of all the points' states, each with its own model copy at its own time step). A point
   whose secant monodromy has a multiplier above ``SECANT_TRUST`` gets its difference-quotient
   monodromy (forward differences, one more batched call); an unstable engine orbit, or one Newton
   does not converge to, is left to the sequential stepping.
3. **The sweep** (:func:`warm_sweep`): in sweep order, the converged points are measured on one
   period of the engine's own orbit (``steady="newton"``), the others stepped as before from the
   previous point's state (shooting, else time marching).

The result is still the engine's periodic response: the exact solution is only the first guess
and the first Jacobian.

Accuracy (:func:`check_accuracy`). Every converged point with an exact orbit on its branch gets its
relative distance from that orbit (``accuracy_error``: the engine's integration error against the
exact solution of the same equations). Where that distance is above ``EXACT_TOL`` (0.05 %), or
where the response is most sensitive (the largest exact multiplier above ``NEAR_ONE``, or the
panels graze: the orbit's B2 within ``GRAZING_BAND`` of the slack), the point's orbit is computed
again at 2N steps a period (Newton on the engine's map from the point's state) and, unless that
agrees with the point to ``ACCURACY_TOL``, at 4N. A point is ``fine`` within ``EXACT_TOL`` of the
exact orbit; ``refined`` when it has been replaced by the 2N or 4N orbit (two refinements agreeing
to ``ACCURACY_TOL``) and that is within ``EXACT_TOL``; ``coarse`` otherwise, with its distance.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ParamError, SimulationError
from ..exact.periodic import STABILITY_MARGIN, PeriodMap, newton, system_of
from .shooting import SECANT_TRUST
from .steady import PointResult, SteadyState, half_peak_to_peak, measure

__all__ = ["WINDOW", "NEAR_ONE", "GRAZING_BAND", "ACCURACY_TOL", "EXACT_TOL", "Start", "exact_amplitudes",
           "followed_orbits", "newton_points",
           "solve_directions", "warm_sweep", "check_accuracy", "needs_check", "refiner", "label_by_exact"]

WINDOW = 0.3
"""[rad/s] Points this close to an exact fold or stability change are stepped sequentially."""

NEAR_ONE = 0.9
"""Largest exact multiplier above which a point's accuracy is checked."""

GRAZING_BAND = 0.02
"""A point's accuracy is checked where the orbit's largest |x2| lies within this fraction of the slack."""

ACCURACY_TOL = 1e-4
"""Relative agreement of B1, B2 between refinements that makes a point accurate."""

EXACT_TOL = 5e-4
"""Relative distance of B1, B2 from the exact orbit within which an engine point is ``fine`` (0.05 %)."""


@dataclasses.dataclass(frozen=True)
class Start:
    """The exact orbit a point of the warm-started sweep starts from.

    Attributes
    ----------
    state : ndarray (2m,)
        (q, q') at phase 0 [m, m/s].
    monodromy : ndarray (2m, 2m)
    max_multiplier : float
    B2 : float
        Its amplitude of x2 [m].
    B1 : float
        Its amplitude of x1 [m].
    solve : bool
        Whether Newton on the engine's map starts from it (False within ``WINDOW`` of a fold or
        stability change: the point is stepped in order, and the orbit serves its accuracy check).
    """

    state: np.ndarray
    monodromy: np.ndarray
    max_multiplier: float
    B2: float
    solve: bool = True
    B1: float = math.nan


def followed_orbits(params, grid, window: float = WINDOW) -> list:
    """The exact orbit a stepped sweep over ``grid`` (in sweep order) sits on at each point, or None.

    Parameters
    ----------
    params : Params or Screen
    grid : array_like
        Frequencies [rad/s], increasing (up sweep) or decreasing (down sweep).
    window : float
        Points within this distance [rad/s] of an exact fold or stability change get None.

    Returns
    -------
    list of Start or None
        None where the followed branch's orbit is unstable or not found; ``solve`` False within
        ``window`` of an exact fold or stability change (see the module docstring).
    """
    from ..exact.continuation import continue_frequency

    grid = np.asarray(grid, dtype=float)
    if len(grid) == 0:
        return []
    try:
        curve = continue_frequency(params, float(grid.min()), float(grid.max()))
    except SimulationError:
        return [None] * len(grid)
    up = len(grid) < 2 or grid[-1] >= grid[0]
    w, stable, states = curve.omega, np.asarray(curve.stable, bool), curve.state0
    if not up:
        w, stable, states = w[::-1], stable[::-1], states[::-1]
    sign = 1.0 if up else -1.0
    events = np.array([b.omega for b in curve.bifurcations if b.type == "fold" or b.stability_change])
    system = system_of(params)
    out = []
    k = 0
    for wg in grid:
        j = next((i for i in range(k, len(w) - 1) if sign * w[i] <= sign * wg <= sign * w[i + 1]), None)
        if j is None:
            out.append(None)
            continue
        k = j
        if not (stable[j] and stable[j + 1]):
            out.append(None)
            continue
        near = bool(len(events) and np.min(np.abs(events - wg)) < window)
        d = w[j + 1] - w[j]
        f = 0.5 if d == 0 else (wg - w[j]) / d
        guess = states[j] + f * (states[j + 1] - states[j])
        pm = PeriodMap(system, float(wg))
        y, _, _, ok, _ = newton(pm, guess, symmetric=system.symmetric)
        if not ok:
            out.append(None)
            continue
        orbit = pm.orbit(y)
        if not orbit.stable:
            out.append(None)
            continue
        out.append(Start(state=orbit.state0, monodromy=orbit.monodromy, max_multiplier=orbit.max_multiplier,
                         B2=orbit.B2, solve=not near, B1=orbit.B1))
    return out


def newton_points(evaluate, omegas, starts, tol: float = 1e-8, max_iter: int = 8):
    """Newton-Broyden on the engine's period map at every point at once, from the exact orbits.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(indices, states) -> (x, ends)``: one period of the engine from each state (rows)
        at the frequencies ``omegas[indices]``, in one batched call; ``x`` is a list of the state's
        samples of each row (2m, n_i) and ``ends`` the states after the period (k, 2m).
    omegas : array_like
        The points' frequencies [rad/s].
    starts : list of Start or None
        The exact orbit of each point (None: not solved here).
    tol : float
        Relative weighted residual |P(y) - y| (or Newton step, with a residual within 1e3 tol) at
        which a point has converged.
    max_iter : int

    Returns
    -------
    list of (x, y_end, monodromy, periods) or None
        For each point: one period of the engine's orbit (2m, n), the state after it, its monodromy
        (the secant one, or the difference quotient where the secant one has a multiplier above
        SECANT_TRUST) and the periods the point cost; None where Newton did not converge, the
        period's residual is above 1e3 tol or the orbit is unstable.
    """
    omegas = np.asarray(omegas, dtype=float)
    idx = [i for i, s in enumerate(starts) if s is not None and s.solve]
    out = [None] * len(starts)
    if not idx:
        return out
    nstate = len(starts[idx[0]].state)
    I = np.eye(nstate)
    half = nstate // 2
    D = {i: np.concatenate([np.ones(half), np.full(half, 1.0 / omegas[i])]) for i in idx}
    y = {i: np.array(starts[i].state, dtype=float) for i in idx}
    A = {i: starts[i].monodromy - I for i in idx}
    periods = dict.fromkeys(idx, 0)
    try:
        _, ends = evaluate(idx, np.array([y[i] for i in idx]))
    except SimulationError:
        return out
    F = {i: ends[r] - y[i] for r, i in enumerate(idx)}
    for i in idx:
        periods[i] += 1
    active, done = list(idx), []
    for _ in range(max_iter):
        if not active:
            break
        steps = {}
        for i in active:
            try:
                dy = np.linalg.solve(A[i], -F[i])
            except np.linalg.LinAlgError:
                dy = np.full(nstate, np.nan)
            steps[i] = dy
            y[i] = y[i] + dy
        active = [i for i in active if np.all(np.isfinite(y[i]))]
        try:
            x, ends = evaluate(active, np.array([y[i] for i in active]))
        except SimulationError:
            break
        still = []
        for r, i in enumerate(active):
            periods[i] += 1
            dy, Dy = steps[i], D[i] * steps[i]
            F_new = ends[r] - y[i]
            A[i] = A[i] + np.outer(F_new - F[i] - A[i] @ dy, D[i] * Dy) / float(Dy @ Dy)
            F[i] = F_new
            size = max(np.linalg.norm(D[i] * y[i]), 1e-300)
            # converged: the state repeats after a period to tol (the evaluation at it is the
            # measured period), or the step fell below tol and the residual is within 1e3 tol
            res = np.linalg.norm(D[i] * F_new)
            if res <= tol * size or (np.linalg.norm(Dy) <= tol * size and res <= 1e3 * tol * size):
                done.append((i, x[r], ends[r]))
            elif np.linalg.norm(Dy) > tol * size:
                still.append(i)
        active = still
    if not done:
        return out
    # stability: the secant monodromy where it is clearly inside, the difference quotient elsewhere
    check = [(i, xi, yi) for i, xi, yi in done
             if np.abs(np.linalg.eigvals(A[i] + I)).max() > SECANT_TRUST]
    Phi = {i: A[i] + I for i, _, _ in done}
    if check:
        rows, owners, hs = [], [], {}
        for i, _, _ in check:
            norm = max(np.linalg.norm(D[i] * y[i]), 1e-300)
            hs[i] = 1e-4 * norm / D[i]
            rows.append(y[i])
            owners.append(i)
            for j in range(nstate):
                e = np.zeros(nstate)
                e[j] = hs[i][j]
                rows.append(y[i] + e)
                owners.append(i)
        try:
            _, ends = evaluate(owners, np.array(rows))
        except SimulationError:
            return out
        for c, (i, _, _) in enumerate(check):
            base = ends[(nstate + 1) * c]
            Phi[i] = np.column_stack([(ends[(nstate + 1) * c + 1 + j] - base) / hs[i][j] for j in range(nstate)])
            periods[i] += nstate + 1
    for i, xi, yi in done:
        if np.abs(np.linalg.eigvals(Phi[i])).max() < 1.0 - STABILITY_MARGIN:
            out[i] = (xi, yi, Phi[i], periods[i])
    return out


def solve_directions(grids, starts, evaluate) -> list:
    """:func:`newton_points` of several sweeps (directions) in one batch, each orbit solved once.

    A point of the up sweep and one of the down sweep at the same w on the same exact branch (their
    exact orbits equal) have the same engine orbit: it is solved once for both. ``grids`` and
    ``starts`` hold one sequence per sweep; ``evaluate(indices, states)`` works on the
    concatenation of the unique points, whose frequencies are ``evaluate.omegas`` once set here.

    Returns the solved points of each sweep (lists aligned with ``grids``).
    """
    omegas, uniq, where = [], [], []
    at: dict = {}  # w -> indices of the unique points there
    for grid, st in zip(grids, starts):
        pos = []
        for w, s in zip(grid, st):
            k = None
            if s is not None and s.solve:
                w = float(w)
                k = next((j for j in at.get(w, ()) if np.allclose(uniq[j].state, s.state, rtol=1e-9, atol=0)),
                         None)
                if k is None:
                    omegas.append(w)
                    uniq.append(s)
                    k = len(uniq) - 1
                    at.setdefault(w, []).append(k)
            pos.append(k)
        where.append(pos)
    evaluate.omegas = np.array(omegas)
    solved = newton_points(evaluate, omegas, uniq)
    return [[None if k is None else solved[k] for k in pos] for pos in where]


def warm_sweep(grid, starts, solved, steps_for, settings: SteadyState, sequential, to_state, project,
               state0, stop=None, progress=None, out=None, refine=None, slack: float = 0.0, exact=None,
               evaluate=None, pair=(0, 1)) -> list:
    """A stepped sweep over ``grid`` whose points on the followed exact branch are solved at once.

    Parameters
    ----------
    grid : sequence of float
        Frequencies in sweep order [rad/s].
    starts : list of Start or None
        :func:`followed_orbits` of the grid.
    solved : list
        :func:`newton_points` (or :func:`solve_directions`) of the grid's points.
    steps_for : callable
        ``steps_for(w)``: steps a period of the engine at w.
    settings : SteadyState
        How a period is measured.
    sequential : callable
        ``sequential(w, state) -> (PointResult or None, state)``: a point stepped from the previous
        point's engine state (shooting, else time marching).
    to_state, project : callable
        The engine's state from an orbit's (q, q'), and back.
    state0 : ndarray
        The engine's state at rest.
    stop : threading.Event, optional
    progress : Progress, optional
    out : list, optional
        The points are appended here as they finish.
    refine : callable, optional
        ``refine(w, n, y0) -> (B1, B2, x, periods) or None``: the engine's orbit at n steps a period
        from y0, for :func:`check_accuracy` (default: no accuracy check).
    slack : float
        The panels' slack e [m], for the grazing test of :func:`check_accuracy`.
    exact : callable, optional
        ``exact(w, y0)`` of :func:`check_accuracy` (:func:`exact_amplitudes`).
    evaluate : callable, optional
        The batched period of :func:`newton_points` (with an attribute ``factor``, the multiple of
        the steps a period it runs at): the accuracy refinements of all points in a few batches
        instead of ``refine`` one point at a time. The checks run once every point is in ``out``.
    pair : (int, int)
        The state's indices of x1 and x2.

    Returns
    -------
    list of PointResult
    """
    out = [] if out is None else out
    state = state0
    states = []  # (index in out, grid index, the point's orbit state)
    for i, w in enumerate(grid):
        if stop is not None and stop.is_set():
            break
        w = float(w)
        if solved[i] is not None:
            x, y_end, _, periods = solved[i]
            n = steps_for(w)
            result = dataclasses.replace(measure(x, n, w, periods, True, settings, orbit=True, pair=pair),
                                         steady="newton")
            y_point = y_end
            state = to_state(y_end)
        else:
            result, state = sequential(w, state)
            y_point = project(state)
        if result is not None:
            out.append(result)
            states.append((len(out) - 1, i, y_point))
        if progress is not None:
            progress.advance()
    if refine is not None and not (stop is not None and stop.is_set()):
        _check_all(out, states, starts, refine, settings, exact, slack, evaluate, steps_for)
    return out


def _check_all(out, states, starts, refine, settings, exact, slack, evaluate, steps_for) -> None:
    """:func:`check_accuracy` of every converged point, in place; with ``evaluate`` the refinements of
    all the points that need one are batched (2N steps a period for all, then 4N for those 2N did
    not settle), as :func:`newton_points` batches the points."""
    todo = []
    for k, i, y in states:
        point, start = out[k], starts[i]
        if not point.converged or start is None:
            continue
        y = np.asarray(start.state if y is None else y, dtype=float)
        todo.append((k, start, y, _reference(point, start, y, exact)))
    lookup = refine
    if evaluate is not None:
        need = [(k, start, y) for k, start, y, ref in todo
                if _needs_refinement(out[k], start, ref, slack)]
        memo = {}
        for factor in (2, 4):
            batch = [(k, start, y) for k, start, y in need
                     if factor == 2 or _unsettled(out[k], memo.get((k, 2)))]
            if not batch:
                break
            evaluate.factor = factor
            evaluate.omegas = np.array([out[k].omega for k, _, _ in batch])
            from_points = [dataclasses.replace(st, state=y, solve=True) for _, st, y in batch]
            got = newton_points(evaluate, evaluate.omegas, from_points, tol=1e-9)
            evaluate.factor = 1
            for (k, _, _), g in zip(batch, got):
                memo[(k, factor)] = None if g is None else _amplitudes(g, out[k].pair)
        index = {round(out[k].omega, 12): k for k, _, _ in need}

        def lookup(w, n, y0):
            k = index.get(round(w, 12))
            got = memo.get((k, n // steps_for(w))) if k is not None else None
            # a point the batch did not settle (Broyden from the exact monodromy next to a fold):
            # the point's own Newton with difference-quotient Jacobians
            return got if got is not None or refine is None else refine(w, n, y0)
    for k, start, y, ref in todo:
        out[k] = check_accuracy(out[k], start, y, lookup, settings, exact=None, slack=slack, reference=ref)


def _amplitudes(solved, pair=(0, 1)):
    """(B1, B2, x, periods) of a refined orbit from :func:`newton_points`, the seam refined."""
    x, _, _, periods = solved
    amp = half_peak_to_peak(np.tile(np.asarray(x)[list(pair)], 2))
    return float(amp[0]), float(amp[1]), np.asarray(x), periods


def _unsettled(point: PointResult, got, tol: float = None) -> bool:
    """Whether the 2N orbit ``got`` differs from the point by more than the tolerance (4N then needed)."""
    tol = ACCURACY_TOL if tol is None else tol
    if got is None:
        return False
    amp = np.array(got[:2])
    return not np.all(np.abs(amp - np.asarray(point.amplitude)) <= tol * np.abs(amp))


def label_by_exact(points: list, params, exact_tol: float = EXACT_TOL) -> list:
    """The accuracy of stepped points that have none (``--steady transient`` or ``shooting``): each
    converged point's distance from the stable exact orbit nearest to it in B2 at its frequency
    (every orbit :func:`~vffs_mj.exact.continuation.solutions_at` finds there), ``fine`` within
    ``exact_tol``, else ``coarse``. No refinement: these points keep their values.

    Returns the list of points, labelled (the others as they were).
    """
    from ..exact.continuation import solutions_at

    todo = [p for p in points if p.converged and p.accuracy == ""]
    if not todo:
        return list(points)
    omegas = np.unique([p.omega for p in todo])
    try:
        sol = solutions_at(params, omegas)
    except (SimulationError, ParamError):
        return list(points)
    where = {float(w): j for j, w in enumerate(sol.omega)}
    out = []
    for p in points:
        j = where.get(float(p.omega)) if (p.converged and p.accuracy == "") else None
        stable = [o for o in sol.orbits[j] if o.stable] if j is not None else []
        if stable:
            o = min(stable, key=lambda o: abs(o.B2 - p.amplitude[1]))
            d = max(abs(p.amplitude[0] - o.B1) / o.B1, abs(p.amplitude[1] - o.B2) / o.B2)
            p = dataclasses.replace(p, accuracy="fine" if d <= exact_tol else "coarse", accuracy_error=float(d))
        out.append(p)
    return out


def refiner(make_map):
    """``refine(w, n, y0)`` of :func:`check_accuracy` for an engine: Newton from y0 on its period map at
    n steps a period (``make_map(w, n)``, a :class:`~vffs_mj.marching.shooting.DifferenceMap`), then
    (B1, B2) of one period (measured repeated, the seam refined, as ``measure(orbit=True)``), the
    period's samples and the periods it cost; None where Newton does not converge."""

    def refine(w, n, y0):
        pmap = make_map(w, n)
        try:
            y, _, _, ok, _ = newton(pmap, y0, tol=1e-9, max_iter=8)
            if not ok:
                return None
            x, _ = pmap.integrate(y[None], n)
        except (SimulationError, np.linalg.LinAlgError):
            return None
        amp = half_peak_to_peak(np.tile(x[0][list(pmap.pair)], 2))
        return float(amp[0]), float(amp[1]), x[0], int(math.ceil(pmap.periods_run))

    return refine


def exact_amplitudes(params):
    """``exact(w, y0)`` of :func:`check_accuracy`: (B1, B2) of the exact orbit Newton finds from y0 at w
    (the engine point's own state: the exact orbit on the engine point's branch), or None."""
    system = system_of(params)

    def exact(w, y0):
        pm = PeriodMap(system, float(w))
        y, _, _, ok, _ = newton(pm, y0)
        if not ok:
            return None
        o = pm.orbit(y)
        return np.array([o.B1, o.B2])

    return exact


def needs_check(start: Start, slack: float) -> bool:
    """Whether a point next to this exact orbit has its accuracy checked: the largest multiplier above
    NEAR_ONE, or the orbit's largest |x2| within GRAZING_BAND of the slack."""
    grazing = slack > 0 and abs(start.B2 - slack) <= GRAZING_BAND * slack
    return start.max_multiplier > NEAR_ONE or grazing


def _reference(point: PointResult, start: Start, y, exact):
    """(B1, B2) of the exact orbit a point is held to, or None."""
    if point.steady == "newton" and math.isfinite(start.B1):
        return np.array([start.B1, start.B2])  # Newton started from it: the exact orbit of the point's branch
    return exact(point.omega, y) if exact is not None else None


def _needs_refinement(point: PointResult, start: Start, ref, slack, exact_tol: float = EXACT_TOL) -> bool:
    """Next to a fold or grazing, or further than ``exact_tol`` from the exact orbit."""
    if needs_check(start, slack if slack is not None else 0.0):
        return True
    if ref is None:
        return False
    return float(np.max(np.abs(np.asarray(point.amplitude) - ref) / np.abs(ref))) > exact_tol


def check_accuracy(point: PointResult, start: Start, y0, refine, settings: SteadyState, exact=None,
                   tol: float = ACCURACY_TOL, exact_tol: float = EXACT_TOL, slack: float | None = None,
                   reference=None) -> PointResult:
    """The point's accuracy: its distance from the exact orbit, refining the engine's step (N -> 2N -> 4N)
    next to a fold or grazing, or where that distance is above ``exact_tol``.

    Parameters
    ----------
    point : PointResult
        A converged point at N steps a period.
    start : Start
        The exact orbit of the branch the sweep follows there (its multipliers and amplitude say
        whether the point lies next to a fold or grazing).
    y0 : ndarray (2m,) or None
        The point's orbit state (default: the exact one).
    refine : callable
        ``refine(w, n, y0) -> (B1, B2, x, periods) or None``: the engine's orbit at n steps a period.
    settings : SteadyState
    exact : callable, optional
        ``exact(w, y0) -> (B1, B2) or None``: the exact orbit through the nearest fixed point of the
        exact map from y0 (default: ``start``'s amplitudes are not enough, so the point is only refined).
    tol : float
        Relative agreement of B1, B2 between two refinements.
    exact_tol : float
        Relative distance of B1, B2 from the exact orbit below which a point is accurate.
    slack : float, optional
        The panels' slack e [m] for the grazing test (None: the multipliers only).
    reference : ndarray (2,), optional
        The exact orbit's (B1, B2) when the caller has it (then ``exact`` is not called).

    Returns
    -------
    PointResult
        ``accuracy`` ``fine`` (within ``exact_tol`` of the exact orbit; or, without ``exact``, the
        2N orbit within ``tol`` of the point), ``refined`` (the point is now the orbit at 2N or 4N
        steps, the two refinements agreeing to ``tol``) or ``coarse`` (neither); ``accuracy_error``
        its relative distance from the exact orbit where known, else the difference from the
        finest refinement.
    """
    y = np.asarray(start.state if y0 is None else y0, dtype=float)
    ref = _reference(point, start, y, exact) if reference is None else reference

    def distance(amp):
        if ref is None:
            return math.nan
        return float(np.max(np.abs(np.asarray(amp) - ref) / np.abs(ref)))

    base = np.asarray(point.amplitude, dtype=float)
    err = distance(base)
    if not _needs_refinement(point, start, ref, slack, exact_tol):
        return point if ref is None else dataclasses.replace(point, accuracy="fine", accuracy_error=err)
    n = int(round(2 * math.pi / point.omega / point.dt))
    finer = []
    for factor in (2, 4):
        got = refine(point.omega, factor * n, y)
        if got is None:
            break
        B1, B2, x, _ = got
        finer.append((np.array([B1, B2]), x, factor * n))
        before = finer[-2][0] if len(finer) == 2 else base
        if np.all(np.abs(finer[-1][0] - before) <= tol * np.abs(finer[-1][0])):
            break
    if not finer:  # no refinement to be had: the distance from the exact orbit decides, where known
        label = "fine" if ref is not None and not (err > exact_tol) else "coarse"
        return dataclasses.replace(point, accuracy=label, accuracy_error=err)
    best_amp, best_x, best_n = finer[-1]
    step_diff = float(np.max(np.abs(base - best_amp) / np.abs(best_amp)))
    if len(finer) == 1 and step_diff <= tol and not (err > exact_tol):
        return dataclasses.replace(point, accuracy="fine",
                                   accuracy_error=err if ref is not None else step_diff)
    agreed = len(finer) == 2 and np.all(np.abs(finer[1][0] - finer[0][0]) <= tol * np.abs(finer[1][0]))
    if agreed or (len(finer) == 1 and step_diff <= tol):
        r = measure(best_x, best_n, point.omega, point.periods, True, settings, orbit=True, pair=point.pair)
        e_best = distance(best_amp)
        label = "refined" if not (e_best > exact_tol) else "coarse"
        return dataclasses.replace(r, steady=point.steady, accuracy=label, response=point.response,
                                   accuracy_error=e_best if ref is not None else
                                   float(np.max(np.abs(finer[0][0] - best_amp) / np.abs(best_amp))))
    return dataclasses.replace(point, accuracy="coarse", accuracy_error=err if ref is not None else step_diff)
