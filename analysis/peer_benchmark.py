"""The peer in the benchmark: pyHarm's harmonic balance beside the exact periodic orbits, on one core.

    python analysis/peer_benchmark.py [--quick] [--out DIR] [--repeat N]

The peer is optional: ``pip install -e '.[peers]'`` (or ``pip install pyharm-os``). Without it the
script says so in one line, still times the exact method and writes its table.

What runs. The paper's screen and the strong case of Fig. 9 (e = 30 mm, k3 = 5e6 N/m), w from 50
to 150 rad/s, in this process pinned to one core (BLAS, OpenMP, numba and XLA limited to one
thread before numpy is imported):

(a) The exact method, ``continuation.continue_frequency(params, 50, 150)``: the continued curve of
    exact periodic orbits with their Floquet multipliers and bifurcations. Best of ``--repeat``
    after one untimed call (numba loads its compiled code on the first use).
(b) pyHarm (harmonic balance, alternating frequency-time evaluation of the panel force on 2048
    samples a period, tangent predictor, arclength corrector, scipy's hybrid Newton) with the
    harmonics 1, 3, ..., H for H = 3, 7 and 15: the odd ones only, since the orbits continued
    here have the odd symmetry x(t + T/2) = -x(t). Best of ``--repeat`` after one untimed
    warm-up run (pyHarm's numba kernels); a timed run is building the system and continuing.

How eq. (9)-(10) is posed to pyHarm. In the physical coordinates x1 (main frame) and
x3 = x1 - x2 (floating frame) the kinetic energy is diagonal: two one-dof substructures
("onlydofs"), masses M1 = m1 + m3/2 and M3 = m2 + m3/2 as ``GOElement`` (time-derivative order 2)
to the ground; k1x, c1x (``LinearSpring``, ``LinearDamper``) from the main frame to the ground;
k2x, c2x and the panels' dead zone (``PenaltyBilateralGap``, gap e, stiffness k3) between the two
frames; the exciter m0 r w^2 sin(w t) as ``GOForcing`` on the main frame with time-derivative order
2, harmonic 1, amplitude m0 r and phase -pi/2 (the second derivative of m0 r cos(w t + pi/2)).
The check of that posing, run here every time: with the slack out of reach (e = 1 m) the harmonic-1
coefficients of pyHarm's x1 and x2 against the closed form eq. (13) (``analytic.linear_response``).
pyHarm gets the exact method's arclength scales (lengths in units of the largest linear amplitude
of the slack and taut screen over the range, at least e; frequencies in units of 1/15 of the
range, through its "adim" option) and the exact method's first and largest step (0.05 and 0.25).

What is measured. Wall time, points (pyHarm: accepted, and rejected corrector runs), the largest
B2, the fold frequencies, stability, and the worst relative distance of pyHarm's B1 and B2 from
the exact orbits. pyHarm's B1, B2 are the half peak-to-peak of x1(t), x2(t) rebuilt from its
harmonics on 8192 samples a period (the exact method's measure). The exact orbits at pyHarm's
frequencies are every coexisting orbit that ``continuation.solutions_at`` finds on the continued
curve, and the one that exact Newton shooting (``periodic.periodic_orbit``) reaches from pyHarm's
own state at phase 0 (intersecting the curve can miss the two orbits a hair's breadth from a
fold); of those, the one nearest in B2 is compared. A pyHarm point whose nearest exact orbit is
more than 10 % off in B2 has no exact orbit on its branch (its fold lies past the exact one): it is
counted apart, not in the worst distance. pyHarm's folds are where its w turns back,
located at the vertex of the parabola w(s) through the three points around the turn (s the scaled
arclength in (w, B2)); the exact folds are the located ``fold`` bifurcations. pyHarm gives no
stability: its predictor only flags sign changes of the Jacobian's determinant (counted in the
table). The goal reported, not assumed: the exact method at least 20 times faster than pyHarm
with H = 15 over the same range.

``--quick``: one repetition (smoke test; the timings are then single runs).
Writes OUT/peer_benchmark.md (default OUT results/peer_benchmark).
"""

