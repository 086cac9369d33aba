"""The continuation's events: bifurcations and grazing detected between two accepted points of a
curve, located on its arclength (see :mod:`vffs_mj.exact.continuation`).

Events between two accepted points are detected from test functions and located by regula
falsi (Illinois) or bisection on the arclength, each trial point being corrected on the
arclength hyperplane of :mod:`vffs_mj.exact.corrector`:

* fold (turning point): the lam-component of the tangent changes sign; there a real multiplier
  goes through +1, so det(Phi - I) changes sign as well;
* symmetry breaking (pitchfork): det(Phi_half - I) changes sign (symmetric runs), or
  det(Phi - I) changes sign while lam does not turn back (full-period runs);
* period doubling: det(Phi + I) changes sign (a real multiplier through -1);
* Neimark-Sacker: a complex pair of multipliers crosses the unit circle (the test is
  max |mu| - 1 over the complex multipliers; it jumps where a pair turns real, so a sign change
  counts only where the located point brings it to zero, see ``NS_RESIDUAL``);
* grazing: the cyclic sequence of regions of the orbit changes (an extreme of x2 touches +-e).
  When the stability differs on the two sides of the located grazing point, the multipliers
  have jumped across the unit circle there (the period map is only C^1 at grazing, with a
  square-root-like singularity of its derivative): the event is flagged ``stability_change``
  and the sign changes of the smooth test functions across it are attributed to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .periodic import newton
from .corrector import ArclengthCurve, ContinuationSettings, CurvePoint, region_signature

__all__ = ["BIFURCATION_TYPES", "Bifurcation", "EventTracer", "point_stable"]

BIFURCATION_TYPES = ("fold", "period_doubling", "neimark_sacker", "symmetry_breaking", "grazing")



@dataclass(frozen=True, eq=False)
class Bifurcation:
    """A located event on a continued curve.

    Attributes
    ----------
    type : str
        One of "fold", "period_doubling", "neimark_sacker", "symmetry_breaking", "grazing"
        (:data:`BIFURCATION_TYPES`); "fold_unresolved" on the MuJoCo model's curve, a fold of a
        pair its step does not tell apart (:func:`vffs_mj.mj.periodic.refine_stability`).
    omega : float
        Excitation frequency [rad/s].
    value : float
        The continued value (w itself, or the parameter) at the event.
    B1, B2 : float
        Exact amplitudes (half peak-to-peak) there [m].
    multipliers : ndarray (4,) complex
        Floquet multipliers at the located point.
    index : int
        The event lies between rows ``index`` and ``index + 1`` of the curve.
    stability_change : bool
        The orbit's stability differs on the two sides of the event.
    detail : str
        For grazing: what the multipliers did across it ("+1", "-1", "complex", or the type of
        the smooth crossing attributed to the grazing), and "not located to tolerance" when the
        bisection could not shrink the bracket (the event then lies between rows ``index`` and
        ``index + 1`` only). For neimark_sacker: "not located to tolerance" when the stability
        changes between the two rows and the NS test changes sign there, but jumps (a complex
        pair turns real off the unit circle) instead of crossing zero: the step holds a crossing
        it does not resolve, and the reported point and multipliers are not on it.
    """

    type: str
    omega: float
    value: float
    B1: float
    B2: float
    multipliers: np.ndarray
    index: int
    stability_change: bool
    detail: str = ""



def point_stable(p: CurvePoint) -> bool:
    return p.orbit.stable


def _ns_test(p: CurvePoint) -> float:
    mu = p.orbit.multipliers
    cplx = mu[np.abs(mu.imag) > 1e-9 * np.abs(mu)]
    return float(np.abs(cplx).max() - 1.0) if len(cplx) else math.nan


NS_RESIDUAL = 1e-3
"""A sign change of the Neimark-Sacker test is reported only where the located point brings the
test below this fraction of its larger end value. The test jumps where a complex pair turns
into two real multipliers (or two reals into a pair) off the unit circle; across such a jump
it changes sign with no pair crossing the circle, and the regula falsi converges onto the jump,
where the test keeps the size of the jump. Measured before this check on the 99 located sign
changes of the screens of ``analysis/neimark_sacker.py --search`` with 0.3 to 0.01 x the paper's
damping (192 screens): 89 crossings, at most 4.5e-6 of the larger end value; 3 jumps, at least
0.04; 7 located points without a complex pair."""


def _ns_crossing(p: CurvePoint, fa: float, fb: float) -> bool:
    """Whether the point located for a sign change (fa, fb) of the NS test is a crossing of the
    unit circle by a complex pair, not a jump of the test."""
    f = _ns_test(p)
    return math.isfinite(f) and abs(f) <= NS_RESIDUAL * max(abs(fa), abs(fb))


def _tests(p: CurvePoint) -> dict:
    return {"fold": p.tangent[-1], "+1": p.det_minus, "-1": p.det_plus, "sb": p.det_sb,
            "ns": _ns_test(p)}


class EventTracer:
    def __init__(self, curve: ArclengthCurve, name: str, settings: ContinuationSettings):
        self.curve = curve
        self.name = name
        self.settings = settings
        self.points: list[CurvePoint] = []
        self.events: list[Bifurcation] = []
        self.target_values = np.array([])  # values at which every orbit is wanted
        self.targets = np.array([])  # the same, scaled
        self.hits: list = []  # (target index, PeriodicOrbit or None)

    def targets_between(self, la: float, lb: float):
        """Indices of the targets t with la < t <= lb or lb <= t < la (each crossing once)."""
        t = self.targets
        lo, hi = min(la, lb), max(la, lb)
        if lb >= la:
            return np.nonzero((t > lo) & (t <= hi))[0]
        return np.nonzero((t >= lo) & (t < hi))[0]

    def hit(self, a: CurvePoint, z_b, s_b: float, k: int):
        """Record the orbit at target k (None when it cannot be polished)."""
        value = float(self.target_values[k])
        y = self.intersect(a, z_b, s_b, value / self.curve.L)
        if y is None:
            self.hits.append((k, None))
            return
        pm = self.curve.pmap(value)
        self.hits.append((k, pm.orbit(y)))

    # --- trial points between two accepted ones ------------------------------------------------
    def _trial(self, a: CurvePoint, s: float):
        res = self.curve.correct(a.z + s * a.tangent, a.tangent)
        if res is None:
            return None
        z, J, _ = res
        return self.curve.point(z, J, a.tangent)

    def _locate(self, a: CurvePoint, b_s: float, f, fa: float, fb: float):
        """Regula falsi (Illinois) on s in (0, b_s) for the continuous test f(point)."""
        lo, hi = 0.0, b_s
        best = None
        tol = self.settings.locate_tol * b_s
        for _ in range(60):
            if hi - lo <= tol:
                break
            s = hi - fb * (hi - lo) / (fb - fa) if fb != fa and np.isfinite(fa * fb) else 0.5 * (lo + hi)
            if not (lo < s < hi):
                s = 0.5 * (lo + hi)
            p = self._trial(a, s)
            if p is None:
                break
            fs = f(p)
            best = p
            if not math.isfinite(fs):
                s_mid = 0.5 * (lo + hi)
                p = self._trial(a, s_mid)
                if p is None or not math.isfinite(f(p)):
                    break
                s, fs, best = s_mid, f(p), p
            if fs == 0.0:
                break
            if np.signbit(fs) == np.signbit(fa):
                lo, fa = s, fs
                fb = fb / 2
            else:
                hi, fb = s, fs
                fa = fa / 2
        return best

    def _locate_grazing(self, a: CurvePoint, b: CurvePoint, b_s: float):
        """Bisection on s for the change of the region sequence.

        The trial points are corrected but not evaluated in full (only their region sequence);
        the two points that bracket the grazing are. Returns (left, right, s_left, s_right).
        """
        lo, hi = 0.0, b_s
        z_lo = z_hi = None
        tol = self.settings.locate_tol * b_s
        curve = self.curve
        for _ in range(60):
            if hi - lo <= tol:
                break
            s = 0.5 * (lo + hi)
            res = curve.correct(a.z + s * a.tangent, a.tangent)
            if res is None:
                break
            z, J, _ = res
            pm = curve.pmap(z[-1] * curve.L)
            _, _, segs = pm.flow(z[:-1] * curve.S, record=True)
            if region_signature(tuple(seg.s for seg in segs)) == a.signature:
                lo, z_lo = s, (z, J)
            else:
                hi, z_hi = s, (z, J)
        left = a if z_lo is None else curve.point(*z_lo, a.tangent)
        right = b if z_hi is None else curve.point(*z_hi, a.tangent)
        self._graze_located = hi - lo <= tol
        return left, right, lo, hi

    def _event(self, kind: str, p: CurvePoint, index: int, change: bool, detail: str = ""):
        o = p.orbit
        lam = p.z[-1] * self.curve.L
        self.events.append(Bifurcation(type=kind, omega=o.omega, value=float(lam), B1=o.B1, B2=o.B2,
                                       multipliers=o.multipliers, index=index,
                                       stability_change=change, detail=detail))

    def _smooth_events(self, a: CurvePoint, b: CurvePoint, s_b: float) -> list:
        """Events of the smooth test functions between a and b: a list of (type, point, detail).

        A sign change of the NS test whose located point is no crossing of the unit circle
        (:func:`_ns_crossing`: the test jumped) is dropped, unless the stability differs between
        a and b and no other event was found between them: then it is kept with the detail
        "not located to tolerance" (the step holds a change of stability through complex
        multipliers that it does not resolve).
        """
        ta, tb = _tests(a), _tests(b)
        found = []

        def crossed(key):
            fa, fb = ta[key], tb[key]
            return math.isfinite(fa) and math.isfinite(fb) and np.signbit(fa) != np.signbit(fb)

        fold = crossed("fold")
        checks = [("fold", fold, lambda q: q.tangent[-1], "fold"),
                  ("symmetry_breaking", crossed("sb") and (self.curve.symmetric or not fold),
                   lambda q: q.det_sb, "sb"),
                  ("period_doubling", crossed("-1"), lambda q: q.det_plus, "-1"),
                  ("neimark_sacker", crossed("ns"), _ns_test, "ns")]
        for kind, hit, f, key in checks:
            if hit:
                p = self._locate(a, s_b, f, ta[key], tb[key])
                if p is None:
                    continue
                if key != "ns" or _ns_crossing(p, ta[key], tb[key]):
                    found.append((kind, p, ""))
                elif point_stable(a) != point_stable(b) and not found:
                    found.append((kind, p, "not located to tolerance"))
        return found

    def intersect(self, a: CurvePoint, z_b: np.ndarray, s_b: float, target: float):
        """The state at lam = target (scaled) on the curve between a and z_b (a's step s_b).

        Newton at fixed lam from the linear interpolation first; when it fails or lands
        further from the interpolation than the two points are apart (another branch), regula
        falsi on the arclength with corrected trial points brings the start close enough.
        Returns the state y0 [m, m/s] or None.
        """
        curve = self.curve
        S = curve.S
        la, lb = a.z[-1], z_b[-1]
        frac = 0.5 if lb == la else (target - la) / (lb - la)
        guess = a.z[:-1] + frac * (z_b[:-1] - a.z[:-1])
        span = float(np.linalg.norm(z_b[:-1] - a.z[:-1]))
        pm = curve.pmap(target * curve.L)

        def polish(z4, near):
            y, _, _, ok, _ = newton(pm, z4 * S, symmetric=curve.symmetric, max_iter=12)
            if ok and np.linalg.norm(y / S - z4) <= near:
                return y
            return None

        y = polish(guess, span + 1e-12)
        if y is not None:
            return y
        lo, hi, flo, fhi = 0.0, s_b, la - target, lb - target
        for _ in range(40):
            s = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
            if not (lo < s < hi):
                s = 0.5 * (lo + hi)
            res = curve.correct(a.z + s * a.tangent, a.tangent)
            if res is None:
                return None
            z = res[0]
            f = z[-1] - target
            if abs(f) <= 1e-6 * (hi - lo) or abs(f) <= 1e-12 * max(1.0, abs(target)):
                return polish(z[:-1], max(10 * abs(f), 1e-9))
            if np.signbit(f) == np.signbit(flo):
                lo, flo = s, f
                fhi /= 2
            else:
                hi, fhi = s, f
                flo /= 2
        return None

    def _crossing_kind(self, a: CurvePoint, b: CurvePoint) -> str:
        ta, tb = _tests(a), _tests(b)
        kinds = []
        if np.signbit(ta["+1"]) != np.signbit(tb["+1"]):
            kinds.append("+1")
        if np.signbit(ta["-1"]) != np.signbit(tb["-1"]):
            kinds.append("-1")
        if point_stable(a) != point_stable(b) and not kinds:
            kinds.append("complex")
        return ",".join(kinds)

    def detect(self, a: CurvePoint, b: CurvePoint, s_b: float, index: int):
        """Locate every event between the accepted points a and b (b = a's step of s_b).

        A grazing point splits the interval: the smooth test functions are searched on either
        side of it. A stability change across the grazing bracket, or at a smooth crossing
        within ``grazing_window`` of arclength from it, is a grazing-induced loss (or gain) of
        stability: it is reported on the grazing event (``stability_change``, ``detail`` = what
        the multipliers crossed) instead of as a separate event.
        """
        if a.signature == b.signature:
            for kind, p, note in self._smooth_events(a, b, s_b):
                self._event(kind, p, index, point_stable(a) != point_stable(b), note)
            return
        left, right, s_lo, s_hi = self._locate_grazing(a, b, s_b)
        window = self.settings.grazing_window
        change = point_stable(left) != point_stable(right)
        detail = self._crossing_kind(left, right) if change else ""
        before = self._smooth_events(a, left, s_lo) if left is not a else []
        after = []
        if right is not b:
            s_rb = float(right.tangent @ (b.z - right.z))
            if s_rb > 0:
                after = self._smooth_events(right, b, s_rb)
        kept = []
        candidates = [("before", left, e) for e in before] + [("after", right, e) for e in after]
        for side, ref, (kind, p, note) in candidates:
            near = float(np.linalg.norm(p.z - ref.z)) <= window
            flips = point_stable(a if side == "before" else right) != point_stable(left if side == "before" else b)
            if near and kind != "fold" and flips:
                change = True
                detail = ",".join(x for x in (detail, kind) if x)
            else:
                kept.append((kind, p, side, note))
        for kind, p, side, note in kept:
            if side == "before":
                self._event(kind, p, index, point_stable(a) != point_stable(left), note)
        graze_point = left if point_stable(left) else right
        if not self._graze_located:
            # a trial point failed (e.g. a near-corner of the curve at the grazing point of a
            # stiff panel): the grazing lies between these two points only
            detail = ",".join(x for x in (detail, "not located to tolerance") if x)
        self._event("grazing", graze_point, index, change, detail)
        for kind, p, side, note in kept:
            if side == "after":
                self._event(kind, p, index, point_stable(right) != point_stable(b), note)


