"""Newmark-beta time marching of eq. (9)-(10), vectorised over many frequencies at once.

This is the paper's time-marching method (average acceleration, gamma = 1/2, beta = 1/4) and the
project's second time integration, independent of MuJoCo. Each lane of the arrays is one
excitation frequency with its own time step (a whole number of steps per period); the
piecewise-linear panel force is handled exactly at every step by solving the implicit step in
each of its three regions and keeping the one solution that lies in its own region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analytic import first_pull_frequency, solve_at_frequency
from ..errors import ParamError, SimulationError
from ..physics import equations, highest_natural_frequency, panel_force
from ..params import Params
from ..progress import Progress
from ..results import Curve
from .shooting import DifferenceMap, shoot_or_march, stepped_sweep
from .warm import exact_amplitudes, followed_orbits, label_by_exact, refiner, solve_directions, warm_sweep
from .steady import PointResult, SteadyState, march_to_steady, points_to_curve

__all__ = ["NewmarkSettings", "NewmarkPeriodMap", "newmark_steady", "newmark_sweep", "harmonic_state",
           "branch_states", "integrate"]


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


def _system(params: Params):
    eq = equations(params)
    return eq.M, eq.C, eq.K, eq.k3, eq.e


def integrate(params: Params, omega, state, n: int, periods: int):
    """Integrate ``periods`` periods of ``n`` steps for every lane.

    Parameters
    ----------
    omega : ndarray (L,)
        Frequencies [rad/s].
    state : ndarray (L, 4)
        (x1, x2, v1, v2) at the start of a period (exciter phase 0).
    n, periods : int

    Returns
    -------
    x : ndarray (L, 2, n * periods)
        x1 and x2 after each step.
    state : ndarray (L, 4)
        The final state.
    """
    M, C, K, k3, e = _system(params)
    w = np.asarray(omega, dtype=float)
    L = len(w)
    dt = 2 * np.pi / w / n
    F0 = params.screen.unbalance * w * w
    a0, a1 = 4.0 / dt**2, 2.0 / dt
    # Implicit step: (a0 M + a1 C + K + K3_s) q' = R + [0, k3 s e], with R below and s the region
    # of the panel force F_k = k3 (x2 - s e) (s = +1 above e, -1 below -e, 0 slack: no stiffness).
    Keff = a0[:, None, None] * M + a1[:, None, None] * C + K  # (L, 2, 2)
    slack_inv = np.linalg.inv(Keff)
    taut = Keff.copy()
    taut[:, 1, 1] += k3
    taut_inv = np.linalg.inv(taut)
    q = state[:, :2].copy()
    v = state[:, 2:].copy()
    f_nl = np.zeros((L, 2))
    f_nl[:, 1] = panel_force(q[:, 1], k3, e)
    acc = np.linalg.solve(np.broadcast_to(M, (L, 2, 2)), (-(v @ C.T) - (q @ K.T) - f_nl)[..., None])[..., 0]
    out = np.empty((L, 2, n * periods))
    sin_phase = np.sin(2 * np.pi * np.arange(1, n + 1) / n)
    (m00, m01), (m10, m11) = M
    c00, c11 = C[0, 0], C[1, 1]
    S00, S01, S10, S11 = (slack_inv[:, i, j] for i in (0, 1) for j in (0, 1))
    T00, T01, T10, T11 = (taut_inv[:, i, j] for i in (0, 1) for j in (0, 1))
    shift0, shift1 = T01 * k3 * e, T11 * k3 * e  # taut_inv @ [0, k3 e]
    x1, x2 = q[:, 0].copy(), q[:, 1].copy()
    u1, u2 = v[:, 0].copy(), v[:, 1].copy()
    b1, b2 = acc[:, 0].copy(), acc[:, 1].copy()
    for p in range(periods):
        for j in range(n):
            g1 = a0 * x1 + 2 * a1 * u1 + b1
            g2 = a0 * x2 + 2 * a1 * u2 + b2
            r1 = F0 * sin_phase[j] + m00 * g1 + m01 * g2 + c00 * (a1 * x1 + u1)
            r2 = m10 * g1 + m11 * g2 + c11 * (a1 * x2 + u2)
            y1, y2 = S00 * r1 + S01 * r2, S10 * r1 + S11 * r2
            if k3 > 0:
                t1, t2 = T00 * r1 + T01 * r2, T10 * r1 + T11 * r2
                up = t2 + shift1 > e
                down = t2 - shift1 < -e
                # Exactly one candidate lies in its own region (the step map is monotone in x2).
                y1 = np.where(up, t1 + shift0, np.where(down, t1 - shift0, y1))
                y2 = np.where(up, t2 + shift1, np.where(down, t2 - shift1, y2))
            d1, d2 = y1 - x1, y2 - x2
            nb1 = a0 * d1 - 2 * a1 * u1 - b1
            nb2 = a0 * d2 - 2 * a1 * u2 - b2
            u1, u2 = a1 * d1 - u1, a1 * d2 - u2
            b1, b2 = nb1, nb2
            x1, x2 = y1, y2
            out[:, 0, p * n + j] = x1
            out[:, 1, p * n + j] = x2
    q = np.stack([x1, x2], axis=1)
    v = np.stack([u1, u2], axis=1)
    if not np.all(np.isfinite(q)):
        bad = w[~np.all(np.isfinite(q), axis=1)][0]
        raise SimulationError(f"Newmark-beta diverged at w = {bad:.3f} rad/s")
    return out, np.concatenate([q, v], axis=1)


MAX_LANES = 512
"""Most frequencies Newmark-beta integrates at once (memory: ~25 kB a lane a chunk)."""


def newmark_steady(params: Params, omega, state0=None, settings: NewmarkSettings | None = None):
    """Steady state at every frequency of ``omega`` from ``state0`` (default: rest), vectorised.

    Returns
    -------
    results : list of PointResult
    final : ndarray (L, 4)
        The state at the end of each lane (a whole number of periods).
    """
    settings = settings or NewmarkSettings()
    omega = np.asarray(omega, dtype=float)
    L = len(omega)
    final = np.zeros((L, 4)) if state0 is None else np.array(state0, dtype=float).reshape(L, 4)
    results: list[PointResult | None] = [None] * L
    fastest = highest_natural_frequency(params)
    pulls = omega >= first_pull_frequency(params)
    counts = np.array([settings.steps_for(w, fastest if pull else 0.0) for w, pull in zip(omega, pulls)])
    groups = [np.nonzero(counts == n)[0] for n in np.unique(counts)]
    # Bounded batches of lanes: the samples of a chunk are (lanes, 2, chunk x n) floats.
    batches = [g[i:i + MAX_LANES] for g in groups for i in range(0, len(g), MAX_LANES)]
    for lanes in batches:
        n = counts[lanes[0]]

        def advance(active, periods, lanes=lanes, n=int(n)):
            x, final[lanes[active]] = integrate(params, omega[lanes[active]], final[lanes[active]], n, periods)
            return x

        for k, r in zip(lanes, march_to_steady(advance, omega[lanes], int(n), settings.steady)):
            results[k] = r
    return results, final


def harmonic_state(omega, B1, B2, beta1, beta2) -> np.ndarray:
    """(x1, x2, v1, v2) at exciter phase 0 of x = B sin(w t - beta): a state on an analytic branch."""
    omega = np.asarray(omega, dtype=float)
    return np.stack([-B1 * np.sin(beta1), -B2 * np.sin(beta2),
                     omega * B1 * np.cos(beta1), omega * B2 * np.cos(beta2)], axis=-1)


def _sweep_rounds(params, grid, settings):
    """A stepped sweep over ``grid`` (in order), computed by rounds that run every point at once.

    Round 0 starts every point from rest; round r starts point i from the final state of point
    i-1 of round r-1 (point 0 from rest). The rounds stop when no start state changes, which is
    then the stepped sweep exactly: each point starts from its predecessor's steady state. Only
    the points whose start state changed are run again.
    """
    L = len(grid)
    results, final = newmark_steady(params, grid, None, settings)
    start = np.zeros((L, 4))
    for _ in range(L):
        new_start = np.zeros((L, 4))
        new_start[1:] = final[:-1]
        # Distance of start states in (x, v / w); a branch change moves it by tens of per cent,
        # the steady-state tolerance by ~1e-4.
        w = grid[:, None]
        a = np.concatenate([new_start[:, :2], new_start[:, 2:] / w], axis=1)
        b = np.concatenate([start[:, :2], start[:, 2:] / w], axis=1)
        size = np.maximum(np.linalg.norm(a, axis=1), 1e-12)
        changed = np.nonzero(np.linalg.norm(a - b, axis=1) > 1e-2 * size)[0]
        if not len(changed):
            break
        start = new_start
        res, fin = newmark_steady(params, grid[changed], start[changed], settings)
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
        return integrate(self.params, np.full(len(rows), self.omega), rows, self.n, nstep // self.n)


def _sweep_shooting(params, grid, settings):
    """A stepped sweep over ``grid`` (in order), each point shot from a secant predictor and
    time-marched from the previous state where no stable orbit is found
    (:func:`vffs_mj.marching.shooting.stepped_sweep`, as the MuJoCo sweeps' with ``shooting``)."""
    fastest, pull_from = highest_natural_frequency(params), first_pull_frequency(params)

    def steps(w):  # the same step as the transient points (the fastest mode where the panels can pull)
        return settings.steps_for(w, fastest if w >= pull_from else 0.0)

    def march(w, state):
        (r,), final = newmark_steady(params, [w], state[None], settings)
        return r, final[0]

    def shoot(w, state, predictor, jacobian, fresh):
        pmap = NewmarkPeriodMap(params, w, steps(w))
        return shoot_or_march(pmap, state if predictor is None else predictor, jacobian, fresh, settings.steady,
                              lambda: march(w, state))

    return stepped_sweep(grid, np.zeros(4), march, shoot)


def _sweeps_newton(params, orders, settings):
    """Stepped sweeps over each of ``orders`` started from the exact orbits (:mod:`vffs_mj.marching.warm`):
    every direction's points on the followed exact branches solved at once, lanes of one
    :func:`integrate` call for each count of steps a period; the rest shot or marched in order."""
    fastest, pull_from = highest_natural_frequency(params), first_pull_frequency(params)

    def steps(w):
        return settings.steps_for(w, fastest if w >= pull_from else 0.0)

    def evaluate(indices, states):
        grid = evaluate.omegas
        indices = np.asarray(list(indices), dtype=int)
        ns = np.array([evaluate.factor * steps(float(grid[i])) for i in indices])
        x, ends = [None] * len(indices), np.empty((len(indices), 4))
        for n in np.unique(ns):
            rows = np.nonzero(ns == n)[0]
            xs, fin = integrate(params, grid[indices[rows]], states[rows], int(n), 1)
            for r, xr, fr in zip(rows, xs, fin):
                x[r], ends[r] = xr, fr
        return x, ends

    evaluate.factor = 1

    refine = refiner(lambda w, n: NewmarkPeriodMap(params, w, n))

    def sequential(w, state):
        pmap = NewmarkPeriodMap(params, w, steps(w))

        def march():
            (r,), final = newmark_steady(params, [w], state[None], settings)
            return r, final[0]

        r, state, _, _ = shoot_or_march(pmap, state, None, True, settings.steady, march)
        return r, state

    starts = [followed_orbits(params, order) for order in orders]
    solved = solve_directions(orders, starts, evaluate)
    slack = params.panels.slack if params.panels.count else 0.0
    def same(y):
        return np.asarray(y, dtype=float)

    return [warm_sweep(order, st, sv, steps, settings.steady, sequential, same, same, np.zeros(4), refine=refine,
                       slack=slack, exact=exact_amplitudes(params), evaluate=evaluate)
            for order, st, sv in zip(orders, starts, solved)]


def newmark_sweep(params: Params, omega, directions=("up", "down"), settings: NewmarkSettings | None = None,
                  progress: bool = False, steady: str = "transient") -> list[Curve]:
    """Up and down stepped-sine sweeps with Newmark-beta (same contract as the MuJoCo sweeps).

    ``steady="shooting"``: each point by shooting, as the MuJoCo sweeps' (``sweep_direction``);
    ``steady="newton"``: the points on the exact branch each direction follows by Newton from the
    exact orbits, every direction at once (:mod:`vffs_mj.marching.warm`), the rest by shooting.

    Parameters
    ----------
    params : Params
        The screen and its panels; eq. (9)-(10) are integrated directly (no MuJoCo model).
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
    numerical damping) applied to eq. (9)-(10); see :class:`NewmarkSettings` for its time steps.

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
            pts = label_by_exact(pts, params)  # their accuracy against the exact orbits
        curves.append(points_to_curve(pts, d, method="newmark"))
        bar.advance(len(grid))
    bar.close()
    return curves


def branch_states(params: Params, omega: float) -> np.ndarray:
    """States on every analytic branch at ``omega`` (rows sorted by B2), to start a lane on a branch."""
    sol = solve_at_frequency([omega], params)
    ok = np.isfinite(sol.B2[0])
    return harmonic_state(omega, sol.B1[0][ok], sol.B2[0][ok], sol.beta1[0][ok], sol.beta2[0][ok])
