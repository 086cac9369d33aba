"""Bad input and failures (issue #10): no crash, no traceback, no silently wrong answer."""

import csv
import signal
import subprocess
import sys
import time

import numpy as np
import pytest


def run_cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "vffs_mj.cli", *args], capture_output=True, text=True, **kw)


def test_ctrl_c_during_a_mujoco_sweep_stops_the_workers_and_keeps_the_finished_points(tmp_path):
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "vffs_mj.cli", "sweep", "--method", "mujoco",
                             "--omega", "1:150:2000", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(5.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err  # not 139 (segfault) nor 1
    assert "Traceback" not in err
    assert err.strip().count("\n") == 0 and err.startswith("vffs: interrupted: kept")
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert rows and {r["direction"] for r in rows} <= {"up", "down"}
    assert all(np.isfinite(float(r["B2_mm"])) for r in rows)
    assert sum(r["converged"] == "false" for r in rows) <= 2  # at most the point cut short a direction
    assert not list(out.glob(".*.part"))
