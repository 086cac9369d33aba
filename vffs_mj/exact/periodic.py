"""Exact periodic responses of a screen by shooting on the closed-form, piecewise-linear period map.

Every screen model (:mod:`vffs_mj.screens`) is linear on each region of its dead zones, so what
follows for the paper's eq. (9)-(10) holds for any of them with m coordinates and 2m states: the
planar screen's 12 states, the dead zones of :attr:`vffs_mj.screens.Screen.zones`, a constant
force (gravity) in each region's static offset. :class:`ScreenSystem` is a screen's regions,
:class:`PeriodMap` its period map at one frequency and :class:`PeriodicOrbit` one orbit.

Mathematics
-----------
Eq. (9)-(10) with the state y = (x1, x2, v1, v2), q = (x1, x2) and

    M = [[Mt, -m], [-m, m]],   C = diag(c1x, c2x),   K = diag(k1x, k2x),
    Mt = m1 + m2 + m3,  m = m2 + m3/2,  F0 = m0 r w^2,

reads M q'' + C q' + K q + [0, Fk(x2)] = [F0 sin(w t), 0], with the dead-zone panel force
Fk = k3 (x2 - e) for x2 > e, k3 (x2 + e) for x2 < -e and 0 for |x2| <= e (eq. 10). In each
region s in {-1, 0, +1} (x2 < -e, |x2| <= e, x2 > e) the system is linear,

    M q'' + C q' + K_s q = [F0 sin(w t), s k3 e],     K_s = diag(k1x, k2x + |s| k3),

i.e. y' = A_s y + b_s(t) with A_s = [[0, I], [-M^-1 K_s, -M^-1 C]]. Its solution from
(t0, y(t0)) is

    y(t) = y_p(t) + V_s exp(Lambda_s (t - t0)) V_s^-1 (y(t0) - y_p(t0)),                  (P1)

with A_s = V_s Lambda_s V_s^-1 (eigendecomposition, complex) and the particular solution

    y_p(t) = Im(Y_s exp(i w t)) + (q_s, 0),
    Y_s = (X_s, i w X_s),   X_s = (K_s - w^2 M + i w C)^-1 [F0, 0],   q_s = K_s^-1 [0, s k3 e].

A switch happens where x2(t) - s' e changes sign (s' = +-1); it is located on (P1) to machine
precision: every segment is sampled on a step no longer than 1/12 of the shortest period of the
region's modes and of the excitation, intervals where x2 -+ e changes sign are refined by a
safeguarded Newton iteration, and so are local extremes of x2 (sign changes of v2) that come
close to the threshold, so that a short excursion that begins and ends between two samples
(near grazing) is not missed.

Monodromy. Fk is continuous, so at a switch both the state and the vector field are continuous:
the saltation matrix I + (f+ - f-) n^T / (n^T f-) is the identity. The derivative of the period
map P(y0) = y(T), T = 2 pi / w, is therefore the product of the regions' transition matrices,

    Phi = exp(A_{s_n} tau_n) ... exp(A_{s_1} tau_1),   exp(A_s tau) = V_s exp(Lambda_s tau) V_s^-1,

tau_k the durations of the segments. All A_s have the same trace, -trace(M^-1 C), so
det Phi = exp(trace(A) T) (Liouville). The Floquet multipliers are the eigenvalues of Phi; the
orbit is asymptotically stable when all have modulus below one.

Shooting. The T-periodic orbit through y0 at exciter phase 0 solves P(y0) = y0; Newton's
iteration (Phi - I) dy = y0 - P(y0) converges quadratically because Phi is exact.

Harmonics. On each segment x(t) is a sum of exponentials (P1), so the Fourier coefficients
X_k = (1/T) int_0^T x(t) exp(-i k w t) dt are integrated in closed form. Writing the k-th
harmonic as B_k sin(k w t - beta_k): B_k = 2 |X_k| and beta_k = -arg(i X_k). The exact amplitude
B (half the peak-to-peak) comes from the extremes of x(t), the zeros of v(t) located on (P1).

Symmetry. The equations are invariant under y -> -y, t -> t + T/2; a symmetric orbit satisfies
y(T/2) = -y(0). ``PeriodicOrbit.asymmetry`` measures how far an orbit is from it. A screen with
gravity, or with a dead zone that pulls more on one side than on the other, has no such symmetry
(:attr:`ScreenSystem.symmetric` False): its orbits are shot on the full period map.

Regions. A region is the set of the dead zones' states s_z in {-1, 0, +1}, numbered
r = sum_z (s_z + 1) 3^z by the kernel; a screen with one dead zone (the paper's) names its regions
by s itself (-1: x2 < -e, 0: slack, +1: x2 > e), one with several by r (:attr:`ScreenSystem.signs`).
Up to :data:`EAGER_ZONES` zones every region is computed at once; beyond, when an orbit first
enters it.
"""

from __future__ import annotations

import copy