from __future__ import annotations

import os

# One core, set before numpy (and pyHarm, numba, jax) are imported.
for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
os.environ["JAX_PLATFORMS"] = "cpu"
os.environ["XLA_FLAGS"] = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
if hasattr(os, "sched_setaffinity"):
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except OSError:
        pass

import argparse  # noqa: E402
import datetime  # noqa: E402
import logging  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import warnings  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from vffs_mj.analytic import linear_response  # noqa: E402
from vffs_mj.errors import SimulationError  # noqa: E402
from vffs_mj.exact.continuation import ContinuationSettings, continue_frequency, solutions_at  # noqa: E402
from vffs_mj.exact.periodic import periodic_orbit  # noqa: E402
from vffs_mj.files import write_data_atomic  # noqa: E402
from vffs_mj.params import PRESETS, Params  # noqa: E402
from vffs_mj.physics import equations  # noqa: E402

from periodic_benchmark import best  # noqa: E402  (the same timing: best of ``repeat`` calls)

# pyHarm records its running kernels in ./.pyHarm/context.json unless told where: keep that out of
# the working tree, in a folder that goes with this process.
_PYHARM_STATE = tempfile.TemporaryDirectory(prefix="pyharm-state-")
os.environ.setdefault("PYHARM_CONTEXT_FILE", os.path.join(_PYHARM_STATE.name, "context.json"))
try:
    import pyHarm
except ImportError:
    pyHarm = None

INSTALL_HINT = ("pyHarm is not installed: only the exact method's rows are run; install the peer with "
                "pip install -e '.[peers]' (or pip install pyharm-os)")
W_LO, W_HI = 50.0, 150.0
HARMONICS = (3, 7, 15)
NTI = 2048           # pyHarm's time samples a period (alternating frequency-time)
N_REBUILD = 8192     # samples a period for the half peak-to-peak of pyHarm's orbits
BRANCH_GAP = 0.1     # a nearest exact orbit further off in B2 is on another branch
GOAL = 20.0          # the exact method at least this many times faster than pyHarm at H = 15


def machine() -> str:
    name = platform.processor()
    if not name:
        try:
            with open("/proc/cpuinfo", encoding="utf-8") as f:
                models = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
            name = models[0] if models else ""
        except OSError:
            name = ""
    return f"{name or platform.machine()}, os.cpu_count() = {os.cpu_count()}"


# --- the model as pyHarm's input ------------------------------------------------------------------

def scales(params: Params, w_lo: float, w_hi: float) -> tuple[float, float]:
    """The exact method's arclength scales: a length [m] and a frequency [rad/s].

    The length is the largest linear amplitude of x1, x2 of the slack and of the taut screen
    (eq. 13 with k2x and with k2x + k3) over the range, and at least e; the frequency 1/15 of
    the range.
    """
    grid = np.linspace(w_lo, w_hi, 200)
    eq = equations(params)
    amps = [linear_response(grid, params), linear_response(grid, params, k_extra=eq.k3)]
    a = max(eq.e, max(float(np.nanmax(np.r_[r.B1, r.B2])) for r in amps))
    return a, (w_hi - w_lo) / 15.0


