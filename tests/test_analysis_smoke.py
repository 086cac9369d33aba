"""Smoke tests of the analysis scripts: ``--quick`` runs finish, exit 0 and print their tables.

Each script runs as a subprocess with the test interpreter (``sys.executable``), headless, in a
temporary output folder; the reduced ``--quick`` grids take a few seconds each on 2 cores.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ANALYSIS = ROOT / "analysis"


def run_script(name, *args, timeout=120):
    """Run ``analysis/<name> *args`` (no timing is asserted: timings belong to the benchmark)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(ANALYSIS / name), *args], capture_output=True, text=True,
                          cwd=ROOT, env=env, timeout=timeout)


@pytest.mark.parametrize("name", ["benchmark.py", "convergence.py"])
def test_help(name):
    proc = run_script(name, "--help", timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "--quick" in proc.stdout and "--out" in proc.stdout


def test_benchmark_quick(tmp_path):
    proc = run_script("benchmark.py", "--quick", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = proc.stdout
    assert "| method | wall time [s] | points | steps | steps/s | speed-up vs baseline [x] |" in out
    for row in ("engine sweep, MuJoCo rk4", "baseline scipy solve_ivp", "raw mujoco.rollout, 1 thread",
                "raw mujoco.rollout, 2 threads", "Newmark-beta sweep"):
        assert row in out
    assert "max relative difference B1" in out
    assert (tmp_path / "benchmark.md").stat().st_size > 0
    assert (tmp_path / "benchmark.csv").read_text().startswith("method,wall_s,points,steps")


def test_convergence_quick(tmp_path):
    proc = run_script("convergence.py", "--quick", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = proc.stdout
    assert "| integrator, N | max rel. error, linear vs eq. (13) |" in out
    assert "| dt_max [s] |" in out and "| Newmark, N |" in out
    assert "## Conclusion" in out
    assert (tmp_path / "convergence.md").read_text().startswith("# Convergence study")
