"""Neimark-Sacker points of the exact periodic orbits and their independent check.

    python analysis/neimark_sacker.py [--quick] [--out DIR]   # the case of the test (~2 min)
    python analysis/neimark_sacker.py --search [--quick] [--out DIR]   # the search (~7 min, 2 cores)

Both print their lines and write them to ``DIR/neimark_sacker.md`` (``DIR/neimark_sacker_search.md``),
default ``results/neimark_sacker``. ``--quick`` (smoke test): the continuation, the bisection and
the difference monodromy only; the search over its first 4 screens.

The case: the paper's screen with 0.3 x its damping (c1x = 2959.8, c2x = 781.5 N s/m), k3 =
5e7 N/m, e = 30 mm and 4 x the unbalance (m0 = 195.12 kg). Printed: the events of the frequency
continuation over 1-150 rad/s; a bisection in w at fixed frequency (Newton, no continuation); the
moduli of the critical pair from a difference monodromy of DOP853 one-period integrations
(``vffs_mj.marching.reference.eq9_rhs``) at each point and 0.1 rad/s either side; the response on either
side by long DOP853 runs (decay rate and rotation on the stable side; on the unstable side of the
upper point the size and rotation number of the invariant curve of the stroboscopic points, and
the bifurcation frequency extrapolated from the size; past the lower point, where the response
goes); the parameter continuations in k3 and c2x at the frequency of the upper point.

``--search`` continues 240 screens over 1-300 rad/s (damping 1, 0.3, 0.1, 0.03, 0.01 x the paper's;
k3 = 5e5, 5e6, 5e7 N/m; e = 3, 30 mm; m0 x 1, 4; k1x x 1, 0.1; m2 x 1, 3) and prints every
neimark_sacker event with |mu| - 1 of its critical pair and the test value at the located point
relative to the larger of its values on the two rows around it (a crossing of the unit circle
drives it to the location tolerance; a jump of the test, where a complex pair off the circle
turns real, leaves it large), and every pair of rows whose stability differs with no event
between them.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import itertools
import math
import time
from multiprocessing import Pool

import numpy as np
from scipy.integrate import solve_ivp

from vffs_mj.exact.continuation import ContinuationSettings, continue_frequency, continue_parameter
from vffs_mj.errors import SimulationError
from vffs_mj.params import PRESETS
from vffs_mj.exact.periodic import periodic_orbit
from vffs_mj.marching.reference import eq9_rhs

PAPER = PRESETS["paper"]
CASE = PAPER.replace(**{"screen.c1x": 2959.8, "screen.c2x": 781.5, "panels.k3": 5e7,
                        "panels.slack": 0.03, "screen.m0": 195.12})
KICK = np.array([1.0, -1.0, 1.0, -1.0])


def critical(mu):
    """The complex multiplier of largest modulus (upper half plane), or nan."""
    mu = np.asarray(mu)
    c = mu[mu.imag > 1e-9 * np.abs(mu)]
    return c[np.argmax(np.abs(c))] if len(c) else complex("nan")


def ns_test(mu):
    """The continuation's NS test: max |mu| of the complex multipliers - 1 (nan without any)."""
    mu = np.asarray(mu)
    c = mu[np.abs(mu.imag) > 1e-9 * np.abs(mu)]
    return float(np.abs(c).max() - 1.0) if len(c) else math.nan


def orbit_at(w, guess):
    o = periodic_orbit(CASE, w, state0=guess, symmetric=True)
    assert o.converged
    return o


def strobe(w, y0, periods, rtol=1e-9):
    T = 2 * math.pi / w
    sol = solve_ivp(eq9_rhs(CASE, w), (0.0, periods * T), y0, method="DOP853", rtol=rtol,
                    atol=1e-3 * rtol, t_eval=np.arange(periods + 1) * T)
    return sol.y.T


def fd_critical(w, y0, rel=1e-5):
    """The critical multiplier of a central-difference monodromy of DOP853, and the periodicity
    residual of y0."""
    T = 2 * math.pi / w
    f = eq9_rhs(CASE, w)
    D = np.array([1.0, 1.0, 1.0 / w, 1.0 / w])

    def flow(y):
        return solve_ivp(f, (0.0, T), y, method="DOP853", rtol=1e-12, atol=1e-15).y[:, -1]

    size = np.linalg.norm(D * y0)
    J = np.empty((4, 4))
    for j in range(4):
        dy = np.zeros(4)
        dy[j] = rel * size / D[j]
        J[:, j] = (flow(y0 + dy) - flow(y0 - dy)) / (2 * dy[j])
    return critical(np.linalg.eigvals(J)), np.linalg.norm(D * (flow(y0) - y0)) / size