def pyharm_input(params: Params, top_harmonic: int, w_lo: float, w_hi: float,
                 slack: float | None = None) -> dict:
    """pyHarm's input dictionary for eq. (9)-(10) in x1 (main frame) and x3 = x1 - x2 (floating frame)."""
    eq = equations(params)
    e = eq.e if slack is None else slack
    floating = eq.M[1, 1]                   # m2 + m3/2
    main = eq.M[0, 0] - floating            # m1 + m3/2
    lc, wc = scales(params, w_lo, w_hi)
    settings = ContinuationSettings()

    def link(kind, a, b, **values):
        return dict(type=kind, connect=[(a, [0]), (b, [0])], dirs=[0], **values)

    connectors = {
        "main frame mass": link("GOElement", "main", "GROUND", dto=2, xo=1, k=main),
        "floating frame mass": link("GOElement", "floating", "GROUND", dto=2, xo=1, k=floating),
        "isolation spring k1x": link("LinearSpring", "main", "GROUND", k=eq.K[0, 0]),
        "isolation damper c1x": link("LinearDamper", "main", "GROUND", k=eq.C[0, 0]),
        "shear spring k2x": link("LinearSpring", "main", "floating", k=eq.K[1, 1]),
        "shear damper c2x": link("LinearDamper", "main", "floating", k=eq.C[1, 1]),
        # m0 r w^2 sin(w t) = d2/dt2 [m0 r cos(w t + pi/2)]: loads [cos phi, sin phi] on harmonic 1
        "exciter": link("GOForcing", "main", "GROUND", dto=2, ho=1, amp=eq.unbalance, phi=-np.pi / 2),
    }
    if eq.k3 > 0:
        connectors["panels"] = link("PenaltyBilateralGap", "main", "floating", g=e, k=eq.k3)
    one_dof = dict(type="onlydofs", nnodes=1, nmodes=0, ndofs=1, matching=[0])
    frf = dict(study="frf", puls_inf=w_lo, puls_sup=w_hi, sign_ds=1, ds0=settings.ds0, ds_max=settings.ds_max,
               ds_min=settings.ds_min, verbose=False, predictor_options=dict(verbose=False))
    return {
        "system": dict(type="Base", nh=list(range(1, top_harmonic + 1, 2)), nti=NTI,
                       adim=dict(status=True, lc=lc, wc=wc)),
        "substructures": {"main": dict(one_dof), "floating": dict(one_dof)},
        "connectors": connectors,
        "analysis": {"frf": frf},
        "export": dict(status=False),
    }


def run_pyharm(idata: dict):
    """Build the system and continue; pyHarm's log (banner, steps, bifurcation warnings) silenced."""
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # numba's performance hints on pyHarm's kernels
            maestro = pyHarm.Maestro(idata)
            maestro.operate()
    finally:
        logging.disable(previous)
    maestro.logger.handlers.clear()
    return maestro


@dataclass
class PeerCurve:
    """pyHarm's accepted points in SI units: w [rad/s], coefficients [m] of x1 and x2 = x1 - x3."""

    omega: np.ndarray
    harmonics: np.ndarray      # (n_h,) harmonic orders
    c1: np.ndarray             # (n, n_h) cosine coefficients of x1
    s1: np.ndarray             # (n, n_h) sine coefficients of x1
    c2: np.ndarray
    s2: np.ndarray
    rejected: int
    det_flags: int             # points where pyHarm's predictor flagged a sign change of det J
    max_residual: float

    def amplitudes(self) -> tuple[np.ndarray, np.ndarray]:
        """B1, B2: half peak-to-peak of x1(t), x2(t) rebuilt on N_REBUILD samples a period [m]."""
        tau = np.linspace(0.0, 2.0 * np.pi, N_REBUILD, endpoint=False)
        cos, sin = np.cos(np.outer(self.harmonics, tau)), np.sin(np.outer(self.harmonics, tau))
        x1 = self.c1 @ cos + self.s1 @ sin
        x2 = self.c2 @ cos + self.s2 @ sin
        return np.ptp(x1, axis=1) / 2.0, np.ptp(x2, axis=1) / 2.0


