"""Analytic steady states: the linear solution and the equivalent linearization (eq. 11-19)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import Params, loaded_screen
from .results import Curve

__all__ = [
    "equivalent_stiffness",
    "Response",
    "linear_response",
    "AnalyticCurve",
    "amplitude_curve",
    "solve_at_frequency",
    "first_pull_frequency",
]


def equivalent_stiffness(B2, k3: float, e: float) -> np.ndarray:
    """Equivalent stiffness of the dead-zone panel force for an amplitude B2.

    Parameters
    ----------
    B2 : array_like
        Amplitude of the relative displacement [m].
    k3 : float
        Global panel stiffness [N/m].
    e : float
        Slack length [m].

    Returns
    -------
    ndarray
        k_e [N/m]; 0 where B2 <= e.

    Notes
    -----
    Eq. (17) (as read in docs/equations.md): k_e = k3 (1 - 5/4 e/B2 + 1/4 (e/B2)^5) for B2 > e. It is the
    minimiser of eq. (16), int (F_k(x) - k_e x)^2 x^2 dx over [-B2, B2], i.e.
    k_e = int F_k(x) x^3 dx / int x^4 dx.
    """
    B2 = np.asarray(B2, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = e / B2
        ke = k3 * (1.0 - 1.25 * q + 0.25 * q**5)
    return np.where(B2 > e, ke, 0.0)


@dataclass(frozen=True)
class Response:
    """Steady-state harmonic response x1 = B1 sin(w t - beta1), x2 = B2 sin(w t - beta2).

    Attributes
    ----------
    omega : ndarray
        Excitation frequency [rad/s].
    B1, B2 : ndarray
        Amplitudes of the main frame and of the relative displacement [m].
    beta1, beta2 : ndarray
        Phase lags behind the exciter force [rad]; beta2 lies in (-pi, pi] and increases
        monotonically along an amplitude-frequency curve.
    """

    omega: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    beta1: np.ndarray
    beta2: np.ndarray


def _terms(omega, params: Params, k_extra):
    """The shorthands of eq. (13)/(18): a, b, d, f, g, F0 (a uses k2x + k_extra; the [load] in m3 and c1x)."""
    s = loaded_screen(params)
    w = np.asarray(omega, dtype=float)
    w2 = w * w
    a = s.floating_mass * w2 - (s.k2x + k_extra)
    b = s.c2x * w
    d = s.k1x - s.total_mass * w2
    f = s.c1x * w
    g = s.floating_mass * w2
    F0 = s.unbalance * w2
    return a, b, d, f, g, F0


def linear_response(omega, params: Params, k_extra=0.0) -> Response:
    """Steady state of the linear model, eq. (13); with ``k_extra = k_e`` it is eq. (18).

    Parameters
    ----------
    omega : array_like
        Excitation frequency [rad/s].
    params : Params
        Screen parameters; the panels are ignored (classical model, eq. 11/20).
    k_extra : array_like
        Stiffness added to k2x [N/m], broadcast against ``omega``.

    Returns
    -------
    Response
        B1, B2 [m] and the phase lags beta1, beta2 [rad] (A1, A2, alpha1, alpha2 of eq. 13), in
        the broadcast shape of ``omega`` and ``k_extra``.

    Notes
    -----
    With a = (m2 + m3/2) w^2 - k2x, b = c2x w, d = k1x - (m1 + m2 + m3) w^2, f = c1x w,
    g = (m2 + m3/2) w^2, F0 = m0 r w^2, the complex amplitudes solve
    X2 = F0 g / (P + iQ), X1 = (a - ib) X2 / g with P = ad + bf + g^2, Q = af - bd, so
    A1 = F0 sqrt(a^2 + b^2) / ``|P + iQ|``, A2 = F0 g / ``|P + iQ|``,
    tan alpha1 = (a^2 f + b^2 f + b g^2) / (a^2 d + a g^2 + b^2 d), tan alpha2 = Q / P.
    The angles are taken with ``arctan2`` so that they land in the right quadrant.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> r = vf.linear_response([50.0, 100.0], vf.Params.preset("paper"))
    >>> r.B2  # the classical model's relative amplitude [m]  # doctest: +SKIP
    """
    a, b, d, f, g, F0 = _terms(omega, params, k_extra)
    P = a * d + b * f + g * g
    Q = a * f - b * d
    den = np.hypot(P, Q)
    with np.errstate(divide="ignore", invalid="ignore"):
        B1 = F0 * np.hypot(a, b) / den
        B2 = F0 * g / den
    beta1 = np.arctan2(a * a * f + b * b * f + b * g * g, a * a * d + a * g * g + b * b * d)
    beta2 = np.arctan2(Q, P)
    omega = np.broadcast_to(np.asarray(omega, dtype=float), B1.shape)
    return Response(omega=np.array(omega), B1=B1, B2=B2, beta1=beta1, beta2=beta2)


def _quartic_coefficients(B2, params: Params):
    """Coefficients of eq. (19) in s = w^2, highest power first, one row per B2."""
    s, p = loaded_screen(params), params.panels
    B2 = np.asarray(B2, dtype=float)
    K = s.k2x + equivalent_stiffness(B2, p.k3, p.slack)
    m, M = s.floating_mass, s.total_mass
    A = m * s.unbalance
    C = m * m - M * m
    D = M * K + m * s.k1x + s.c1x * s.c2x  # docs/equations.md: read (k2x + k_e) in D
    E = -s.k1x * K
    F = M * s.c2x + m * s.c1x
    G = -(s.c1x * K + s.c2x * s.k1x)
    B22 = B2 * B2
    return np.stack(
        [
            B22 * C * C - A * A + 0.0 * K,
            B22 * (2 * C * D + F * F),
            B22 * (2 * C * E + D * D + 2 * F * G),
            B22 * (2 * D * E + G * G),
            B22 * E * E,
        ],
        axis=-1,
    )


def _frequencies_for_amplitude(B2, params: Params):
    """All w > 0 at which the equivalent linearization has amplitude B2 (eq. 19).

    Returns (B2_index, omega) pairs as two flat arrays.
    """
    coef = _quartic_coefficients(B2, params)
    # Scale s to (100 rad/s)^2 so that the companion matrices are well conditioned.
    scale = 1e4
    powers = scale ** np.arange(4, -1, -1)
    c = coef * powers
    lead = c[:, 0:1]
    ok = np.abs(lead[:, 0]) > 1e-12 * np.abs(c).max(axis=1)
    n = len(B2)
    comp = np.zeros((n, 4, 4))
    comp[:, 0, :] = -c[:, 1:] / np.where(ok[:, None], lead, 1.0)
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
    roots = np.linalg.eigvals(comp[ok])
    idx = np.repeat(np.nonzero(ok)[0], 4)
    roots = roots.ravel()
    sr = roots.real
    real = (np.abs(roots.imag) <= 1e-7 * np.abs(roots)) & (sr > 0)
    return idx[real], np.sqrt(sr[real] * scale)


@dataclass(frozen=True)
class AnalyticCurve:
    """The complete equivalent-linearization amplitude-frequency curve, ordered along the curve.

    Made by :func:`amplitude_curve`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    response : Response
        Points of the curve, ordered by increasing beta2 (which runs monotonically along it).
    stable : ndarray of bool
        False on the middle branch of a multi-valued region (where w decreases along the curve):
        the branch that no physical run settles on.
    folds : ndarray
        Frequencies of the turning points (jump frequencies) [rad/s], increasing.
    """

    response: Response
    stable: np.ndarray
    folds: np.ndarray

    @property
    def multivalued_range(self) -> tuple[float, float] | None:
        """(w_low, w_high) [rad/s] between which the curve has three branches, or None."""
        if len(self.folds) < 2:
            return None
        return float(self.folds.min()), float(self.folds.max())

    def peaks(self) -> dict[str, float]:
        """Largest B1 and B2 on the curve and their frequencies [m, rad/s]."""
        r = self.response
        i, j = int(np.argmax(r.B1)), int(np.argmax(r.B2))
        return {
            "B1_peak": float(r.B1[i]),
            "B1_peak_omega": float(r.omega[i]),
            "B2_peak": float(r.B2[j]),
            "B2_peak_omega": float(r.omega[j]),
        }

    def as_curve(self) -> Curve:
        """The curve as a :class:`~vffs_mj.results.Curve` (method ``analytic``)."""
        r = self.response
        return Curve(method="analytic", direction="", omega=r.omega, B1=r.B1, B2=r.B2,
                     beta1=r.beta1, beta2=r.beta2, stable=self.stable)

    def in_range(self, omega_min: float, omega_max: float) -> "AnalyticCurve":
        """The part of the curve with omega_min <= w <= omega_max."""
        keep = (self.response.omega >= omega_min) & (self.response.omega <= omega_max)
        r = self.response
        sub = Response(*(getattr(r, k)[keep] for k in ("omega", "B1", "B2", "beta1", "beta2")))
        folds = self.folds[(self.folds >= omega_min) & (self.folds <= omega_max)]
        return AnalyticCurve(response=sub, stable=self.stable[keep], folds=folds)


def _max_amplitude(params: Params) -> float:
    """Largest B2 anywhere on the curve [m]: above it eq. (19) has no positive root."""
    lo, hi = 1e-9, 1e-3
    while len(_frequencies_for_amplitude(np.array([hi]), params)[0]):
        lo, hi = hi, hi * 2.0
        if hi > 1e3:
            raise ValueError("the relative amplitude grows without bound: check the damping")
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        if len(_frequencies_for_amplitude(np.array([mid]), params)[0]):
            lo = mid
        else:
            hi = mid
    return lo


def amplitude_curve(params: Params, n: int = 4000, extra_omega=None) -> AnalyticCurve:
    """Trace the whole equivalent-linearization curve by prescribing B2 (eq. 17-19).

    Parameters
    ----------
    params : Params
        Screen and panels.
    n : int
        Number of prescribed amplitudes (log-spaced, refined near the peak and the slack).
    extra_omega : array_like, optional
        Frequencies [rad/s] at which every solution is added to the curve as well (see
        :func:`solve_at_frequency`), e.g. a sweep's grid.

    Returns
    -------
    AnalyticCurve
        Every branch of the curve from the smallest amplitude to the largest, ordered by beta2,
        with its stability and its folds.

    Notes
    -----
    For a prescribed B2, k_e follows from eq. (17) and eq. (19) is a quartic in w^2; its positive
    real roots are the frequencies at which the curve passes through that amplitude. B1, beta1,
    beta2 then follow from eq. (18) (= eq. 13 with k2x + k_e). The points are ordered by beta2,
    which increases monotonically along the curve: for fixed k_e it is the phase of a Hurwitz
    polynomial on the imaginary axis (Hermite-Biehler), and it stays monotone across the
    multi-valued part as well (checked numerically in the tests).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> curve = vf.amplitude_curve(vf.Params.preset("paper"))
    >>> low, high = curve.multivalued_range or (None, None)  # the jump frequencies [rad/s]
    """
    e = params.panels.slack
    top = _max_amplitude(params)
    grids = [
        np.geomspace(top * 1e-10, top, n),
        top * (1.0 - np.geomspace(1e-10, 0.5, n // 4)),
    ]
    if params.panels.count and params.panels.k3 > 0 and e > 0:
        grids.append(e * (1.0 + np.geomspace(1e-8, 0.5, n // 8)))
        grids.append(e * (1.0 - np.geomspace(1e-8, 0.5, n // 8)))
    B2 = np.unique(np.concatenate(grids))
    B2 = B2[(B2 > 0) & (B2 <= top)]
    idx, omega = _frequencies_for_amplitude(B2, params)
    B2_pts = B2[idx]
    if extra_omega is not None:
        at = solve_at_frequency(extra_omega, params)
        have = np.isfinite(at.B2)
        omega = np.concatenate([omega, at.omega[have]])
        B2_pts = np.concatenate([B2_pts, at.B2[have]])
    ke = equivalent_stiffness(B2_pts, params.panels.k3, params.panels.slack)
    r = linear_response(omega, params, k_extra=ke)
    order = np.argsort(r.beta2, kind="stable")
    r = Response(omega=omega[order], B1=r.B1[order], B2=B2_pts[order], beta1=r.beta1[order], beta2=r.beta2[order])
    dw = np.diff(r.omega)
    # A point is on the unstable branch when w falls along the curve on both sides of it.
    falling = dw < 0
    stable = np.ones(len(r.omega), dtype=bool)
    if len(dw):
        stable[1:-1] = ~(falling[:-1] & falling[1:])
    turn = np.nonzero(falling[1:] != falling[:-1])[0] + 1
    folds = np.sort(r.omega[turn]) if len(turn) >= 2 else np.array([])
    return AnalyticCurve(response=r, stable=stable, folds=folds)


@dataclass(frozen=True)
class FrequencySolutions(Response):
    """All steady states at each prescribed frequency: arrays of shape (n_omega, n_max).

    Columns beyond the number of solutions at a frequency are NaN; solutions are sorted by B2.
    """


def solve_at_frequency(omega, params: Params, n_grid: int = 3000) -> FrequencySolutions:
    """Every equivalent-linearization amplitude B2 at each prescribed frequency w.

    Parameters
    ----------
    omega : array_like
        Frequencies [rad/s] (1-D).
    params : Params
        Screen and panels (eq. 9-10 with the panels linearized, eq. 17).
    n_grid : int
        Size of the log-spaced bracketing grid in B2.

    Returns
    -------
    FrequencySolutions
        Arrays of shape (len(omega), n_max): omega, B1, B2 [m], beta1, beta2 [rad] of each
        solution at each frequency, sorted by B2, NaN beyond the number of solutions there (one;
        three or more where the curve is multi-valued).

    Raises
    ------
    ValueError
        For a frequency that is not finite and > 0.

    Notes
    -----
    At a fixed w the solutions are the roots of h(B2) = B2 - A2(w; k2x + k_e(B2)), with A2 from
    eq. (13). They are bracketed on a grid from 1e-5 of the largest possible B2 up to it
    (that bound from eq. 19) and refined by vectorised bisection to machine precision.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> sol = vf.solve_at_frequency([80.8, 110.0], vf.Params.preset("paper"))
    >>> sol.B2[0, 0]  # B2 at 80.8 rad/s [m]; Section IV.A.3: 6.44 mm  # doctest: +SKIP
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega must be finite and > 0 [rad/s]")
    top = _max_amplitude(params) * 1.01
    # In batches of frequencies: the bracketing grid is (batch, n_grid), so the memory stays
    # linear in len(omega) with a small constant (a few MB a batch).
    parts = [_solve_batch(omega[i:i + _BATCH], params, n_grid, top) for i in range(0, len(omega), _BATCH)]
    width = max(p.B2.shape[1] for p in parts)

    def cat(name):
        return np.concatenate([np.pad(getattr(p, name), ((0, 0), (0, width - p.B2.shape[1])),
                                      constant_values=np.nan) for p in parts])

    B2 = cat("B2")
    W = np.broadcast_to(omega[:, None], B2.shape).copy()
    return FrequencySolutions(omega=W, B1=cat("B1"), B2=B2, beta1=cat("beta1"), beta2=cat("beta2"))


