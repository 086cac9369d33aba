"""Newmark-beta time marching of any screen, vectorised over many frequencies at once.

This is the paper's time-marching method (average acceleration, gamma = 1/2, beta = 1/4) and the
project's second time integration, independent of MuJoCo. Each lane is one excitation frequency
with its own time step (a whole number of steps per period). The one-sided panels act through the
screen's dead zones (:attr:`vffs_mj.screens.Screen.zones`): each step's implicit equation

    (4/dt^2 M + 2/dt C + K + sum_z k_z(s_z) h_z h_z^T) q = r + sum_z k_z(s_z) s_z e_z h_z,

s_z in {-1, 0, +1} the zone's state (beyond -e, slack, beyond +e) and k_z(s_z) its stiffness on that
side, is solved by Newton's method on the states: from the states of the previous step, solve,
take the states of the solution, until they repeat. The force is piecewise linear, so the
solution then solves the step exactly (no tolerance). The loop over lanes and steps is compiled
with numba (:mod:`vffs_mj.exact.kernel`'s ``jit``), the small systems solved by Gaussian
elimination with partial pivoting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError, SimulationError
from ..exact.kernel import jit
from ..progress import Progress
from ..results import Curve
from ..screens import as_screen
from .shooting import DifferenceMap, shoot_or_march, stepped_sweep
from .warm import exact_amplitudes, followed_orbits, label_by_exact, refiner, solve_directions, warm_sweep
from .steady import PointResult, SteadyState, march_to_steady, points_to_curve

__all__ = ["NewmarkSettings", "NewmarkPeriodMap", "newmark_steady", "newmark_sweep", "harmonic_state",
           "branch_states", "integrate", "system_arrays"]


@dataclass(frozen=True)
class NewmarkSettings:
    """Parameters of the Newmark-beta integration.

    Parameters
    ----------
    steps_per_period : int
        Fewest steps per excitation period (a power of two; lanes are grouped by their count).
    dt_max : float
        Largest time step [s]; only the transients need it, see Notes.
    steady : SteadyState
        The same steady-state contract as the engine sweeps.
    steps_per_mode_period : int
        Fewest steps per period of the screen's fastest mode (the panels stretched), at the
        frequencies where the panels can pull; see Notes.

    Notes
    -----
    The average-acceleration rule is the trapezoidal rule: unconditionally stable, no numerical
    damping, and for a linear system its steady state at w is the exact one at the warped
    frequency (2/dt) tan(w dt/2), a relative shift of (w dt)^2/12 = 5e-5 at 256 steps a period,
    whatever the natural frequencies. But a stiff screen's fastest mode (k3 = 1e9 N/m: 2029
    rad/s), which the panels' kinks excite every period, is then off by its own period error
    (w_max dt)^2/12: measured at k3 = 1e9 N/m against 8192 steps a period, 256 steps give
    6.0e-3 at 120 rad/s, 1024 steps 1.1e-4. So the step also keeps ``steps_per_mode_period``
    steps in a period of the fastest mode (32, rounded up to a power of two: 1024 steps at
    120 rad/s), at the frequencies where the panels can pull (elsewhere the steady state is
    linear). ``dt_max`` only keeps slow points from taking huge steps through their transients.
    """

    steps_per_period: int = 256
    dt_max: float = 0.02
    steady: SteadyState = SteadyState()
    steps_per_mode_period: int = 32

    def steps_for(self, omega: float, omega_max: float = 0.0) -> int:
        """Steps per excitation period at ``omega`` [rad/s] (a power of two), for a model whose
        fastest mode is ``omega_max`` [rad/s] (:func:`~vffs_mj.mj.model.highest_natural_frequency`)."""
        dt = self.dt_max
        if omega_max > 0:
            dt = min(dt, 2 * math.pi / (self.steps_per_mode_period * omega_max))
        need = max(self.steps_per_period, math.ceil(2 * math.pi / omega / dt - 1e-9))
        return 1 << (need - 1).bit_length()


def system_arrays(screen):
    """The arrays the compiled step works on: M, C, K (with the zones of zero slack, which always pull,
    as linear springs), the dead zones' rows, stiffnesses beyond +e and -e and slacks, the forcing
    and the constant force."""
    z = screen.zones
    K = screen.K.copy()
    keep = []
    for i in range(z.count):
        if z.slack[i] == 0.0:
            if z.above[i] != z.below[i]:
                raise ParamError(f"dead zone {i + 1} has no slack and different stiffnesses on its two sides: "
                                 "give it a slack > 0")
            K = K + z.above[i] * np.outer(z.rows[i], z.rows[i])
        else:
            keep.append(i)
    keep = np.array(keep, dtype=int)
    return (np.ascontiguousarray(screen.M, dtype=float), np.ascontiguousarray(screen.C, dtype=float),
            np.ascontiguousarray(K, dtype=float), np.ascontiguousarray(z.rows[keep].reshape(len(keep), screen.m)),
            np.ascontiguousarray(z.above[keep]), np.ascontiguousarray(z.below[keep]),
            np.ascontiguousarray(z.slack[keep]), np.ascontiguousarray(screen.forcing, dtype=float),
            np.ascontiguousarray(screen.weight, dtype=float))


@jit
def _solve_small(A, b):
    """x of A x = b by Gaussian elimination with partial pivoting (A, b overwritten)."""
    m = b.shape[0]
    for c in range(m):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        if p != c:
            for k in range(m):
                A[c, k], A[p, k] = A[p, k], A[c, k]
            b[c], b[p] = b[p], b[c]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, m):
            f = A[r, c] * inv
            if f != 0.0:
                for k in range(c, m):
                    A[r, k] -= f * A[c, k]
                b[r] -= f * b[c]
    x = np.empty(m)
    for r in range(m - 1, -1, -1):
        acc = b[r]
        for k in range(r + 1, m):
            acc -= A[r, k] * x[k]
        x[r] = acc / A[r, r]
    return x


@jit
def _zone_states(rows, e, q, out):
    for z in range(rows.shape[0]):
        s = 0.0
        for j in range(q.shape[0]):
            s += rows[z, j] * q[j]
        out[z] = 1 if s > e[z] else (-1 if s < -e[z] else 0)


@jit
def _lanes(M, C, K, rows, above, below, e, forcing, weight, omegas, state, n, periods):
    """Newmark-beta (beta = 1/4, gamma = 1/2) of every lane for ``periods`` periods of ``n`` steps from
    ``state`` (L, 2m) at phase 0: (the states after each step (L, 2m, n periods), the final states,
    the lanes whose step did not settle its zones' states)."""
    L = omegas.shape[0]
    m = M.shape[0]
    Z = rows.shape[0]
    nstep = n * periods
    out = np.empty((L, 2 * m, nstep))
    final = np.empty((L, 2 * m))
    unsettled = np.zeros(L, dtype=np.bool_)
    states = np.zeros(Z, dtype=np.int64)
    trial = np.zeros(Z, dtype=np.int64)
    A = np.empty((m, m))
    rhs = np.empty(m)
    sin_phase = np.empty(n)
    for j in range(n):
        sin_phase[j] = math.sin(2 * math.pi * (j + 1) / n)
    for lane in range(L):
        w = omegas[lane]
        dt = 2 * math.pi / w / n
        a0 = 4.0 / (dt * dt)
        a1 = 2.0 / dt
        q = state[lane, :m].copy()
        v = state[lane, m:].copy()
        # the acceleration at phase 0: M a = g - C v - K q - sum_z h_z F_z(h_z . q)
        _zone_states(rows, e, q, states)
        for i in range(m):
            acc = weight[i]
            for k in range(m):
                acc -= C[i, k] * v[k] + K[i, k] * q[k]
            rhs[i] = acc
        for z in range(Z):
            s = 0.0
            for k in range(m):
                s += rows[z, k] * q[k]
            f = above[z] * (s - e[z]) if states[z] > 0 else (below[z] * (s + e[z]) if states[z] < 0 else 0.0)
            for i in range(m):
                rhs[i] -= rows[z, i] * f
        for i in range(m):
            for k in range(m):
                A[i, k] = M[i, k]
        a = _solve_small(A, rhs.copy())
        w2 = w * w
        for step in range(nstep):
            j = step % n
            # r = f + g + M (a0 q + 2 a1 v + a) + C (a1 q + v)
            for i in range(m):
                acc = forcing[i] * w2 * sin_phase[j] + weight[i]
                for k in range(m):
                    acc += M[i, k] * (a0 * q[k] + 2 * a1 * v[k] + a[k]) + C[i, k] * (a1 * q[k] + v[k])
                rhs[i] = acc
            settled = False
            qn = q.copy()
            for it in range(60):
                for i in range(m):
                    for k in range(m):
                        A[i, k] = a0 * M[i, k] + a1 * C[i, k] + K[i, k]
                b = rhs.copy()
                for z in range(Z):
                    sz = states[z]
                    if sz != 0:
                        kz = above[z] if sz > 0 else below[z]
                        for i in range(m):
                            b[i] += kz * sz * e[z] * rows[z, i]
                            for k in range(m):
                                A[i, k] += kz * rows[z, i] * rows[z, k]
                qn = _solve_small(A, b)
                _zone_states(rows, e, qn, trial)
                same = True
                for z in range(Z):
                    if trial[z] != states[z]:
                        same = False
                        states[z] = trial[z]
                if same:
                    settled = True
                    break
            if not settled:
                unsettled[lane] = True
            for k in range(m):
                a_new = a0 * (qn[k] - q[k]) - 2 * a1 * v[k] - a[k]
                v[k] = a1 * (qn[k] - q[k]) - v[k]
                a[k] = a_new
                q[k] = qn[k]
                out[lane, k, step] = q[k]
                out[lane, m + k, step] = v[k]
        for k in range(m):
            final[lane, k] = q[k]
            final[lane, m + k] = v[k]
    return out, final, unsettled


def integrate(params, omega, state, n: int, periods: int):
    """Integrate ``periods`` periods of ``n`` steps for every lane.

    Parameters
    ----------
    params : Params or Screen
        The screen.
    omega : ndarray (L,)
        Frequencies [rad/s].
    state : ndarray (L, 2m)
        (q, q') at the start of a period (exciter phase 0).
    n, periods : int

    Returns
    -------
    x : ndarray (L, 2m, n * periods)
        The states after each step.
    state : ndarray (L, 2m)
        The final states.

    Raises
    ------
    SimulationError
        Where the integration is no longer finite, or a step's zones' states do not settle.
    """
    screen = as_screen(params)
    w = np.ascontiguousarray(np.asarray(omega, dtype=float))
    y = np.ascontiguousarray(np.asarray(state, dtype=float).reshape(len(w), 2 * screen.m))
    out, final, unsettled = _lanes(*system_arrays(screen), w, y, int(n), int(periods))
    if not np.all(np.isfinite(final)):
        bad = w[~np.all(np.isfinite(final), axis=1)][0]
        raise SimulationError(f"Newmark-beta diverged at w = {bad:.3f} rad/s")
    if np.any(unsettled):
        raise SimulationError(f"Newmark-beta: a step's panel states did not settle at w = {w[unsettled][0]:.3f} rad/s")
    return out, final


MAX_LANES = 512
"""Most frequencies Newmark-beta integrates at once (memory: ~25 kB a lane a chunk)."""


def step_counts(screen, settings: NewmarkSettings):
    """``steps(w)``: Newmark's steps a period at w for ``screen`` (the fastest mode with the panels
    stretched bounds the step where they can pull, see :class:`NewmarkSettings`)."""
    fastest, pull_from = screen.highest_natural_frequency(), screen.first_pull_frequency()

    def steps(w):
        return settings.steps_for(float(w), fastest if w >= pull_from else 0.0)

    return steps


def grazing_slack(screen) -> float:
    """The slack the accuracy checks hold B2 against for grazing (the smallest dead zone's; 0 without)."""
    z = screen.zones
    return float(np.min(z.slack)) if z.count else 0.0


def newmark_steady(params, omega, state0=None, settings: NewmarkSettings | None = None):
    """Steady state at every frequency of ``omega`` from ``state0`` (default: rest), vectorised.

    Returns
    -------
    results : list of PointResult
    final : ndarray (L, 2m)
        The state at the end of each lane (a whole number of periods).
    """
    settings = settings or NewmarkSettings()
    screen = as_screen(params)
    omega = np.asarray(omega, dtype=float)
    L = len(omega)
    size = 2 * screen.m
    final = np.zeros((L, size)) if state0 is None else np.array(state0, dtype=float).reshape(L, size)
    results: list[PointResult | None] = [None] * L
    steps = step_counts(screen, settings)
    counts = np.array([steps(w) for w in omega])
    groups = [np.nonzero(counts == n)[0] for n in np.unique(counts)]
    # Bounded batches of lanes: the samples of a chunk are (lanes, 2m, chunk x n) floats.
    batches = [g[i:i + MAX_LANES] for g in groups for i in range(0, len(g), MAX_LANES)]
    pair = (screen.main, screen.relative)
    for lanes in batches:
        n = counts[lanes[0]]

        def advance(active, periods, lanes=lanes, n=int(n)):
            x, final[lanes[active]] = integrate(screen, omega[lanes[active]], final[lanes[active]], n, periods)
            return x

        for k, r in zip(lanes, march_to_steady(advance, omega[lanes], int(n), settings.steady, pair=pair)):
            results[k] = r
    return results, final


def harmonic_state(omega, B1, B2, beta1, beta2) -> np.ndarray:
    """(x1, x2, v1, v2) at exciter phase 0 of x = B sin(w t - beta): a state on an analytic branch."""
    omega = np.asarray(omega, dtype=float)
    return np.stack([-B1 * np.sin(beta1), -B2 * np.sin(beta2),
                     omega * B1 * np.cos(beta1), omega * B2 * np.cos(beta2)], axis=-1)


def _weighted(states, w, m):
    """States (L, 2m) in (q, q'/w)."""
    return np.concatenate([states[:, :m], states[:, m:] / w], axis=1)


def _sweep_rounds(params, grid, settings):
    """A stepped sweep over ``grid`` (in order), computed by rounds that run every point at once.

    Round 0 starts every point from rest; round r starts point i from the final state of point
    i-1 of round r-1 (point 0 from rest). The rounds stop when no start state changes, which is
    then the stepped sweep exactly: each point starts from its predecessor's steady state. Only
    the points whose start state changed are run again.
    """
    screen = as_screen(params)
    L, m = len(grid), screen.m
    results, final = newmark_steady(screen, grid, None, settings)
    start = np.zeros((L, 2 * m))
    for _ in range(L):
        new_start = np.zeros((L, 2 * m))
        new_start[1:] = final[:-1]
        # Distance of start states in (x, v / w); a branch change moves it by tens of per cent,
        # the steady-state tolerance by ~1e-4.
        w = grid[:, None]
        a, b = _weighted(new_start, w, m), _weighted(start, w, m)
        size = np.maximum(np.linalg.norm(a, axis=1), 1e-12)
        changed = np.nonzero(np.linalg.norm(a - b, axis=1) > 1e-2 * size)[0]
        if not len(changed):
            break
        start = new_start
        res, fin = newmark_steady(screen, grid[changed], start[changed], settings)
        for k, i in enumerate(changed):
            results[i] = res[k]
            final[i] = fin[k]
    return results


class NewmarkPeriodMap(DifferenceMap):
    """The period map of the Newmark-beta integration at one frequency (the perturbed states are
    lanes of one :func:`integrate` call); see :class:`vffs_mj.marching.shooting.DifferenceMap`."""

    def integrate(self, rows, nstep: int):
        if nstep % self.n:
            raise ValueError("the Newmark period map integrates whole periods")
        rows = np.atleast_2d(np.asarray(rows, dtype=float))
        self.periods_run += len(rows) * nstep / self.n
        return integrate(self.screen, np.full(len(rows), self.omega), rows, self.n, nstep // self.n)


def _sweep_shooting(params, grid, settings):
    """A stepped sweep over ``grid`` (in order), each point shot from a secant predictor and
    time-marched from the previous state where no stable orbit is found
    (:func:`vffs_mj.marching.shooting.stepped_sweep`, as the MuJoCo sweeps' with ``shooting``)."""
    screen = as_screen(params)
    steps = step_counts(screen, settings)  # the same step as the transient points

    def march(w, state):
        (r,), final = newmark_steady(screen, [w], state[None], settings)
        return r, final[0]

    def shoot(w, state, predictor, jacobian, fresh):
        pmap = NewmarkPeriodMap(screen, w, steps(w))
        return shoot_or_march(pmap, state if predictor is None else predictor, jacobian, fresh, settings.steady,
                              lambda: march(w, state))

    return stepped_sweep(grid, np.zeros(2 * screen.m), march, shoot)


def _sweeps_newton(params, orders, settings):
    """Stepped sweeps over each of ``orders`` started from the exact orbits (:mod:`vffs_mj.marching.warm`):
    every direction's points on the followed exact branches solved at once, lanes of one
    :func:`integrate` call for each count of steps a period; the rest shot or marched in order."""
    screen = as_screen(params)
    steps = step_counts(screen, settings)
    size = 2 * screen.m

    def evaluate(indices, states):
        grid = evaluate.omegas
        indices = np.asarray(list(indices), dtype=int)
        ns = np.array([evaluate.factor * steps(float(grid[i])) for i in indices])
        x, ends = [None] * len(indices), np.empty((len(indices), size))
        for n in np.unique(ns):
            rows = np.nonzero(ns == n)[0]
            xs, fin = integrate(screen, grid[indices[rows]], states[rows], int(n), 1)
            for r, xr, fr in zip(rows, xs, fin):
                x[r], ends[r] = xr, fr
        return x, ends

    evaluate.factor = 1
    evaluate.pair = (screen.main, screen.relative)

    refine = refiner(lambda w, n: NewmarkPeriodMap(screen, w, n))

    def sequential(w, state):
        pmap = NewmarkPeriodMap(screen, w, steps(w))

        def march():
            (r,), final = newmark_steady(screen, [w], state[None], settings)
            return r, final[0]

        r, state, _, _ = shoot_or_march(pmap, state, None, True, settings.steady, march)
        return r, state

    starts = [followed_orbits(screen, order) for order in orders]
    solved = solve_directions(orders, starts, evaluate)

    def same(y):
        return np.asarray(y, dtype=float)

    return [warm_sweep(order, st, sv, steps, settings.steady, sequential, same, same, np.zeros(size), refine=refine,
                       slack=grazing_slack(screen), exact=exact_amplitudes(screen), evaluate=evaluate,
                       pair=evaluate.pair)
            for order, st, sv in zip(orders, starts, solved)]


def newmark_sweep(params, omega, directions=("up", "down"), settings: NewmarkSettings | None = None,
                  progress: bool = False, steady: str = "transient") -> list[Curve]:
    """Up and down stepped-sine sweeps with Newmark-beta (same contract as the MuJoCo sweeps).

    ``steady="shooting"``: each point by shooting, as the MuJoCo sweeps' (``sweep_direction``);
    ``steady="newton"``: the points on the exact branch each direction follows by Newton from the
    exact orbits, every direction at once (:mod:`vffs_mj.marching.warm`), the rest by shooting.

    Parameters
    ----------
    params : Params or Screen
        The screen and its panels; its equations are integrated directly (no MuJoCo model).
    omega : array_like
        Grid [rad/s]; swept in increasing order for ``up`` and decreasing for ``down``.
    directions : sequence of {"up", "down"}
        The sweep directions, one curve each.
    settings : NewmarkSettings, optional
        Time steps and the steady-state test; default ``NewmarkSettings()``.
    progress : bool
        Progress bar on stderr (shown only when stderr is a terminal).
    steady : {"transient", "shooting", "newton"}
        How each point reaches its steady state: marched on from the previous point, shooting,
        or Newton from the exact orbits (see above).

    Returns
    -------
    list of Curve
        One per direction (``method="newmark"``), rows in sweep order; ``B1``/``B2`` are half
        peak-to-peak, each point labelled by its accuracy against the exact orbit.

    Raises
    ------
    ParamError
        For an unknown ``steady``.

    Notes
    -----
    The average-acceleration Newmark-beta rule (the trapezoidal rule, unconditionally stable, no
    numerical damping) applied to the screen's equations (eq. 9-10 for the paper's); see
    :class:`NewmarkSettings` for its time steps.

    Examples
    --------
    >>> import numpy as np
    >>> import vffs_mj as vf
    >>> up, down = vf.newmark_sweep(vf.Params.preset("paper"), np.linspace(60.0, 130.0, 36))
    """
    if steady not in ("transient", "shooting", "newton"):
        raise ParamError(f"steady '{steady}': allowed: transient, shooting, newton")
    settings = settings or NewmarkSettings()
    grid = np.sort(np.asarray(omega, dtype=float))
    bar = Progress(total=len(grid) * len(directions), label="newmark sweep", enabled=progress)
    curves = []
    warm = dict(zip(directions, _sweeps_newton(params, [grid if d == "up" else grid[::-1] for d in directions],
                                               settings))) if steady == "newton" else {}
    for d in directions:
        order = grid if d == "up" else grid[::-1]
        if steady == "newton":
            pts = warm[d]
        else:
            pts = (_sweep_shooting if steady == "shooting" else _sweep_rounds)(params, order, settings)
            pts = label_by_exact(pts, as_screen(params))  # their accuracy against the exact orbits
        curves.append(points_to_curve(pts, d, method="newmark", screen=as_screen(params)))
        bar.advance(len(grid))
    bar.close()
    return curves


def branch_states(params, omega: float) -> np.ndarray:
    """The states at phase 0 of every stable exact periodic orbit at ``omega`` (rows sorted by B2), to
    start a run on a branch (:func:`vffs_mj.exact.continuation.solutions_at`)."""
    from ..exact.continuation import solutions_at

    screen = as_screen(params)
    orbits = [o for o in solutions_at(screen, [float(omega)]).orbits[0] if o.stable]
    return np.array([o.state0 for o in orbits]).reshape(len(orbits), 2 * screen.m)
