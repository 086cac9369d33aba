"""Accuracy of the planar screen's methods along its whole curve (issue #23, the checks).

    python analysis/planar_accuracy.py [--quick] [--out DIR]

Runs ``vffs sweep --preset paper-planar --method all --omega 10:150:57`` in Python
(:func:`vffs_mj.sweep`, the same call as for any screen) and, for each method other than the exact
orbits and each quantity, the largest difference from the exact orbit at the same frequency (the
exact orbit of nearest B2 where several coexist), in % of the exact value, over the frequencies and
both directions. The quantities are B1, B2, the frames' pitch amplitudes, the main frame's normal
amplitude at the feed and the discharge end and the largest panel force (the screen's columns of
each row, :meth:`vffs_mj.screens.Screen.quantities`). Also prints the largest rotation on the curve
(the size of what the linearized kinematics leave out, and what MuJoCo's finite rotations put in).

Writes DIR/planar_accuracy.md (the table, with the command, date and machine: the site's
accuracy page includes it) and DIR/planar_accuracy.csv.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from vffs_mj.exact.periodic import PeriodMap
from vffs_mj.files import write_data_atomic, write_table
from vffs_mj.params import PRESETS
from vffs_mj.provenance import command_line, provenance
from vffs_mj.sweeps import sweep

QUANTITIES = (("B1", "B1_mm"), ("B2", "B2_mm"), ("main pitch", "main_pitch_mrad"),
              ("floating pitch", "floating_pitch_mrad"), ("feed normal", "feed_main_normal_mm"),
              ("discharge normal", "discharge_main_normal_mm"), ("panel force", "panel_force_max_N"))
LABELS = {"mujoco": "mujoco (finite rotations)", "newmark": "newmark", "analytic": "analytic (EL)"}


def column(curve, col: str):
    """The curve's values of ``col`` in its CSV unit (mm for B1 and B2), or None where it has none."""
    if col in ("B1_mm", "B2_mm"):
        return getattr(curve, col[:2]) * 1e3
    return curve.quantity(col)


def differences(result) -> dict:
    """method -> column -> largest |method - exact| / exact [%] over frequencies and directions."""
    exact = result.curve("periodic", "grid")
    ew = np.asarray(exact.omega, dtype=float)
    ref_cols = {col: column(exact, col) for _, col in QUANTITIES}
    out: dict[str, dict] = {}
    for c in result.curves:
        if c.method == "periodic":
            continue
        cols = {col: column(c, col) for _, col in QUANTITIES}
        for i, w in enumerate(np.asarray(c.omega, dtype=float)):
            at = np.nonzero(np.isclose(ew, w, rtol=1e-9, atol=0.0))[0]  # the exact orbits at this frequency
            if not len(at) or not np.isfinite(c.B2[i]):
                continue
            ref = at[np.argmin(np.abs(exact.B2[at] - c.B2[i]))]
            for col, values in cols.items():
                if values is None or not np.isfinite(values[i]):
                    continue
                a, b = float(values[i]), float(ref_cols[col][ref])
                d = 100 * abs(a - b) / abs(b) if b else 0.0
                got = out.setdefault(c.method, {})
                got[col] = max(got.get(col, 0.0), d)
    return out


def largest_rotation(result) -> float:
    """The largest |rotation| of any coordinate in rad over every exact orbit of the sweep (their exact
    extremes over the period) [rad]."""
    screen = result.screen
    rot = [k for k, u in enumerate(screen.units) if u == "rad"]
    if not rot:
        return 0.0
    out = 0.0
    for c in (result.curve("periodic"), result.curve("periodic", "grid")):
        for w, y0 in zip(c.omega, c.state0):
            o = PeriodMap(screen, float(w)).orbit(y0)
            out = max(out, float(np.abs(o.hi[rot]).max()), float(np.abs(o.lo[rot]).max()))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a 5-point grid (smoke test)")
    ap.add_argument("--out", type=Path, default=Path("results/planar_accuracy"))
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    params = PRESETS["paper-planar"]
    omega = np.linspace(10.0, 150.0, 5 if args.quick else 57)
    t0 = time.perf_counter()
    result = sweep(params, omega, method="all", direction="both")
    wall = time.perf_counter() - t0
    diff = differences(result)
    # the largest |pitch| of either frame over every exact orbit's period
    rotation = largest_rotation(result)
    head = "| method | " + " | ".join(q for q, _ in QUANTITIES) + " |"
    lines = [head, "|---|" + "---:|" * len(QUANTITIES)]
    csv_rows = []
    for method in ("mujoco", "newmark", "analytic"):
        if method not in diff:
            continue
        got = diff[method]
        lines.append(f"| {LABELS[method]} | " + " | ".join(f"{got[c]:#.2g}" if c in got else "" for _, c in QUANTITIES)
                     + " |")
        csv_rows.append({"method": method, **{c: f"{got[c]:.6g}" if c in got else "" for _, c in QUANTITIES}})
    text = (f"Along the `paper-planar` curve, {len(omega)} frequencies from {omega[0]:g} to {omega[-1]:g} rad/s, "
            f"both directions ({wall:.1f} s): the largest difference from the exact orbit at the same frequency, "
            f"in % of the exact value. The largest rotation on the curve is {rotation * 1e3:.2g} mrad.\n\n"
            + "\n".join(lines) + "\n")
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    write_data_atomic(args.out / "planar_accuracy.md", made_by + "\n\n" + text)
    write_table(args.out / "planar_accuracy.csv", ("method", *(c for _, c in QUANTITIES)), csv_rows)
    print(f"wrote {args.out / 'planar_accuracy.md'} and {args.out / 'planar_accuracy.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