def distance(w, ys, y):
    D = np.array([1.0, 1.0, 1.0 / w, 1.0 / w])
    return np.linalg.norm(D * (ys - y), axis=1) / np.linalg.norm(D * y)


LINES: list[str] = []


def emit(text: str = "") -> None:
    print(text, flush=True)
    LINES.append(text)


def measure(quick: bool = False) -> None:
    t0 = time.perf_counter()
    curve = continue_frequency(CASE, 1.0, 150.0)
    emit(f"continuation 1-150 rad/s: {len(curve.omega)} points, {time.perf_counter() - t0:.2f} s")
    for b in curve.bifurcations:
        mu = critical(b.multipliers)
        emit(f"  {b.type:15s} w = {b.omega:.9f} rad/s  B2 = {b.B2 * 1e3:.4f} mm  "
              f"|mu| - 1 = {abs(mu) - 1:+.2e}  arg = {np.angle(mu):.7f} rad  "
              f"(arg/2pi = {np.angle(mu) / (2 * math.pi):.5f})  stability change {b.stability_change}")
    ns = sorted(curve.events("neimark_sacker"), key=lambda b: b.omega)
    for b in ns:
        lo, hi = curve.omega[b.index], curve.omega[b.index + 1]
        guess = curve.state0[b.index]
        g_lo = abs(critical(orbit_at(lo, guess).multipliers)) - 1
        while hi - lo > 1e-10:
            mid = 0.5 * (lo + hi)
            o = orbit_at(mid, guess)
            guess = o.state0
            if (abs(critical(o.multipliers)) - 1 < 0) == (g_lo < 0):
                lo = mid
            else:
                hi = mid
        emit(f"\nNS at {b.omega:.9f} rad/s; bisection at fixed w {0.5 * (lo + hi):.9f} "
              f"(difference {0.5 * (lo + hi) - b.omega:+.1e} rad/s)")
        for d in (-0.1, 0.0, 0.1):
            o = orbit_at(b.omega + d, guess)
            mu_fd, res = fd_critical(b.omega + d, o.state0)
            mu = critical(o.multipliers)
            emit(f"  w {d:+.1f}: DOP853 |mu| - 1 = {abs(mu_fd) - 1:+.3e} (exact map {abs(mu) - 1:+.3e}), "
                  f"arg {np.angle(mu_fd):.7f} ({np.angle(mu):.7f}); periodicity residual {res:.1e}")
    if quick:
        return
    # the stable sides
    for b, dw in zip(ns, (-0.3, 0.3)):
        w = b.omega + dw
        o = orbit_at(w, curve.state0[b.index])
        d = distance(w, strobe(w, o.state0 * (1 + 1e-3 * KICK), 200), o.state0)
        k = np.arange(50, 201)
        rate = math.exp(np.polyfit(k, np.log(d[k]), 1)[0])
        emit(f"\nw = {w:.4f} (stable side): |mu| = {abs(critical(o.multipliers)):.5f}, DOP853 decay "
              f"{rate:.5f} per period, distance {d[0]:.1e} -> {d[-1]:.1e} in 200 periods")
    # the unstable side of the upper point: the invariant curve
    up = ns[1]
    emit(f"\ninvariant curve below the upper point ({up.omega:.5f} rad/s), 1200 periods, "
          f"the last 1000 measured:")
    sizes = {}
    for w in (92.5, 92.8, 93.0, 93.1, 93.2, 93.3):
        o = orbit_at(w, curve.state0[up.index])
        ys = strobe(w, o.state0 * (1 + 0.05 * KICK), 1200)[200:]
        u = (ys[:, 1] - o.state0[1]) / ys[:, 1].std()
        v = (ys[:, 3] - o.state0[3]) / ys[:, 3].std()
        nu = np.diff(np.unwrap(np.arctan2(v, u))).mean() / (2 * math.pi)
        sizes[w] = 0.5 * (ys[:, 1].max() - ys[:, 1].min())
        emit(f"  w = {w:.2f}: half-range of x2(kT) {sizes[w] * 1e3:.4f} mm, "
              f"size^2 / (w_NS - w) = {sizes[w] ** 2 * 1e6 / (up.omega - w):.3f} mm^2 s, rotation "
              f"number {nu:.5f} (arg/2pi of the orbit's pair {abs(np.angle(critical(o.multipliers))) / (2 * math.pi):.5f})")
    ws = list(sizes)
    for wa, wb in zip(ws[:-1], ws[1:]):
        Aa, Ab = sizes[wa] ** 2, sizes[wb] ** 2
        w_ext = (Aa * wb - Ab * wa) / (Aa - Ab)
        emit(f"  size^2 extrapolated to zero from {wa:.2f}, {wb:.2f}: {w_ext:.5f} rad/s "
              f"({w_ext - up.omega:+.4f})")
    # past the lower point
    low = ns[0]
    for w in (low.omega + 0.2, 88.0):
        o = orbit_at(w, curve.state0[low.index])
        ys = strobe(w, o.state0 * (1 + 1e-3 * KICK), 600)
        d = distance(w, ys, o.state0)
        distinct = len(np.unique(np.round(ys[400:, 1] * 1e7)))
        emit(f"\nw = {w:.4f} (past the lower point): distance 1e-3 -> {d[-200:].min():.3f}..{d[-200:].max():.3f}"
              f" over periods 400-600; {distinct} distinct stroboscopic x2 (0.1 um) among the last 201")
    # the same points in a parameter
    o = orbit_at(up.omega, curve.state0[up.index])
    for key, a, b in (("panels.k3", 4.5e7, 6e7), ("screen.c2x", 700.0, 900.0)):
        run = continue_parameter(CASE, key, a, b, omega=up.omega, state0=o.state0)
        for e in run.events("neimark_sacker"):
            emit(f"\n{key} from {a:g} to {b:g} at w = {up.omega:.6f}: NS at {e.value:.9g} "
                  f"(the case's {CASE.panels.k3 if key == 'panels.k3' else CASE.screen.c2x:g}); "
                  f"|mu| - 1 = {abs(critical(e.multipliers)) - 1:+.1e}")


