"""Which modules of vffs_mj one call walks through, for each screen model.

Usage: python analysis/call_trace.py [--quick] [--out DIR] [--omega W]

Runs ``vf.sweep(params, [W], method="periodic")`` once to warm the caches (numba, the screen
model), then again under ``sys.setprofile`` and records every call into a module of the package:
the modules entered, and how often the walk climbs back up, a call from a module into one on a
higher layer of the import graph (``analysis/import_graph.py``: a module's layer is one above the
highest module it imports), and through which caller-callee pairs. A call that climbs is a
callback (a function handed down) or a lazy import reaching up; the data flowing one way keeps
them few. Prints, for the paper's screen and the planar screen, the count of modules, the climbs
and whether both calls went through the same modules; writes
DIR/call_trace.md and DIR/call_trace.csv (screen, module, layer, calls).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "analysis"))

import vffs_mj as vf  # noqa: E402
from import_graph import import_graph, layers  # noqa: E402
from vffs_mj.files import write_data_atomic, write_table  # noqa: E402
from vffs_mj.provenance import command_line, provenance  # noqa: E402


def trace(call) -> tuple[Counter, Counter]:
    """The package's modules that ``call()`` enters (module -> calls) and its climbs up a layer
    ((caller module, callee module, callee function) -> calls)."""
    level = layers(import_graph())
    entered: Counter = Counter()
    climbs: Counter = Counter()

    def module_of(frame):
        name = frame.f_globals.get("__name__", "")
        return name if name.startswith("vffs_mj") and name in level else None

    def profile(frame, event, arg):
        if event != "call":
            return
        here = module_of(frame)
        if here is None:
            return
        entered[here] += 1
        caller = frame.f_back
        while caller is not None and module_of(caller) is None:
            caller = caller.f_back
        if caller is not None:
            there = module_of(caller)
            if there != here and level[here] > level[there]:
                climbs[(there, here, frame.f_code.co_name)] += 1

    sys.setprofile(profile)
    try:
        call()
    finally:
        sys.setprofile(None)
    return entered, climbs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="accepted for the smoke tests (one call a screen)")
    ap.add_argument("--out", default="results/call_trace", help="output folder")
    ap.add_argument("--omega", type=float, default=100.0, help="the frequency [rad/s] (default 100)")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    level = layers(import_graph())
    rows, found = [], {}
    for preset in ("paper", "paper-planar"):
        params = vf.Params.preset(preset)
        vf.sweep(params, [args.omega], method="periodic")  # warm: numba, the screen model's caches
        entered, climbs = trace(lambda: vf.sweep(params, [args.omega], method="periodic"))
        found[preset] = (entered, climbs)
        rows += [{"screen": preset, "module": m, "layer": level[m], "calls": n} for m, n in sorted(entered.items())]
        print(f"{preset:13s} {len(entered):3d} modules, {sum(climbs.values()):4d} calls up a layer through "
              f"{len(climbs)} caller-callee pairs: "
              + "; ".join(f"{a} -> {b}.{f} ({n})" for (a, b, f), n in climbs.most_common()))
    a, b = (set(found[p][0]) for p in ("paper", "paper-planar"))
    only = {"paper": sorted(a - b), "paper-planar": sorted(b - a)}
    print("the same modules" if a == b else f"differ: {only}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "call_trace.csv", ["screen", "module", "layer", "calls"], rows)
    lines = [made_by, "", f"`vf.sweep(params, [{args.omega:g}], method=\"periodic\")`, traced with `sys.setprofile`:",
             "", "| screen | modules entered | calls up a layer | through | modules only this screen's call enters |",
             "|---|---|---|---|---|"]
    for p in ("paper", "paper-planar"):
        entered, climbs = found[p]
        through = "; ".join(f"`{a}` -> `{b}.{f}`" for (a, b, f) in climbs) or "none"
        lines.append(f"| {p} | {len(entered)} | {sum(climbs.values())} | {through} | "
                     f"{', '.join(f'`{m}`' for m in only[p]) or 'none'} |")
    write_data_atomic(out / "call_trace.md", "\n".join(lines) + "\n")
    print(f"wrote {out / 'call_trace.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