import cmath
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import frequency
from ..errors import ParamError
from ..params import Params
from ..physics import G
from ..protocol import Result
from ..results import AlongDeck
from ..screens import Motion, Screen, as_screen
from . import kernel
from .piecewise import DeadZoneSystem, PeriodMapCore

__all__ = [
    "ORBIT_COLUMNS",
    "STABILITY_MARGIN",
    "EAGER_ZONES",
    "ScreenSystem",
    "PeriodMap",
    "PeriodicOrbit",
    "OrbitTimeSeries",
    "periodic_orbit",
    "orbit_from_state",
    "orbit_time_series",
    "orbit_motion",
    "newton",
    "system_of",
]

STABILITY_MARGIN = 1e-9
"""An orbit is flagged stable only when every multiplier has modulus below 1 - STABILITY_MARGIN:
the multipliers carry a rounding error of about 1e-12, so a point flagged stable is stable."""

EAGER_ZONES = 3
"""Up to this many dead zones every region is computed at once (3^3 = 27); beyond, when first met."""

_HARMONICS = np.array([1.0, 2.0, 3.0])


class _Labels(dict):
    """Region code -> its label (a screen with several dead zones names a region by its code)."""

    def __missing__(self, key):
        return key


@dataclass(frozen=True, eq=False)
class _Region:
    """One linear region of a screen: its modes and constant-force offset."""

    s: int
    K: np.ndarray  # stiffness K_r [N/m]
    lam: np.ndarray  # eigenvalues of A_r [1/s]
    V: np.ndarray  # eigenvectors
    Vinv: np.ndarray
    static: np.ndarray  # constant part of the particular solution (q_r, 0) [m]
    shortest_period: float  # 2 pi / max |lambda| [s]


class ScreenSystem:
    """A screen's matrices and regions for one parameter set, independent of w.

    Parameters
    ----------
    model : Params or Screen
        The screen (:func:`vffs_mj.screens.screen_model` of a Params). Its dead zones act only where
        they have a stiffness; a zone with e = 0 is a linear spring (eq. 10 with e = 0: Fk = k3 x2).

    Attributes
    ----------
    screen : Screen
    params : Params
    M, C, K : ndarray (m, m)
        Mass, damping and stiffness without the panels.
    unbalance : float
        m0 r [kg m].
    core : DeadZoneSystem
        The same system in the general form of :mod:`vffs_mj.exact.piecewise`, which the compiled
        period map works on.
    symmetric : bool
        Whether its orbits may have the odd symmetry (:attr:`vffs_mj.screens.Screen.symmetric`).
    linear : bool
        No dead zone: one region.
    codes, signs : mapping
        Region label -> kernel code and back (one zone: labels -1, 0, +1; several: the codes).
    slack_code : int
        The kernel code of the region with every zone slack.
    trace_A : float
        trace(A_r) = -trace(M^-1 C) [1/s], the same in every region.
    """

    def __init__(self, model):
        screen: Screen = as_screen(model)
        self.screen = screen
        self.params = screen.params
        z = screen.zones
        self.M, self.C, self.K = screen.M, screen.C, screen.K
        self.unbalance = float(screen.params.screen.unbalance)
        self.core = DeadZoneSystem(screen.M, screen.C, screen.K, screen.forcing, rows=z.rows, stiffness=z.above,
                                   slack=z.slack, stiffness_below=z.below, constant=screen.weight,
                                   eager=z.count <= EAGER_ZONES, names=self._region_name)
        self.Minv = self.core.Minv
        self.trace_A = self.core.trace_A
        self.symmetric = bool(screen.symmetric)
        P = self.core.P
        self.linear = P == 0
        self.slack_code = int(sum(3 ** p for p in range(P)))
        if P <= 1:
            self.codes = {0: 0} if P == 0 else {-1: 0, 0: 1, 1: 2}
            self.signs = {k: s for s, k in self.codes.items()}
        else:
            self.codes, self.signs = _Labels(), _Labels()
        # the zone's slack and stiffness (one zone, the paper's e and k3; NaN otherwise)
        self.e = float(z.slack[0]) if z.count == 1 else (0.0 if z.count == 0 else math.nan)
        self.k3 = float(z.above[0]) if z.count == 1 else (0.0 if z.count == 0 else math.nan)

    def with_slack(self, params) -> "ScreenSystem":
        """The system of ``params``, which differ from this system's in ``panels.slack`` alone: the
        screen and the regions' modes shared, the slacks and static offsets new (a continuation in
        the slack makes one a step); built anew where sharing does not apply."""
        screen = self.screen.with_slack(params)
        core = None if screen is None else self.core.with_slack(screen.zones.slack)
        if core is None:
            return system_of(params)
        new = copy.copy(self)
        new.screen, new.params, new.core = screen, params, core
        z = screen.zones
        new.e = float(z.slack[0]) if z.count == 1 else (0.0 if z.count == 0 else math.nan)
        return new

    def _region_name(self, code: int) -> str:
        if self.screen.zones.count == 1:
            return f"region {code - 1:+d} of the {self.screen.title}"
        return f"region {code} of the {self.screen.title}"

    @property
    def regions(self) -> dict:
        """Every computed region by its label (:class:`_Region`)."""
        c = self.core
        out = {}
        for k in range(len(c.ready)):
            if c.ready[k]:
                s = self.signs[k]
                out[s] = _Region(s=s, K=c.Kr[k], lam=c.lam[k], V=c.V[k], Vinv=c.Vinv[k], static=c.static[k],
                                 shortest_period=float(c.shortest[k]))
        return out

    def state_matrix(self, K: np.ndarray) -> np.ndarray:
        """A = [[0, I], [-M^-1 K, -M^-1 C]] for the stiffness K [1/s, 1/s^2]."""
        return self.core.state_matrix(K)

    def panel_force(self, x2):
        """One dead zone's force on its row, eq. (10) with its k3 and e [N] (the paper's Fk(x2))."""
        from ..physics import panel_force

        return panel_force(x2, self.k3, self.e)