def peer_curve(maestro) -> PeerCurve:
    """The accepted points of a finished pyHarm run, back in SI units (its "adim" scales undone)."""
    system = maestro.system
    sols = maestro.nls["frf"].SolList
    accepted = [s for s in sols if s.flag_accepted]
    edf = system.expl_dofs
    orders = np.array(sorted({int(h) for h in edf["harm"]}))

    def index(sub, cs):
        rows = [edf.index[(edf["sub"] == sub) & (edf["harm"] == h) & (edf["cs"] == cs)][0] for h in orders]
        return np.array(rows)

    X = np.array([s.x[:-1] for s in accepted]) * system.lc
    omega = np.array([s.x[-1] for s in accepted]) * system.wc
    c1, s1 = X[:, index("main", "c")], X[:, index("main", "s")]
    c3, s3 = X[:, index("floating", "c")], X[:, index("floating", "s")]
    return PeerCurve(omega=omega, harmonics=orders, c1=c1, s1=s1, c2=c1 - c3, s2=s1 - s3,
                     rejected=len(sols) - len(accepted),
                     det_flags=sum(bool(getattr(s, "flag_bifurcation", False)) for s in accepted),
                     max_residual=max(float(np.linalg.norm(s.R_solver)) for s in accepted))


def turning_points(omega, B2, w_scale, a_scale) -> list[float]:
    """Frequencies where w turns back: the vertex of the parabola w(s) through the three points
    around each turn, s the arclength in (w / w_scale, B2 / a_scale)."""
    out = []
    dw = np.diff(omega)
    for i in np.flatnonzero(dw[:-1] * dw[1:] < 0) + 1:
        w3, b3 = omega[i - 1:i + 2], B2[i - 1:i + 2]
        s = np.r_[0.0, np.cumsum(np.hypot(np.diff(w3) / w_scale, np.diff(b3) / a_scale))]
        c2, c1, c0 = np.polyfit(s, w3, 2)
        out.append(float(c0 - c1 * c1 / (4.0 * c2)) if c2 != 0 else float(w3[1]))
    return out


def linear_check(params: Params) -> tuple[float, int]:
    """Largest difference of pyHarm's harmonic-1 coefficients of x1, x2 from eq. (13), relative
    to max(B1, B2) at each point, with the slack out of reach (e = 1 m); and the points."""
    curve = peer_curve(run_pyharm(pyharm_input(params, 3, W_LO, W_HI, slack=1.0)))
    r = linear_response(curve.omega, params)
    # x = B sin(w t - beta): cosine coefficient -B sin(beta), sine coefficient B cos(beta)
    ref = np.stack([-r.B1 * np.sin(r.beta1), r.B1 * np.cos(r.beta1),
                    -r.B2 * np.sin(r.beta2), r.B2 * np.cos(r.beta2)])
    got = np.stack([curve.c1[:, 0], curve.s1[:, 0], curve.c2[:, 0], curve.s2[:, 0]])
    return float(np.max(np.abs(got - ref) / np.maximum(r.B1, r.B2))), len(curve.omega)


@dataclass
class Distance:
    """Relative distances of pyHarm's B1, B2 from the exact orbits (fractions)."""

    B1: float              # worst over the points that have an exact orbit on their branch
    B2: float
    omega: float           # where the worst of the two is [rad/s]
    off_branch: int        # points whose nearest exact orbit is more than BRANCH_GAP off in B2
    off_B2: float          # the largest B2 distance among those
    missing: int           # points without any exact orbit found

    def text(self) -> str:
        out = (f"{100 * self.B1:.2g} / {100 * self.B2:.2g} (at {self.omega:.2f} rad/s)"
               if np.isfinite(self.B2) else "n/a")
        if self.off_branch:
            out += (f"; {self.off_branch} point{'s' if self.off_branch > 1 else ''} past the exact fold "
                    f"(nearest exact orbit {100 * self.off_B2:.0f} % off in B2)")
        if self.missing:
            out += f"; {self.missing} points without an exact orbit"
        return out


