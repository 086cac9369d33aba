"""Does the suite catch small mistakes in the screen models and the code they share?

Usage: python analysis/mutations.py [--quick] [--out DIR] [--only NAME ...] [--tests PATH ...]

Each mutation below is one small edit to the library (a sign, a factor, a dropped term): the
mistakes that issue #32's review made in the planar stack (13 of 20 survived the suite then), made
again in today's code, and mistakes in the parts both screens share. For each, the working tree is
copied to a temporary folder, the edit applied there, and the tests run on the copy (``pytest -q``
with two workers). A mutation is caught when a test fails; the report names the failing tests and
says for a shared-code mutation whether tests of both screens failed.

``--quick`` runs one mutation on one test (smoke test). Writes DIR/mutations.md and DIR/mutations.csv.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vffs_mj.files import write_data_atomic, write_table  # noqa: E402
from vffs_mj.provenance import command_line, provenance  # noqa: E402


@dataclass(frozen=True)
class Mutation:
    name: str
    path: str
    old: str
    new: str
    what: str
    shared: bool = False  # in code both screens run through


MUTATIONS = (
    Mutation("pitch-to-normal sign", "vffs_mj/planar/model.py", "G[1, j + 1], G[1, j + 2] = 1.0, -s",
             "G[1, j + 1], G[1, j + 2] = 1.0, s", "a point's normal motion from the pitch with the wrong sign"),
    Mutation("gravity along the deck", "vffs_mj/planar/model.py", "np.array([math.sin(p.deck_angle), -math.cos",
             "np.array([-math.sin(p.deck_angle), -math.cos", "gravity's component along the deck turned round"),
    Mutation("gravity screen symmetric", "vffs_mj/screens/base.py",
             "return bool(not np.any(self.weight) and np.all(z.above == z.below))",
             "return bool(np.all(z.above == z.below))", "a gravity-loaded screen treated as odd-symmetric"),
    Mutation("harmonic accelerations -w q", "vffs_mj/screens/base.py", "a=(-w * w * E).imag", "a=(-w * E).imag",
             "the analytic rows' accelerations -w q instead of -w^2 q", shared=True),
    Mutation("B2 from another coordinate", "vffs_mj/marching/newmark.py", "    pair = (screen.main, screen.relative)\n",
             "    pair = (screen.main, screen.m - 2)\n", "the marching rows' B2 read off another coordinate",
             shared=True),
    Mutation("EL exponent", "vffs_mj/linearization.py", "0.25 * q ** 5", "0.25 * q ** 4",
             "the general equivalent stiffness with (e/S)^4 for (e/S)^5", shared=True),
    Mutation("modal damping doubled", "vffs_mj/screens/modes.py", "(v @ C @ v) / (2 * w * (v @ M @ v))",
             "(v @ C @ v) / (w * (v @ M @ v))", "the modes' damping ratios doubled", shared=True),
    Mutation("ellipse halved", "vffs_mj/planar/measures.py", "return 2.0 * (np.asarray(x) * phase[:, None]).mean(axis=0)",
             "return 1.0 * (np.asarray(x) * phase[:, None]).mean(axis=0)", "the trajectory ellipses' half-axes halved"),
    Mutation("spring foundation force undamped", "vffs_mj/planar/measures.py",
             "F = (q @ G.T) * model.isolation_stiffness + (v @ G.T) * model.isolation_damping",
             "F = (q @ G.T) * model.isolation_stiffness", "each isolation spring's force without its damper"),
    Mutation("resultant forces undamped", "vffs_mj/screens/base.py",
             "return np.asarray(q) @ self.Kq.T + np.asarray(v) @ self.Cv.T", "return np.asarray(q) @ self.Kq.T",
             "the foundation and shear forces of every screen without their dampers", shared=True),
    Mutation("a3 sign", "vffs_mj/screens/base.py", "np.abs(a[..., i] - a[..., j])", "np.abs(a[..., i] + a[..., j])",
             "the floating frame's acceleration x1'' + x2''", shared=True),
    Mutation("zone stiffness scale", "vffs_mj/screens/base.py", "scale = big * big  #",
             "scale = np.abs(big)  #", "a dead zone's stiffness scaled once, not twice, by its row's size",
             shared=True),
    Mutation("weight in the accelerations", "vffs_mj/screens/base.py",
             "np.outer(np.sin(omega * np.asarray(t, dtype=float)), self.forcing) * omega ** 2 + self.weight",
             "np.outer(np.sin(omega * np.asarray(t, dtype=float)), self.forcing) * omega ** 2",
             "the accelerations of a motion without the constant force", shared=True),
)

TESTS = ("tests/test_screens.py", "tests/test_planar.py", "tests/test_operating.py", "tests/test_periodic.py",
         "tests/test_analytic.py", "tests/test_planar_design.py")
"""The tests each mutation is run against: the screens' own and the paper's screen's main ones."""

