"""Accuracy of the planar screen's methods along its whole curve (issue #23, the checks).

    python analysis/planar_accuracy.py [--quick] [--out DIR]

Runs ``vffs sweep --preset paper-planar --method all --omega 10:150:57`` in Python
(:func:`vffs_mj.planar.planar_sweep`) and, for each method other than the exact orbits and each
quantity, the largest difference from the exact orbit at the same frequency (the exact orbit of
nearest B2 where several coexist), in % of the exact value, over the frequencies and both
directions. The quantities are B1, B2, the frames' pitch amplitudes, the main frame's normal
amplitude at the feed and the discharge end and the largest panel force. Also prints the largest
rotation on the curve (the size of what the linearized kinematics leave out, and what MuJoCo's
finite rotations put in).

Writes DIR/planar_accuracy.md (the table, with the command, date and machine: the site's
accuracy page includes it) and DIR/planar_accuracy.csv.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from vffs_mj.files import write_data_atomic, write_table
from vffs_mj.params import PRESETS
from vffs_mj.planar.sweep import planar_sweep
from vffs_mj.provenance import command_line, provenance

QUANTITIES = (("B1", "B1_mm"), ("B2", "B2_mm"), ("main pitch", "main_pitch_mrad"),
              ("floating pitch", "floating_pitch_mrad"), ("feed normal", "feed_main_normal_mm"),
              ("discharge normal", "discharge_main_normal_mm"), ("panel force", "panel_force_max_N"))
LABELS = {"mujoco": "mujoco (finite rotations)", "newmark": "newmark", "analytic": "analytic (EL)"}


def differences(result) -> dict:
    """method -> column -> largest |method - exact| / exact [%] over frequencies and directions."""
    rows = result.table_rows()
    exact: dict[float, list] = {}
    for r in rows:
        if r["method"] == "periodic" and r["direction"] == "grid":
            exact.setdefault(float(r["omega_rad_s"]), []).append(r)
    out: dict[str, dict] = {}
    for r in rows:
        if r["method"] == "periodic" or r["B2_mm"] in ("", None):
            continue
        w = float(r["omega_rad_s"])
        if w not in exact:
            continue
        ref = min(exact[w], key=lambda e: abs(float(e["B2_mm"]) - float(r["B2_mm"])))
        for _, col in QUANTITIES:
            a, b = float(r[col]), float(ref[col])
            d = 100 * abs(a - b) / abs(b) if b else 0.0
            cols = out.setdefault(r["method"], {})
            cols[col] = max(cols.get(col, 0.0), d)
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
    result = planar_sweep(params, omega, method="all", direction="both")
    wall = time.perf_counter() - t0
    diff = differences(result)
    # the largest |pitch| of either frame over every exact orbit's period
    rotation = max(float(np.abs(r.motion.q[:, [2, 5]]).max()) for r in result.rows if r.method == "periodic")
    head = "| method | " + " | ".join(q for q, _ in QUANTITIES) + " |"
    lines = [head, "|---|" + "---:|" * len(QUANTITIES)]
    csv_rows = []
    for method in ("mujoco", "newmark", "analytic"):
        if method not in diff:
            continue
        lines.append(f"| {LABELS[method]} | " + " | ".join(f"{diff[method][c]:#.2g}" for _, c in QUANTITIES) + " |")
        csv_rows.append({"method": method, **{c: f"{diff[method][c]:.6g}" for _, c in QUANTITIES}})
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
