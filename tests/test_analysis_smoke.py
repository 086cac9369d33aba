"""Smoke tests of every analysis script: ``--quick`` runs finish, exit 0 and print their tables.

Each script runs as a subprocess with the test interpreter (``sys.executable``), headless, in a
temporary output folder; the reduced ``--quick`` grids take a few seconds each on 2 cores. No
timing is asserted: timings belong to the benchmark.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ANALYSIS = ROOT / "analysis"
SCRIPTS = sorted(p.name for p in ANALYSIS.glob("*.py"))


def run_script(name, *args, timeout=300):
    env = dict(os.environ, MPLBACKEND="Agg", MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    return subprocess.run([sys.executable, str(ANALYSIS / name), *args], capture_output=True, text=True,
                          cwd=ROOT, env=env, timeout=timeout)


@pytest.mark.parametrize("name", SCRIPTS)
def test_help(name):
    proc = run_script(name, "--help", timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "--quick" in proc.stdout and "--out" in proc.stdout


def test_every_script_is_smoke_tested():
    tested = {"benchmark.py", "convergence.py", "panel_convergence.py", "render_screen.py", "paper_figures.py"}
    assert set(SCRIPTS) <= tested | set(EXTRA_QUICK), set(SCRIPTS) - tested


EXTRA_QUICK = {"sommerfeld.py": "sommerfeld.csv", "periodic_benchmark.py": "periodic_benchmark.md",
               "design_benchmark.py": "design_benchmark.csv", "fit_benchmark.py": "fit_benchmark.csv",
               "mujoco_periodic.py": "mujoco_periodic.md", "neimark_sacker.py": "neimark_sacker.md",
               "ramp_rate.py": "ramp_rate.csv", "panel_chaos.py": "panel_sensitivity.csv",
               "import_graph.py": "import_graph.png", "dask_break_even.py": "dask_break_even.md",
               "chart_benchmark.py": "chart_benchmark.md", "period_map_reference.py": "period_map_reference.npz",
               "peer_benchmark.py": "peer_benchmark.md", "planar_exciter_study.py": "planar_exciter_study.csv",
               "planar_accuracy.py": "planar_accuracy.md"}
"""Scripts smoke-tested by the generic quick run below: name -> the file or folder it writes."""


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


def test_panel_convergence_quick(tmp_path):
    proc = run_script("panel_convergence.py", "--quick", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = (tmp_path / "panel_convergence.csv").read_text().splitlines()
    assert lines[0].startswith("n_links,timestep_s,slack_mm,stiffness_N_per_m") and len(lines) == 3


def test_render_screen_quick(tmp_path):
    out = tmp_path / "screen.png"
    proc = run_script("render_screen.py", "--quick", "--out", str(out))
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", sorted(EXTRA_QUICK))
def test_other_scripts_quick(tmp_path, name):
    proc = run_script(name, "--quick", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / EXTRA_QUICK[name]).exists()