def distance_from_exact(params: Params, curve: PeerCurve, B1, B2) -> Distance:
    """Distance of each pyHarm point from the exact orbit nearest in B2 at its frequency.

    The candidates at each w are every orbit that ``solutions_at`` finds on the continued curve,
    and the orbit that exact Newton shooting reaches from pyHarm's own state at phase 0 (which
    supplies the orbits a hair's breadth from a fold, where intersecting the curve can miss them).
    A point whose nearest exact orbit is more than BRANCH_GAP off in B2 has no exact orbit on its
    branch (pyHarm's fold lies beyond the exact one): it is counted apart, not in the worst.
    """
    omega = curve.omega
    ref = solutions_at(params, omega)
    x0 = np.stack([curve.c1.sum(axis=1), curve.c2.sum(axis=1),
                   omega * (curve.s1 @ curve.harmonics), omega * (curve.s2 @ curve.harmonics)], axis=1)
    d1, d2 = np.full(len(omega), np.nan), np.full(len(omega), np.nan)
    for i, w in enumerate(omega):
        candidates = list(ref.orbits[i])
        try:
            own = periodic_orbit(params, float(w), state0=x0[i], symmetric=True)
            if own.converged:
                candidates.append(own)
        except SimulationError:
            pass
        if candidates:
            o = min(candidates, key=lambda o: abs(o.B2 - B2[i]))
            d1[i], d2[i] = abs(B1[i] / o.B1 - 1.0), abs(B2[i] / o.B2 - 1.0)
    missing = int(np.isnan(d2).sum())
    off = d2 > BRANCH_GAP
    on = ~off & ~np.isnan(d2)
    if not on.any():
        worst = (np.nan, np.nan, np.nan)
    else:
        i = int(np.flatnonzero(on)[np.argmax(np.fmax(d1, d2)[on])])
        worst = (float(d1[on].max()), float(d2[on].max()), float(omega[i]))
    return Distance(*worst, off_branch=int(off.sum()), off_B2=float(d2[off].max()) if off.any() else 0.0,
                    missing=missing)


def folds_text(folds) -> str:
    """Fold frequencies [rad/s] as a table cell."""
    return ", ".join(f"{w:.3f}" for w in folds) or "none"


def exact_row(name: str, params: Params, repeat: int) -> tuple[list[str], float]:
    """The exact method's table row and its best wall time [s]."""
    continue_frequency(params, W_LO, W_HI)              # numba loads its compiled code
    t, r = best(lambda: continue_frequency(params, W_LO, W_HI), repeat)
    stable = int(np.count_nonzero(r.stable))
    folds = [b.omega for b in r.bifurcations if b.type == "fold"]
    return [name, "exact (continue_frequency)", f"{t:.3f}", f"{len(r.omega)}",
            f"{1e3 * float(np.max(r.B2)):.2f}", "reference", folds_text(folds),
            f"Floquet multipliers: {stable} stable / {len(r.omega) - stable} unstable points"], t