def system_of(model) -> ScreenSystem:
    """The :class:`ScreenSystem` of a Params, a Screen or a ScreenSystem (kept for equal parameters)."""
    if isinstance(model, ScreenSystem):
        return model
    return _system(as_screen(model))


@functools.lru_cache(maxsize=128)
def _system(screen: Screen) -> ScreenSystem:
    return ScreenSystem(screen)


@dataclass(frozen=True, eq=False)
class _Segment:
    """A piece of trajectory in one region: y(t) from (P1) for t0 <= t <= t1."""

    s: int
    t0: float
    t1: float
    c: np.ndarray  # V^-1 (y(t0) - y_p(t0)), complex (n,)


class PeriodMap:
    """The period map y(0) -> y(T) of a screen at one frequency, in closed form.

    The work is done by the compiled kernel (:mod:`vffs_mj.exact.kernel`) on the system's general
    form (:class:`~vffs_mj.exact.piecewise.PeriodMapCore`); this class keeps the screen's names.

    Parameters
    ----------
    system : ScreenSystem, Screen or Params
    omega : float
        Excitation frequency w [rad/s].
    """

    def __init__(self, system, omega: float):
        omega = frequency(omega)
        system = system_of(system)
        self.system = system
        self.omega = omega
        self.T = 2 * math.pi / omega
        self.core = PeriodMapCore(system.core, omega)
        self._sign = system.signs

    @functools.cached_property
    def weights(self) -> np.ndarray:
        """1 on the coordinates, 1/w on their rates (see :meth:`scale`)."""
        m = self.system.core.m
        return np.concatenate([np.ones(m), np.full(m, 1.0 / self.omega)])

    @functools.cached_property
    def guess_size(self) -> float:
        """The weighted norm of :meth:`guess`, the scale of the relative residuals [m]."""
        return float(np.linalg.norm(self.weights * self.guess()))

    @property
    def Y(self) -> dict:
        """Complex amplitudes (X, i w X) of the particular solution of each computed region [m, m/s]."""
        return {self._sign[k]: self.core.Y[k] for k in range(len(self.core.ready)) if self.core.ready[k]}

    @property
    def step(self) -> dict:
        """Sampling step of each computed region [s]: 1/12 of the shortest of its modes' and the excitation's periods."""
        return {self._sign[k]: float(self.core.step[k]) for k in range(len(self.core.ready)) if self.core.ready[k]}

    # --- closed form (P1) ------------------------------------------------------------------
    def _code(self, s) -> int:
        k = self.system.codes[s]
        if not self.core.ready[k]:
            self.core._add(k)
        return k

    def particular(self, s: int, t: float) -> np.ndarray:
        """y_p(t) of the region labelled s [m, m/s]."""
        k = self._code(s)
        return (self.core.Y[k] * cmath.exp(1j * self.omega * t)).imag + self.system.core.static[k]

    def _state(self, seg: _Segment, t: float) -> np.ndarray:
        k = self._code(seg.s)
        c = self.system.core
        E = np.exp(c.lam[k] * (t - seg.t0))
        return self.particular(seg.s, t) + (c.V[k] @ (E * seg.c)).real

    # --- the period map ----------------------------------------------------------------------
    def flow(self, y0, record: bool = False, t_start: float = 0.0, t_end: float | None = None):
        """Integrate from y(t_start) = y0 to t_end (default: one period from phase 0) in closed form.

        Parameters
        ----------
        y0 : array_like (2m,)
            State (q, q') at t_start [m, m/s].
        record : bool
            Also return the segments.
        t_start, t_end : float
            Start and end time [s]; t_end defaults to T.

        Returns
        -------
        yT : ndarray (2m,)
            y(t_end).
        Phi : ndarray (2m, 2m)
            d y(t_end) / d y0 (product of transition matrices): the monodromy for a period.
        segments : list of _Segment, only with ``record``.

        Raises
        ------
        SimulationError
            For a state that is not finite, or more than 10,000 switches.
        """
        t_end = self.T if t_end is None else float(t_end)
        y, Phi, segs = self.core.run(y0, float(t_start), t_end, record)
        if record:
            return y, Phi, self._segments(segs)
        return y, Phi

    def _segments(self, segs) -> list:
        r, t0, t1, c = segs
        sign = self._sign
        return [_Segment(s=sign[int(k)], t0=float(a), t1=float(b), c=cc) for k, a, b, cc in zip(r, t0, t1, c)]

    def shoot(self, y0, symmetric: bool = False):
        """The map whose fixed points are the periodic orbits, and its Jacobian.

        Parameters
        ----------
        y0 : array_like (2m,)
        symmetric : bool
            False: the period map P(y0) = y(T), Jacobian the monodromy Phi. True: the half-period
            map H(y0) = -y(T/2), Jacobian -Phi_half, whose fixed points are the orbits with the
            odd symmetry y(t + T/2) = -y(t) (of a symmetric screen only).
        """
        if symmetric:
            yh, Ph, _ = self.core.run(y0, 0.0, 0.5 * self.T, False)
            return -yh, -Ph
        y, Phi, _ = self.core.run(y0, 0.0, self.T, False)
        return y, Phi

    def shoot_pair(self, y0, h: float, symmetric: bool = False):
        """:meth:`shoot` at w, and the map's value at w + h [rad/s] from the same state (one compiled call):
        (G, DG, G_h), for the frequency derivative of the continuation."""
        y, Phi, y2 = self.core.shoot_pair(y0, h, symmetric)
        if symmetric:
            return -y, -Phi, -y2
        return y, Phi, y2

    def orbit(self, y0, iterations: int = 0, converged: bool = True, residual: float = math.nan):
        """The :class:`PeriodicOrbit` through the fixed point y0 (:func:`orbit_from_state`)."""
        return orbit_from_state(self, y0, iterations=iterations, converged=converged, residual=residual)

    def guess(self) -> np.ndarray:
        """A starting state: the harmonic response with every panel slack at phase 0, with the static offset
        (eq. 13 for the paper's screen)."""
        k = self.system.slack_code
        if not self.core.ready[k]:
            self.core._add(k)
        return self.core.Y[k].imag + self.system.core.static[k]

    def scale(self, y0=None) -> np.ndarray:
        """Weights (1, ..., 1, 1/w, ..., 1/w) that make velocities comparable with displacements."""
        return self.weights


