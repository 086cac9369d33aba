"""Record the exact period map, its monodromy and the continued curves, for a regression test.

    python analysis/period_map_reference.py [--quick] [--out DIR]   (default DIR: tests/data)

Issue #21 replaced the exact period map's Python-level segment loop (``vffs_mj.exact.periodic`` at
commit 2cb70b9) by a compiled kernel (``vffs_mj.exact.kernel``) and asked for the same map to 1e-12
and the same curves to 1e-9. This script was run once on a checkout of 2cb70b9, before the change
(``git worktree add /tmp/old 2cb70b9``, this script copied in, then ``PYTHONPATH=/tmp/old python
/tmp/old/analysis/period_map_reference.py --out tests/data``: without PYTHONPATH an editable
install of the package elsewhere is what gets imported), and its file
``tests/data/period_map_reference.npz`` is what ``tests/test_kernel.py`` holds the compiled map to.
The values in it are not a claim of accuracy: that the map is the exact solution of eq. (9)-(10)
is checked against scipy's integration (``tests/test_periodic.py``). They record what the code
computed before, so that the rewrite can be seen to change nothing beyond rounding.

Contents, for each case (the paper's screen, the strong case of Fig. 9, near-rigid panels, a
linear screen with e = 0):
- ``{case}_omega``, ``{case}_state`` (n, 4), ``{case}_yT`` (n, 4), ``{case}_Phi`` (n, 4, 4): the period
  map at states on and off the periodic orbits (seeded perturbations of the orbits at 20-150 rad/s);
- ``{case}_half_yT``, ``{case}_half_Phi``: the half-period map at the same states;
- ``{case}_curve`` (m, 5): the continued curve 1-150 rad/s (w, B1, B2, max |mu|, stable) and
  ``{case}_events`` (k,): its bifurcation frequencies, ``{case}_event_types`` their types;
- ``{case}_grid`` (j, 3): every orbit on 150 frequencies from 1 to 150 rad/s (w, B1, B2), as the
  ``periodic`` method of the sweeps gives them;
- ``map_{variable}`` (3, 12): a small design map of the paper's screen at 98.6 rad/s, e = 0-30 mm
  x k2x = 2.0-3.4 MN/m (the benchmark's map on a coarse grid), every variable of ``MAP_VARIABLES``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.exact.curves import periodic_curves
from vffs_mj.exact.periodic import PeriodMap, ScreenSystem, periodic_orbit
from vffs_mj.params import PRESETS
from vffs_mj.sizing.maps import design_map

GRID = np.linspace(1.0, 150.0, 150)
OMEGAS = (20.0, 60.0, 95.0, 100.0, 105.0, 110.0, 120.0, 150.0)


def cases():
    paper = PRESETS["paper"]
    return {"paper": paper,
            "strong": paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6}),
            "rigid": paper.replace(**{"panels.k3": 1e9}),
            "linear": paper.replace(**{"panels.slack": 0.0})}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("tests/data"),
                    help="folder of period_map_reference.npz (default tests/data: the test's file)")
    ap.add_argument("--quick", action="store_true", help="the paper's screen at two frequencies (smoke test)")
    args = ap.parse_args(argv)
    out = args.out / "period_map_reference.npz"
    rng = np.random.default_rng(21)
    data = {}
    chosen = {"paper": cases()["paper"]} if args.quick else cases()
    frequencies = OMEGAS[2:4] if args.quick else OMEGAS
    for name, params in chosen.items():
        system = ScreenSystem(params)
        omegas, states, yTs, Phis, hyT, hPhi = [], [], [], [], [], []
        for w in frequencies:
            orbit = periodic_orbit(params, w)
            pmap = PeriodMap(system, w)
            scale = np.abs(orbit.state0) + 1e-4 * np.array([1, 1, w, w])
            for k in range(4):
                y0 = orbit.state0 + (0.0 if k == 0 else 0.3) * scale * rng.standard_normal(4)
                yT, Phi = pmap.flow(y0)
                yh, Ph = pmap.shoot(y0, symmetric=True)
                omegas.append(w)
                states.append(y0)
                yTs.append(yT)
                Phis.append(Phi)
                hyT.append(yh)
                hPhi.append(Ph)
        data[f"{name}_omega"] = np.array(omegas)
        data[f"{name}_state"] = np.array(states)
        data[f"{name}_yT"] = np.array(yTs)
        data[f"{name}_Phi"] = np.array(Phis)
        data[f"{name}_half_yT"] = np.array(hyT)
        data[f"{name}_half_Phi"] = np.array(hPhi)
        if name != "rigid":
            r = continue_frequency(params, 1.0, 150.0)
            data[f"{name}_curve"] = np.column_stack([r.omega, r.B1, r.B2, r.max_multiplier, r.stable])
            data[f"{name}_events"] = np.array([b.omega for b in r.bifurcations])
            data[f"{name}_event_types"] = np.array([b.type for b in r.bifurcations])
            _, grid, _ = periodic_curves(params, GRID)
            data[f"{name}_grid"] = np.column_stack([grid.omega, grid.B1, grid.B2])
    if not args.quick:
        dm = design_map(PRESETS["paper"], 98.6, "panels.slack", np.linspace(0.0, 0.03, 12), "screen.k2x",
                        np.linspace(2.0e6, 3.4e6, 3), workers=0)
        for k, v in dm.data.items():
            data[f"map_{k}"] = np.asarray(v, dtype=float)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    data["commit"] = np.array(commit)
    args.out.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part.npz")
    np.savez_compressed(tmp, **data)
    tmp.replace(out)
    print(f"wrote {out} (commit {commit[:7]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