_IGNORE = shutil.ignore_patterns(".git", ".venv", "__pycache__", ".pytest_cache", ".ruff_cache", ".hypothesis",
                                 "_build", "results")


def _screen_of(test_id: str) -> str:
    """Which screen a failing test is about, from its file, name and parameters: planar, paper or
    both (the special-case tests run the two and compare them)."""
    if re.search(r"special|both|either|each_preset", test_id):
        return "both"
    planar = bool(re.search(r"planar|asym|inclined|analytic_rows|trajector|ellipse", test_id, re.I))
    paper = bool(re.search(r"\[paper\]|\[paper-strong|paper_screen|test_operating|test_periodic|test_analytic|"
                           r"closed_form|strong", test_id))
    return "both" if planar and paper else "planar" if planar else "paper" if paper else "?"


def run(mutation: Mutation, tests, workers: int) -> dict:
    """Apply ``mutation`` to a copy of the tree and run ``tests`` on it."""
    with tempfile.TemporaryDirectory(prefix="vffs-mutant-") as tmp:
        tree = Path(tmp) / "tree"
        shutil.copytree(ROOT, tree, ignore=_IGNORE)
        target = tree / mutation.path
        text = target.read_text()
        if text.count(mutation.old) != 1:
            raise SystemExit(f"mutation {mutation.name!r}: {mutation.old!r} is not once in {mutation.path}")
        target.write_text(text.replace(mutation.old, mutation.new))
        env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", str(workers),
                               "--dist", "loadgroup", "-o", "addopts=", *tests], cwd=tree, env=env, capture_output=True, text=True)
        seconds = time.perf_counter() - t0
    failed = sorted(set(re.findall(r"^(?:FAILED|ERROR) (\S+)", proc.stdout, re.M)))
    return {"mutation": mutation.name, "file": mutation.path, "shared": mutation.shared, "caught": bool(failed),
            "failed": failed, "screens": sorted({_screen_of(f) for f in failed}), "seconds": seconds,
            "returncode": proc.returncode, "tail": proc.stdout[-600:]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one mutation against one test (smoke test)")
    ap.add_argument("--out", default="results/mutations", help="output folder")
    ap.add_argument("--only", nargs="*", help="names of the mutations to run (default: all)")
    ap.add_argument("--tests", nargs="*", help=f"test paths (default: {' '.join(TESTS)})")
    ap.add_argument("--workers", type=int, default=2, help="pytest-xdist workers (default 2)")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    tests = list(args.tests or TESTS)
    if args.quick:
        chosen = [next(m for m in MUTATIONS if m.name == "modal damping doubled")]
        tests = ["tests/test_screens.py::test_modal_damping_ratios_against_the_complex_eigenvalues"]
    rows = []
    for m in chosen:
        r = run(m, tests, args.workers)
        rows.append(r)
        print(f"{m.name:34s} {'caught' if r['caught'] else 'SURVIVED':9s} {len(r['failed']):3d} failing "
              f"({', '.join(r['screens']) or '-'}), {r['seconds']:.0f} s", flush=True)
        if r["returncode"] not in (0, 1):
            print(r["tail"], file=sys.stderr)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "mutations.csv", ["mutation", "file", "shared", "caught", "failing_tests", "screens", "seconds"],
                [{"mutation": r["mutation"], "file": r["file"], "shared": r["shared"], "caught": r["caught"],
                  "failing_tests": len(r["failed"]), "screens": " ".join(r["screens"]),
                  "seconds": f"{r['seconds']:.1f}"} for r in rows])
    lines = [made_by, "", f"Tests: {' '.join(tests)}", "",
             "| mutation | file | shared | caught | failing tests | first failures |", "|---|---|---|---|---|---|"]
    for m, r in zip(chosen, rows):
        first = "; ".join(f.split("::", 1)[-1] for f in r["failed"][:3])
        lines.append(f"| {m.name}: {m.what} | `{m.path}` | {'yes' if m.shared else ''} | "
                     f"{'yes' if r['caught'] else '**no**'} | {len(r['failed'])} | {first} |")
    caught = sum(r["caught"] for r in rows)
    lines += ["", f"{caught} of {len(rows)} mutations caught."]
    write_data_atomic(out / "mutations.md", "\n".join(lines) + "\n")
    print(f"{caught} of {len(rows)} caught; wrote {out / 'mutations.md'}")
    return 0 if caught == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