ORBIT_COLUMNS = ("phase_rad", "time_s", "x1_mm", "x2_mm", "v1_mm_s", "v2_mm_s", "a1_g", "a2_g", "panel_force_N",
                 "region")
"""First columns of ``orbit.csv``: one period of an orbit, sampled at the exciter phase ``w t``;
``x1``, ``x2`` the main frame's and the relative displacement along the deck, ``panel_force_N``
the panels' force on x2 (Fk(x2) of eq. 10 for the paper's screen), ``region`` the region's label
(one dead zone: -1, 0 or +1 for x2 < -e, slack, x2 > e). A screen with more coordinates adds one
column each (:func:`vffs_mj.results.coordinate_columns`)."""


@dataclass(frozen=True, eq=False)
class PeriodicOrbit(Result):
    """One T-periodic response of a screen, T = 2 pi / w.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one period sampled 256
    times (:data:`ORBIT_COLUMNS`, then the screen's other coordinates); ``write(out)`` makes
    ``orbit.csv`` and ``orbit.png``. Made by :func:`periodic_orbit`; each parameter is kept as the
    attribute of the same name.

    Parameters
    ----------
    omega : float
        Excitation frequency w [rad/s].
    state0 : ndarray (2m,)
        (q, q') at exciter phase 0 (w t = 0) [m, m/s; rad, rad/s]: (x1, x2, v1, v2) for the paper's
        screen, (x1, w1, theta1, x2, w2, theta2) and their rates for the planar one.
    B1, B2 : float
        Exact half peak-to-peak of x1 and x2 [m].
    B1_h1, B2_h1 : float
        Amplitudes of the first harmonics, x = B_h1 sin(w t - beta) + ... [m].
    beta1, beta2 : float
        Phase lags of the first harmonics behind the exciter force, in (-pi, pi] [rad].
    harmonics : ndarray (2, 3)
        Amplitudes of the harmonics at w, 2w, 3w; row 0 x1, row 1 x2 [m].
    multipliers : ndarray (2m,) complex
        Floquet multipliers, eigenvalues of the monodromy, sorted by decreasing modulus.
    monodromy : ndarray (2m, 2m)
        d y(T) / d y(0).
    stable : bool
        Newton converged and all ``|mu| < 1 - STABILITY_MARGIN``.
    max_multiplier : float
        Largest ``|mu|``.
    switch_times : tuple of float
        Instants in [0, T) at which the region changes [s].
    regions : tuple of int
        Label of each segment's region (one zone: -1 x2 < -e, 0 slack, +1 x2 > e), in time order.
    asymmetry : float
        ``|y(T/2) + y(0)| / |y(0)|`` in the weighted norm of :meth:`PeriodMap.scale`; zero for an
        orbit with the odd symmetry.
    half_monodromy : ndarray (2m, 2m)
        d y(T/2) / d y(0). For a symmetric orbit the monodromy is its square and the
        multipliers are the squares of its eigenvalues (see :func:`newton`).
    iterations : int
        Newton iterations.
    converged : bool
        Whether Newton met the tolerance.
    residual : float
        Relative weighted residual ``|P(y0) - y0| / |y0|`` at ``state0``.
    params : Params
        The parameters of the orbit.
    hi, lo : ndarray (m,)
        The exact largest and smallest value of each coordinate over the period.
    coef : ndarray (m, 3) complex
        Complex Fourier coefficients of each coordinate at w, 2w, 3w.

    Notes
    -----
    The orbit solves the screen's equations exactly: the system is linear in each region of the
    panels' force, so the period is the closed form (P1) of :mod:`vffs_mj.exact.periodic` segment
    by segment, and the Floquet multipliers are the eigenvalues of the product of the segments'
    transition matrices.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> orbit = vf.periodic_orbit(vf.Params.preset("paper"), 100.0)
    >>> orbit.converged, orbit.stable
    (True, True)
    """

    omega: float
    state0: np.ndarray
    B1: float
    B2: float
    B1_h1: float
    B2_h1: float
    beta1: float
    beta2: float
    harmonics: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    stable: bool
    max_multiplier: float
    switch_times: tuple
    regions: tuple
    asymmetry: float
    half_monodromy: np.ndarray
    iterations: int
    converged: bool
    residual: float
    params: Params = field(repr=False)
    hi: np.ndarray | None = field(default=None, repr=False)
    lo: np.ndarray | None = field(default=None, repr=False)
    coef: np.ndarray | None = field(default=None, repr=False)

    CSV_NAME = "orbit.csv"
    PNG_NAME = "orbit.png"
    SAMPLES = 256
    """Samples of the period in the table and the figure."""

    @property
    def period(self) -> float:
        """T = 2 pi / w [s]."""
        return 2 * math.pi / self.omega

    @property
    def screen(self) -> Screen:
        """The orbit's screen model."""
        return as_screen(self.params)

    def amplitude(self, coordinate: str) -> float:
        """Half the peak-to-peak of one coordinate by name (e.g. ``theta1``) [m or rad]."""
        i = self.screen.coordinates.index(coordinate)
        return 0.5 * float(self.hi[i] - self.lo[i])

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``orbit.csv`` (:data:`ORBIT_COLUMNS`, then the screen's other coordinates)."""
        from ..results import coordinate_columns

        return (*ORBIT_COLUMNS, *coordinate_columns(self.screen))

    def table_rows(self) -> list[dict]:
        """One period at :attr:`SAMPLES` instants, from the closed form (:func:`orbit_time_series`)."""
        from ..results import coordinate_values

        ts = orbit_time_series(self, n=self.SAMPLES)
        cols = (self.omega * ts.t, ts.t, ts.x1 * 1e3, ts.x2 * 1e3, ts.v1 * 1e3, ts.v2 * 1e3, ts.a1 / G, ts.a2 / G,
                ts.panel_force)
        extra = coordinate_values(self.screen, ts.q)
        names = self.table_columns()[len(ORBIT_COLUMNS):]
        return [{**dict(zip(ORBIT_COLUMNS, (f"{v:.9g}" for v in row))), "region": int(r),
                 **{c: f"{x:.9g}" for c, x in zip(names, ex)}}
                for *row, r, ex in zip(*cols, ts.region, extra)]

    def plot(self, ax=None):
        """x1, x2 and the panels' force over one period; returns the figure (``ax``: two Axes)."""
        from ..plotting import plot_orbit

        return plot_orbit(self, orbit_time_series(self, n=self.SAMPLES), axes=ax)

    def summary(self) -> str:
        """Amplitudes, stability, switches per period and, if so, that Newton did not converge."""
        kind = "stable" if self.stable else "unstable"
        note = "" if self.converged else f"; NOT converged (residual {self.residual:.2g})"
        return (f"w = {self.omega:g} rad/s: B1 = {self.B1 * 1e3:.4g} mm, B2 = {self.B2 * 1e3:.4g} mm, {kind} "
                f"(largest |mu| {self.max_multiplier:.4g}), {len(self.switch_times)} switches per period{note}\n")

    def __repr__(self) -> str:
        """One line: frequency, amplitudes, stability."""
        return (f"<PeriodicOrbit at w = {self.omega:g} rad/s: B1 {self.B1 * 1e3:.4g} mm, B2 {self.B2 * 1e3:.4g} mm, "
                f"{'stable' if self.stable else 'unstable'}, |mu|max {self.max_multiplier:.3g}"
                + ("" if self.converged else ", not converged") + ">")

    @property
    def B1_h2(self) -> float:
        """Amplitude of the harmonic of x1 at 2w [m] (``harmonics[0, 1]``)."""
        return float(self.harmonics[0, 1])

    @property
    def B1_h3(self) -> float:
        """Amplitude of the harmonic of x1 at 3w [m] (``harmonics[0, 2]``)."""
        return float(self.harmonics[0, 2])

    @property
    def B2_h2(self) -> float:
        """Amplitude of the harmonic of x2 at 2w [m] (``harmonics[1, 1]``)."""
        return float(self.harmonics[1, 1])

    @property
    def B2_h3(self) -> float:
        """Amplitude of the harmonic of x2 at 3w [m] (``harmonics[1, 2]``)."""
        return float(self.harmonics[1, 2])


def newton(pmap, y0, tol: float = 1e-12, max_iter: int = 30, symmetric: bool = False):
    """Newton shooting on G(y0) = y0 at fixed w, G the period map (or the half-period map).

    Parameters
    ----------
    pmap : PeriodMap
        Or any map with its ``shoot``, ``scale`` and ``guess`` (the engines' difference maps).
    y0 : array_like (2m,)
        Starting guess.
    tol : float
        Relative tolerance on the weighted Newton step.
    max_iter : int
    symmetric : bool
        Shoot on the half-period map (symmetric orbits of a symmetric screen only), see
        :meth:`PeriodMap.shoot`.

    Returns
    -------
    y0 : ndarray (2m,)
    jacobian : ndarray (2m, 2m)
        Jacobian of G at the returned state.
    iterations : int
    converged : bool
    residual : float
        Relative weighted residual |G(y0) - y0| / |y0| at the returned state.

    Notes
    -----
    For a symmetric orbit y(T/2) = -y(0) and the variational equation along the second half is
    the same as along the first (the Jacobian of an odd vector field is even), so the monodromy
    is Phi_half^2 and DH = -Phi_half: a fixed point of H is regular where no eigenvalue of
    Phi_half equals -1, i.e. away from folds of symmetric orbits. An eigenvalue +1 of
    Phi_half is a multiplier +1 of the full map that H does not see: the symmetry-breaking
    pitchfork.
    """
    D = pmap.scale(None)
    ref = max(np.linalg.norm(D * pmap.guess()), 1e-300)
    y = np.array(y0, dtype=float)
    residual = math.inf
    I = np.eye(len(y))
    for it in range(1, max_iter + 1):
        yT, Phi = pmap.shoot(y, symmetric)
        r = yT - y
        size = max(np.linalg.norm(D * y), ref)
        residual = np.linalg.norm(D * r) / size
        if not math.isfinite(residual):
            return y, Phi, it, False, residual
        try:
            dy = np.linalg.solve(Phi - I, -r)
        except np.linalg.LinAlgError:
            return y, Phi, it, False, residual
        y = y + dy
        if np.linalg.norm(D * dy) <= tol * size:
            yT, Phi = pmap.shoot(y, symmetric)
            residual = np.linalg.norm(D * (yT - y)) / max(np.linalg.norm(D * y), ref)
            return y, Phi, it, residual <= 1e3 * tol, residual
    return y, Phi, max_iter, False, residual


def periodic_orbit(params, omega: float, state0=None, tol: float = 1e-12,
                   max_iter: int = 40, symmetric: bool = False) -> PeriodicOrbit:
    """The exact T-periodic response at w by Newton shooting.

    Parameters
    ----------
    params : Params or Screen
        The screen (the paper's eq. 9-10, or any screen model of :mod:`vffs_mj.screens`).
    omega : float
        Excitation frequency [rad/s].
    state0 : array_like (2m,), optional
        Starting guess at phase 0 [m, m/s]; default the harmonic response with every panel slack
        (eq. 13), with the static offset.
    tol : float
        Relative tolerance on the Newton step (weighted norm, see :meth:`PeriodMap.scale`).
    max_iter : int
        Most Newton iterations.
    symmetric : bool
        Look for an orbit with the odd symmetry only (half-period shooting, see :func:`newton`);
        a screen without the symmetry (gravity, one-sided zones) refuses it.

    Returns
    -------
    PeriodicOrbit
        Check ``converged``: a failed Newton iteration is returned with ``converged=False``.

    Raises
    ------
    ParamError
        For a frequency that is not finite and positive, a defective region, or ``symmetric`` on a
        screen without the symmetry.
    SimulationError
        When a trial state is not finite or a period has more than 10,000 switches.

    Notes
    -----
    The screen's equations are linear in each region of the panel force, so the period map is
    evaluated in closed form (P1) of :mod:`vffs_mj.exact.periodic`, segment by segment between
    the switching instants, and its Jacobian is the product of the segments' transition matrices
    (identity saltation, because the panels' force is continuous). Newton's iteration
    (Phi - I) dy = y0 - P(y0) then converges quadratically; the amplitudes, harmonics and
    multipliers of the returned orbit are evaluated at its state.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> orbit = vf.periodic_orbit(vf.Params.preset("paper"), 100.0)
    >>> print(orbit.summary())  # doctest: +SKIP
    """
    pmap = PeriodMap(params, omega)
    if symmetric and not pmap.system.symmetric:
        raise ParamError(f"symmetric = True: the {pmap.system.screen.title} has no odd symmetry (gravity, or a dead "
                         "zone pulling differently on its two sides); shoot on the full period map", "symmetric")
    y0 = pmap.guess() if state0 is None else np.asarray(state0, dtype=float)
    if y0.shape != (2 * pmap.system.core.m,):
        raise ParamError(f"state0 of shape {y0.shape}: the {pmap.system.screen.title} has {2 * pmap.system.core.m} "
                         "states (its coordinates and their rates)", "state0")
    y, _, it, ok, res = newton(pmap, y0, tol, max_iter, symmetric)
    return orbit_from_state(pmap, y, iterations=it, converged=ok)


def orbit_from_state(pmap: PeriodMap, y0, iterations: int = 0, converged: bool = True,
                     residual: float = math.nan) -> PeriodicOrbit:
    """Build the :class:`PeriodicOrbit` through y0 (amplitudes, harmonics, multipliers).

    Parameters
    ----------
    pmap : PeriodMap
    y0 : array_like (2m,)
        A fixed point of the period map (as returned by Newton).
    iterations, converged, residual
        Newton's record, copied into the result.
    """
    y0 = np.asarray(y0, dtype=float)
    return _orbit(pmap, y0, pmap.core.orbit(y0, _HARMONICS), iterations, converged, residual)


def _orbit_and_segments(pmap: PeriodMap, y0, iterations: int = 0, converged: bool = True,
                        residual: float = math.nan):
    """:func:`orbit_from_state` and the segments of its period (for :func:`orbit_time_series`)."""
    y0 = np.asarray(y0, dtype=float)
    data = pmap.core.orbit(y0, _HARMONICS)
    return _orbit(pmap, y0, data, iterations, converged, residual), pmap._segments(data[4])


def _orbit(pmap: PeriodMap, y0: np.ndarray, data, iterations, converged, residual) -> PeriodicOrbit:
    """The :class:`PeriodicOrbit` from the compiled kernel's record of its period (``core.orbit``)."""
    y_half, Phi_half, yT, Phi_second, (codes, starts, _, _), hi, lo, coef = data
    Phi = Phi_second @ Phi_half
    signs = pmap.system.signs
    screen = pmap.system.screen
    i, j = screen.main, screen.relative
    regions, switches, last = [], [], None
    for code, t0 in zip(codes.tolist(), starts.tolist()):
        if code != last:
            if last is not None:
                switches.append(t0)
            regions.append(signs[code])
            last = code
    D = pmap.weights
    size = max(float(np.linalg.norm(D * y0)), pmap.guess_size, 1e-300)
    if math.isnan(residual):
        residual = float(np.linalg.norm(D * (yT - y0))) / size
    mu = np.linalg.eigvals(Phi)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    mmax = float(np.abs(mu).max())
    coef = np.asarray(coef)
    harm = 2 * np.abs(coef[[i, j]])
    beta = []
    for row in (i, j):
        b = float(-cmath.phase(1j * coef[row, 0]))
        beta.append(b + 2 * math.pi if b <= -math.pi else b)
    hi, lo = np.asarray(hi, dtype=float), np.asarray(lo, dtype=float)
    return PeriodicOrbit(
        omega=pmap.omega,
        state0=y0.copy(),
        B1=0.5 * float(hi[i] - lo[i]),
        B2=0.5 * float(hi[j] - lo[j]),
        B1_h1=float(harm[0, 0]),
        B2_h1=float(harm[1, 0]),
        beta1=beta[0],
        beta2=beta[1],
        harmonics=harm,
        multipliers=mu,
        monodromy=Phi,
        # An orbit Newton did not converge to is no orbit: it is never flagged stable.
        stable=bool(converged and mmax < 1.0 - STABILITY_MARGIN),
        max_multiplier=mmax,
        switch_times=tuple(switches),
        regions=tuple(regions),
        half_monodromy=Phi_half,
        asymmetry=float(np.linalg.norm(D * (y_half + y0))) / size,
        iterations=int(iterations),
        converged=bool(converged),
        residual=float(residual),
        params=pmap.system.params,
        hi=hi.copy(),
        lo=lo.copy(),
        coef=coef.copy(),
    )


@dataclass(frozen=True, eq=False)
class OrbitTimeSeries(AlongDeck):
    """One period of a periodic orbit sampled on t = 0, T/n, ..., (n-1) T/n.

    Attributes
    ----------
    t : ndarray [s]
    q, v, a : ndarray (n, m)
        The coordinates, their rates and accelerations.
    panel_force : ndarray
        The panels' force on x2 (Fk(x2) of eq. 10 for the paper's screen) [N].
    region : ndarray of int
        The region's label at each sample.
    main, relative : int
        The indices of x1 and x2 in q.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    panel_force: np.ndarray
    region: np.ndarray
    main: int = 0
    relative: int = 1

    @property
    def a1(self) -> np.ndarray:
        return self.a[:, self.main]

    @property
    def a2(self) -> np.ndarray:
        return self.a[:, self.relative]


def _samples(pmap: PeriodMap, segments, n: int):
    """(t, states, region codes at the samples) of one period from its segments."""
    system = pmap.system
    t = np.arange(n) * (pmap.T / n)
    codes = system.codes
    seg_r = np.array([codes[seg.s] for seg in segments], dtype=np.int64)
    seg_t0 = np.array([seg.t0 for seg in segments])
    seg_t1 = np.array([seg.t1 for seg in segments])
    seg_c = np.array([seg.c for seg in segments], dtype=complex).reshape(len(segments), -1)
    core = system.core
    Y, at = kernel.api.sample_states(seg_r, seg_t0, seg_t1, seg_c, pmap.omega, core.lam, core.V, core.static,
                                     pmap.core.Y, t)
    return t, Y, at


def orbit_time_series(orbit: PeriodicOrbit, n: int = 256, pmap: PeriodMap | None = None,
                      segments=None) -> OrbitTimeSeries:
    """Sample one period of ``orbit`` from the closed form (P1).

    Parameters
    ----------
    orbit : PeriodicOrbit
    n : int
        Number of samples (the end point t = T, equal to t = 0, is left out).
    pmap, segments : optional
        The orbit's period map and the segments of its period, when the caller has them (they
        are computed otherwise).

    Returns
    -------
    OrbitTimeSeries

    Notes
    -----
    The states are the closed form (P1) of each segment; the accelerations follow from the
    equations of motion, M q'' = f w^2 sin(w t) + g - C q' - K q - sum_p h_p F_p(h_p . q)
    (:meth:`vffs_mj.screens.Screen.accelerations`).
    """
    if pmap is None:
        pmap = PeriodMap(orbit.params, orbit.omega)
    if segments is None:
        _, _, segments = pmap.flow(orbit.state0, record=True)
    screen = pmap.system.screen
    t, Y, at = _samples(pmap, segments, n)
    m = screen.m
    q, v = Y[:, :m], Y[:, m:]
    acc = screen.accelerations(orbit.omega, t, q, v)
    region = np.array([pmap.system.signs[int(k)] for k in at])
    force = (screen.panel_forces(screen.stretch(q)) @ screen.rows)[:, screen.relative] if screen.n_panels \
        else np.zeros(n)
    return OrbitTimeSeries(t=t, q=q, v=v, a=acc, panel_force=force, region=region, main=screen.main,
                           relative=screen.relative)


def orbit_motion(orbit: PeriodicOrbit, n: int = 720, pmap: PeriodMap | None = None, segments=None) -> Motion:
    """One period of ``orbit`` as a :class:`~vffs_mj.screens.Motion`: ``n`` samples of the closed form,
    the exact extremes of every coordinate and the exact fraction of the period each panel pulls.

    The fractions come from the segments: panel p of dead zone z with sign s pulls while the zone's
    state is s (:class:`~vffs_mj.screens.DeadZones`).
    """
    if pmap is None:
        pmap = PeriodMap(orbit.params, orbit.omega)
    if segments is None:
        _, _, segments = pmap.flow(orbit.state0, record=True)
    screen = pmap.system.screen
    t, Y, _ = _samples(pmap, segments, n)
    m = screen.m
    q, v = Y[:, :m], Y[:, m:]
    acc = screen.accelerations(orbit.omega, t, q, v)
    core = pmap.system.core
    zones = screen.zones
    pulling = np.zeros(screen.n_panels)
    any_pull = 0.0
    if core.P:
        codes = np.array([pmap.system.codes[seg.s] for seg in segments], dtype=np.int64)
        dur = np.array([seg.t1 - seg.t0 for seg in segments]) / pmap.T
        states = core.signs[codes]  # (segments, zones) in {-1, 0, +1}
        any_pull = float(dur[np.any(states != 0, axis=1)].sum())
        kept = [z for z in range(zones.count) if zones.slack[z] != 0.0]
        for col, z in enumerate(kept):
            for p, sign in zones.members[z]:
                pulling[p] = float(dur[states[:, col] == sign].sum())
        for z in range(zones.count):  # a zone without slack always pulls on its side of the stretch
            if zones.slack[z] == 0.0:
                for p, sign in zones.members[z]:
                    stretch = q @ screen.rows[p]
                    pulling[p] = float(np.mean(stretch > 0.0))
    elif screen.n_panels:
        stretch = screen.stretch(q)
        pulling = (stretch > screen.slack).mean(axis=0)
        any_pull = float(np.mean(np.any(stretch > screen.slack, axis=1)))
    return Motion(omega=orbit.omega, t=t, q=q, v=v, a=acc, hi=orbit.hi, lo=orbit.lo, pulling=pulling,
                  any_pulling=any_pull)