def peer_rows(name: str, params: Params, repeat: int) -> tuple[list[list[str]], list[float], float]:
    """pyHarm's rows for each H in HARMONICS, their best wall times [s], and the largest corrector
    residual norm over their accepted points [N]."""
    a_scale, w_scale = scales(params, W_LO, W_HI)
    run_pyharm(pyharm_input(params, HARMONICS[0], W_LO, W_HI))   # warm-up: pyHarm's numba kernels
    rows, times, residual = [], [], 0.0
    for H in HARMONICS:
        idata = pyharm_input(params, H, W_LO, W_HI)
        try:
            t, maestro = best(lambda d=idata: run_pyharm(d), repeat)
            curve = peer_curve(maestro)
        except Exception as exc:       # report a failed run of the peer in its row, go on
            rows.append([name, f"pyHarm, H = {H}", "failed", "", "", f"{type(exc).__name__}: {exc}", "", ""])
            times.append(np.nan)
            continue
        B1, B2 = curve.amplitudes()
        reach = "" if curve.omega.max() >= W_HI else f", stopped at {curve.omega.max():.2f} rad/s"
        rows.append([name, f"pyHarm, H = {H} (harmonics {', '.join(map(str, curve.harmonics))})", f"{t:.3f}",
                     f"{len(curve.omega)} (+{curve.rejected} rejected{reach})",
                     f"{1e3 * float(np.max(B2)):.2f}",
                     distance_from_exact(params, curve, B1, B2).text(),
                     folds_text(turning_points(curve.omega, B2, w_scale, a_scale)),
                     f"none ({curve.det_flags} det J sign flags)"])
        times.append(t)
        residual = max(residual, curve.max_residual)
    return rows, times, residual


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repetition (smoke test)")
    ap.add_argument("--out", type=Path, default=Path("results/peer_benchmark"),
                    help="output folder for peer_benchmark.md (default results/peer_benchmark)")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs of each method, best taken (default 5)")
    args = ap.parse_args(argv)
    repeat = 1 if args.quick else max(1, args.repeat)
    if pyHarm is None:
        print(INSTALL_HINT, flush=True)
    paper = PRESETS["paper"]
    strong = paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    cases = {"paper's screen": paper, "strong case (e = 30 mm, k3 = 5e6 N/m)": strong}

    rows, verdicts, residual = [], [], 0.0
    for name, params in cases.items():
        row, t_exact = exact_row(name, params, repeat)
        rows.append(row)
        if pyHarm is not None:
            more, times, res = peer_rows(name, params, repeat)
            rows += more
            residual = max(residual, res)
            ratio = times[-1] / t_exact
            if not np.isfinite(ratio):
                verdicts.append(f"- {name}: pyHarm with H = {HARMONICS[-1]} failed: no ratio.")
                continue
            verdicts.append(f"- {name}: pyHarm with H = {HARMONICS[-1]} takes {times[-1]:.3f} s, the exact "
                            f"method {t_exact:.3f} s: the exact method is {ratio:.1f} times faster (goal: at "
                            f"least {GOAL:g} times, {'met' if ratio >= GOAL else 'not met'}).")

    header = ["case", "method", "wall time [s]", "points", "largest B2 [mm]",
              "worst rel. distance B1 / B2 from the exact orbits [%]", "folds [rad/s]", "stability"]
    runs = f"best of {repeat} runs" if repeat > 1 else "one run (--quick)" if args.quick else "one run"
    load = f", load average {os.getloadavg()[0]:.2f}" if hasattr(os, "getloadavg") else ""
    lines = [f"Range {W_LO:g}-{W_HI:g} rad/s, one core{load}, {runs}.", "",
             "| " + " | ".join(header) + " |", "|---|---|---:|---:|---:|---|---|---|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    lines.append("")
    if pyHarm is None:
        lines.append(INSTALL_HINT + ".")
    else:
        err, n = linear_check(paper)
        settings = ContinuationSettings()
        lines += verdicts + ["", (
            "Posing check: with the slack out of reach (e = 1 m), pyHarm's harmonic-1 coefficients of x1 "
            f"and x2 differ from the closed form eq. (13) by at most {err:.1e} of max(B1, B2) over {n} "
            "points."), "", (
            f"pyHarm: harmonic balance on the odd harmonics 1..H, {NTI} time samples a period for the "
            "panel force, tangent predictor, arclength corrector, scipy hybr, with the exact method's "
            f"arclength scales and steps (ds0 {settings.ds0:g}, ds_max {settings.ds_max:g}); a run is "
            "building its system and continuing. Its B1, B2 are the half peak-to-peak of the orbit rebuilt "
            f"on {N_REBUILD} samples a period, compared with the exact orbit nearest in B2 at the same "
            "frequency (every orbit solutions_at finds there, and the one exact Newton shooting reaches "
            "from pyHarm's state); a point whose nearest exact orbit is more than "
            f"{100 * BRANCH_GAP:g} % off in B2 is counted as past the exact fold. Its folds are the "
            "vertices of w along the arclength where w turns back. Largest norm of the final corrector "
            f"residual (forces in N) over pyHarm's accepted points: {residual:.1e}.")]
    version = getattr(pyHarm, "__version__", "?") if pyHarm is not None else "not installed"
    now = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    text = (f"# The peer in the benchmark: pyHarm beside the exact method\n\n"
            f"{now}; machine: {machine()}; pyHarm {version}; Python {platform.python_version()}\n\n"
            + "\n".join(lines) + "\n")
    print(text, end="")
    path = write_data_atomic(args.out / "peer_benchmark.md", text)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