_BATCH = 128
"""Frequencies solved at once by :func:`solve_at_frequency`."""


def _solve_batch(omega, params: Params, n_grid: int, top: float) -> "FrequencySolutions":
    """:func:`solve_at_frequency` for one batch of frequencies (``top``: the bound on B2)."""
    k3, e = params.panels.k3, params.panels.slack
    # Below the smaller of the two linear amplitudes (k_e = 0 and k_e = k3) no root can lie where
    # k_e is constant; a factor 1/2 keeps the first bracket open.
    low = 0.5 * np.minimum(
        linear_response(omega, params).B2, linear_response(omega, params, k3).B2
    )
    low = np.minimum(low, top * 1e-3)
    grid = np.geomspace(low, top, n_grid, axis=-1)

    def h(B2, w):
        return B2 - linear_response(w, params, equivalent_stiffness(B2, k3, e)).B2

    H = h(grid, omega[:, None])
    sign_change = np.signbit(H[:, :-1]) != np.signbit(H[:, 1:])
    rows, cols = np.nonzero(sign_change)
    lo, hi = grid[rows, cols], grid[rows, cols + 1]
    w = omega[rows]
    hlo = h(lo, w)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        hm = h(mid, w)
        left = np.signbit(hm) == np.signbit(hlo)
        lo = np.where(left, mid, lo)
        hlo = np.where(left, hm, hlo)
        hi = np.where(left, hi, mid)
    B2 = 0.5 * (lo + hi)
    counts = np.bincount(rows, minlength=len(omega))
    width = max(int(counts.max()) if len(counts) else 0, 1)
    out = np.full((len(omega), width), np.nan)
    slot = np.zeros(len(rows), dtype=int)
    for k in range(1, len(rows)):
        slot[k] = slot[k - 1] + 1 if rows[k] == rows[k - 1] else 0
    out[rows, slot] = B2
    W = np.broadcast_to(omega[:, None], out.shape).copy()
    r = linear_response(W, params, equivalent_stiffness(out, k3, e))
    return FrequencySolutions(omega=W, B1=r.B1, B2=out, beta1=r.beta1, beta2=r.beta2)