# ----------------------------------------------------------------------------------------------
def _screen(args):
    cf, k3, e, fm, k1f, m2f = args
    s = PAPER.screen
    return PAPER.replace(**{"screen.c1x": s.c1x * cf, "screen.c2x": s.c2x * cf, "panels.k3": k3,
                            "panels.slack": e, "screen.m0": s.m0 * fm, "screen.k1x": s.k1x * k1f,
                            "screen.m2": s.m2 * m2f})


def _audit(args):
    try:
        r = continue_frequency(_screen(args), 1.0, 300.0, settings=ContinuationSettings(max_points=4000))
        note = ""
    except SimulationError as exc:
        r, note = exc.partial, str(exc)[:60]
    lines = []
    for b in r.events("neimark_sacker"):
        ends = max(abs(ns_test(r.multipliers[b.index])), abs(ns_test(r.multipliers[b.index + 1])))
        f = ns_test(b.multipliers)
        lines.append(f"NS w = {b.omega:.4f}  |mu_c| - 1 = {abs(critical(b.multipliers)) - 1:+.1e}  "
                     f"test/ends = {abs(f) / ends:.1e}  stability change {b.stability_change}"
                     + (f"  ({b.detail})" if b.detail else ""))
    marked = {b.index for b in r.bifurcations}
    for i in range(len(r.omega) - 1):
        if r.stable[i] != r.stable[i + 1] and i not in marked:
            lines.append(f"stability changes between {r.omega[i]:.4f} and {r.omega[i + 1]:.4f} "
                         f"with no event")
    return args, len(r.omega), note, lines


def search(quick: bool = False) -> None:
    grid = list(itertools.product([1.0, 0.3, 0.1, 0.03, 0.01], [5e5, 5e6, 5e7], [0.003, 0.03], [1, 4],
                                  [1, 0.1], [1, 3]))
    if quick:
        grid = grid[:4]
    emit("(damping factor, k3, e, m0 factor, k1x factor, m2 factor): points; events")
    with Pool(2) as pool:
        for args, n, note, lines in pool.imap(_audit, grid):
            if lines or note:
                emit(f"{args}: {n} points {note}")
                for line in lines:
                    emit(f"    {line}")
    emit(f"{len(grid)} screens")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--search", action="store_true", help="the search over 240 screens")
    parser.add_argument("--quick", action="store_true",
                        help="the quick checks only / the first 4 screens (smoke test)")
    parser.add_argument("--out", default="results/neimark_sacker",
                        help="output folder (default: results/neimark_sacker)")
    opts = parser.parse_args()
    out = Path(opts.out)
    out.mkdir(parents=True, exist_ok=True)
    search(opts.quick) if opts.search else measure(opts.quick)
    name = "neimark_sacker_search.md" if opts.search else "neimark_sacker.md"
    (out / name).write_text("\n".join(LINES) + "\n", encoding="utf-8")