def first_pull_frequency(params: Params) -> float:
    """Lowest frequency at which the panels can pull in a steady state [rad/s] (inf: never).

    Below the first frequency where the slack screen's linear amplitude (eq. 13) exceeds e, the
    steady state is that linear one (the panels stiffen the screen, bending its peaks to the
    right, never to the left). The time integrations need to resolve the stretched screen's
    fastest mode only above it (Newmark-beta) or near it (RK4, whose stability needs it).
    """
    if not params.panels.count or params.panels.k3 <= 0:
        return float("inf")
    scan = np.geomspace(1e-2, 1e5, 20001)
    above = scan[linear_response(scan, params).B2 > params.panels.slack]
    return float(above[0]) * (1 - 1e-3) if len(above) else math.inf


def analytic_curve(params: Params, omega) -> Curve:
    """The equivalent-linearization curve over [min(omega), max(omega)], every branch.

    Every solution at each grid frequency is included, plus the points of the B2-prescribed
    solve (eq. 19) that resolve the peak and the turning points; rows follow the curve.

    Parameters
    ----------
    params : Params
        Screen and panels.
    omega : array_like
        The grid frequencies [rad/s]; only its range and its points are used, not its order.

    Returns
    -------
    Curve
        ``method="analytic"``, ``direction=""``, with ``stable`` (False on the middle branch).

    See Also
    --------
    amplitude_curve : The whole curve, every amplitude (eq. 17-19).
    solve_at_frequency : Every solution at given frequencies.
    """
    omega = np.asarray(omega, dtype=float)
    curve = amplitude_curve(params, extra_omega=omega)
    return curve.in_range(float(omega.min()), float(omega.max())).as_curve()
