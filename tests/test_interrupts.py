"""Ctrl-C as a terminal sends it: every long command keeps its finished work, in one line, at once.

Each command runs in its own session with stderr on a pseudo-terminal (so its progress bar is
drawn, as a user sees it); once the bar shows finished work, SIGINT goes to the whole process
group, dask's worker processes included. The command must exit with 130, print one
``vffs: interrupted: kept ...`` line and nothing else (no traceback, no dask log line), and leave
the finished work in its usual files, complete (no temporary ``.part`` file). The exit is timed
and printed; the bound asserted (20 s) is headroom for a loaded machine, not the goal (within 2 s
without a plot: measured below 1.5 s on an idle machine).
"""

import csv
import os
import pty
import re
import select
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

EXIT_BOUND_S = 20.0
START_BOUND_S = 240.0  # a loaded CI machine starts a dask cluster slowly


def _read(fd, timeout):
    r, _, _ = select.select([fd], [], [], timeout)
    if not r:
        return b""
    try:
        return os.read(fd, 65536)
    except OSError:  # the child closed the terminal
        return b""


def interrupt_when(argv, ready, cwd=None, sig=signal.SIGINT, group=True):
    """Run ``vffs argv``; when ``ready(text so far, process)`` holds, send ``sig`` to its process group
    (``group``: as a terminal sends Ctrl-C) or to the process alone (as ``timeout`` sends SIGTERM).

    Returns (exit status, seconds from the signal to the exit, everything on the terminal)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "vffs_mj.cli", *argv], stdin=subprocess.DEVNULL,
                            stdout=slave, stderr=slave, start_new_session=True, cwd=cwd)
    os.close(slave)
    text = b""
    t0 = time.monotonic()
    try:
        while not _ready(ready, text.decode(errors="replace"), proc):
            assert proc.poll() is None, f"ended before the interrupt: {text.decode(errors='replace')[-2000:]}"
            assert time.monotonic() - t0 < START_BOUND_S, "no progress to interrupt"
            text += _read(master, 0.2)
        (os.killpg if group else os.kill)(proc.pid, sig)
        t_signal = time.monotonic()
        while proc.poll() is None and time.monotonic() - t_signal < EXIT_BOUND_S:
            text += _read(master, 0.05)
        elapsed = time.monotonic() - t_signal
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            pytest.fail(f"still running {EXIT_BOUND_S} s after Ctrl-C: {text.decode(errors='replace')[-2000:]}")
        while chunk := _read(master, 0.2):
            text += chunk
    finally:
        os.close(master)
    print(f"{argv[0]}: exit {elapsed:.2f} s after {signal.Signals(sig).name}")
    return proc.returncode, elapsed, text.decode(errors="replace")


def _ready(ready, text, proc):
    try:
        return ready(text, proc)
    except TypeError:
        return ready(text)


def done(label, at_least=1):
    """``ready``: the progress bar ``label [...] k/N`` shows k >= at_least."""
    pattern = re.compile(re.escape(label) + r" \[[#-]+\] (\d+)/")

    def ready(text):
        counts = [int(m) for m in pattern.findall(text)]
        return bool(counts) and max(counts) >= at_least
    return ready


def check_one_line(text, start="vffs: interrupted: kept "):
    """The terminal holds progress bars and exactly one line of the command's own: the interrupt's."""
    assert "Traceback" not in text
    assert "distributed" not in text and "WARNING" not in text and "ERROR" not in text, text[-3000:]
    lines = [s.strip() for s in re.split(r"[\r\n]+", text) if s.strip()]
    own = [s for s in lines if not re.match(r"^[\w -]+ \[[#-]+\] \d+/\d+", s)]
    assert len(own) == 1 and own[0].startswith(start), own
    return own[0]


def no_part_files(folder):
    assert not list(folder.glob(".*.part")) and not list(folder.glob("*.part"))


def test_ctrl_c_during_a_mujoco_sweep_stops_the_workers_and_keeps_the_finished_points(tmp_path):
    out = tmp_path / "o"
    rc, _, text = interrupt_when(["sweep", "--method", "mujoco", "--omega", "1:150:2000", "--out", str(out)],
                                 done("mujoco sweep", 6))
    assert rc == 130, text  # not 139 (a crash inside rollout) nor 1
    check_one_line(text)
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert rows and {r["direction"] for r in rows} <= {"up", "down"}
    assert all(np.isfinite(float(r["B2_mm"])) for r in rows)
    assert sum(r["converged"] == "false" for r in rows) <= 2  # at most the point cut short a direction
    no_part_files(out)


MAP = ["--omega", "115", "--set", "panels.slack=0.03", "--set", "panels.k3=5e6",
       "--vary", "panels.slack=0.02:0.04:12", "--vary", "panels.k3=3e6:6e6:40", "--workers", "2"]


@pytest.mark.xdist_group("dask")
def test_ctrl_c_during_a_map_keeps_the_finished_rows_and_closes_the_cluster_quietly(tmp_path):
    import xarray as xr

    out = tmp_path / "map"
    rc, _, text = interrupt_when(["map", *MAP, "--out", str(out)], done("map", 2))
    assert rc == 130, text
    line = check_one_line(text)
    kept = int(re.search(r"kept (\d+) of 40 rows", line).group(1))
    assert 2 <= kept < 40
    assert not (out / "map.png").exists()  # no plot for a partial map (the line says so)
    ds = xr.open_dataset(out / "map.nc", engine="scipy")
    assert ds.attrs["partial"] == 1 and ds.attrs["rows_finished"] == kept
    finished = np.isfinite(ds["B2_mm"].values).any(axis=1)
    assert finished.sum() == kept  # the finished rows hold numbers, the others NaN
    rows = list(csv.DictReader(open(out / "map.csv")))
    assert len(rows) == 12 * kept
    no_part_files(out)


@pytest.fixture
def port_8787_taken():
    """Another cluster's dashboard on dask's default port (as a user with a notebook cluster has,
    or a concurrent test): the command must not warn about it."""
    s = socket.socket()
    try:
        s.bind(("127.0.0.1", 8787))
        s.listen()
    except OSError:
        pass  # taken already: just as good
    yield
    s.close()


@pytest.mark.xdist_group("dask")
def test_ctrl_c_during_a_monte_carlo_keeps_the_finished_samples(tmp_path, port_8787_taken):
    out = tmp_path / "robust"
    rc, _, text = interrupt_when(["robust", "--omega", "115", "--set", "panels.slack=0.03", "--set", "panels.k3=5e6",
                                  "--samples", "400", "--scatter", "panels.slack=0.002", "--workers", "2",
                                  "--out", str(out)], done("robust", 1))
    assert rc == 130, text
    line = check_one_line(text)
    kept = int(re.search(r"kept (\d+) of 400 samples", line).group(1))
    rows = list(csv.DictReader(open(out / "robust.csv")))
    assert len(rows) == kept and kept % 8 == 0 and 0 < kept < 400  # whole batches of 8
    # the seeded draw is kept: sample numbers identify each sample's place in it
    assert len({r["sample"] for r in rows}) == kept
    assert not (out / "robust.png").exists()
    no_part_files(out)


def test_ctrl_c_during_a_run_up_writes_the_run_so_far(tmp_path):
    out = tmp_path / "ru"
    rc, _, text = interrupt_when(["runup", "--to", "98.6", "--ramp-time", "120", "--out", str(out)],
                                 done("run-up", 20))
    assert rc == 130, text
    line = check_one_line(text)
    t_end = float(re.search(r"up to t = ([\d.]+) s", line).group(1))
    data = np.loadtxt(out / "runup.csv", delimiter=",", skiprows=1)
    assert data[-1, 0] == pytest.approx(t_end, abs=0.01) and 0 < t_end < 120
    assert np.all(np.isfinite(data))
    no_part_files(out)


def test_ctrl_c_during_a_fit_keeps_the_best_parameters_marked_not_converged(tmp_path):
    truth = tmp_path / "truth"
    subprocess.run([sys.executable, "-m", "vffs_mj.cli", "sweep", "--method", "analytic", "--omega", "60:130:40",
                    "--out", str(truth), "--quiet"], check=True, capture_output=True)
    with open(truth / "sweep.csv") as fh:  # the analytic curve's own points, thinned to 30
        rows = list(csv.DictReader(fh))
    measured = tmp_path / "measured.csv"
    with open(measured, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["omega_rad_s", "B1_mm", "B2_mm"])
        for r in rows[:: max(1, len(rows) // 30)]:
            w.writerow([r["omega_rad_s"], r["B1_mm"], r["B2_mm"]])
    out = tmp_path / "fit"
    argv = ["fit", str(measured), "--fit", "screen.k2x,screen.c2x,panels.k3,panels.slack",
            "--set", "screen.k2x=2.5e6", "--set", "panels.k3=8e5", "--starts", "8", "--out", str(out)]
    started = []

    def ready(text):  # no progress bar: a moment after the fit has begun
        if "fitting" in text and not started:
            started.append(time.monotonic())
        return bool(started) and time.monotonic() - started[0] > 2.0

    rc, _, text = interrupt_when(argv, ready)
    assert rc == 130, text
    text = text[text.index("fitting") + len("fitting"):].split("\n", 1)[1]  # after the start line
    check_one_line(text)
    params = list(csv.DictReader(open(out / "fit_params.csv")))
    assert [r["key"] for r in params] == ["screen.k2x", "screen.c2x", "panels.k3", "panels.slack"]
    assert all(r["converged"] == "false" for r in params)
    assert all(np.isfinite(float(r["value"])) for r in params) and all(r["stderr"] in ("", "nan") for r in params)
    assert (out / "fit.toml").read_text().startswith("# interrupted")
    no_part_files(out)


def test_sigterm_is_taken_as_ctrl_c_and_exits_143(tmp_path):
    # Issue #33 item 6: SIGTERM (what timeout, a batch system or a container stop sends, to the
    # process alone) ended every command with -15, no message, the finished work lost.
    out = tmp_path / "o"
    rc, _, text = interrupt_when(["sweep", "--method", "mujoco", "--omega", "1:150:2000", "--out", str(out)],
                                 done("mujoco sweep", 6), sig=signal.SIGTERM, group=False)
    assert rc == 143, text
    check_one_line(text, "vffs: terminated (SIGTERM): kept ")
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert rows and all(np.isfinite(float(r["B2_mm"])) for r in rows)
    no_part_files(out)


def _group_left(pgid) -> bool:
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False


@pytest.mark.xdist_group("dask")
def test_sigterm_during_a_map_leaves_no_worker_behind(tmp_path):
    out = tmp_path / "map"
    holder = {}

    def ready(text, proc):
        holder["pgid"] = proc.pid
        return done("map", 1)(text)

    rc, _, text = interrupt_when(["map", *MAP, "--out", str(out)], ready, sig=signal.SIGTERM, group=False)
    assert rc == 143, text
    check_one_line(text, "vffs: terminated (SIGTERM): kept ")
    t0 = time.monotonic()
    while _group_left(holder["pgid"]) and time.monotonic() - t0 < 10:
        time.sleep(0.2)
    assert not _group_left(holder["pgid"]), "a process of the command's group outlived it"


def test_ctrl_c_during_a_bed_on_the_screen_keeps_the_run_so_far(tmp_path):
    # Issue #36 item 5: the bed's run stops at its next sample and writes what it marched.
    out = tmp_path / "o"
    rc, _, text = interrupt_when(["bed", "--preset", "paper-planar", "--omega", "100", "--duration", "5",
                                  "--warmup", "0", "--no-empty", "--out", str(out)], done("bed on the screen", 12))
    assert rc == 130, text
    line = check_one_line(text)
    assert "the bed's run up to t = " in line
    row = next(csv.DictReader(open(out / "bed_summary.csv")))
    assert 0.1 < float(row["duration_s"]) < 5.0
    assert not (out / "bed.png").exists()
    no_part_files(out)


def _descendants(pid):
    """The process ids below ``pid`` (from /proc)."""
    parent = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    parent[int(entry)] = int(fh.read().rsplit(")", 1)[1].split()[1])
            except OSError:
                pass
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parent.items() if pp in frontier} - found
        found |= frontier
    return found


@pytest.mark.parametrize("command", ["map", "robust"])
def test_ctrl_c_while_the_local_cluster_starts_stops_the_run(tmp_path, command):
    # #33 item 7: a Ctrl-C during the workers' start (1-15 s under load) was lost (SIGINT ignored
    # while they started): the run went on to the end with exit 0. Now the workers fork from a
    # forkserver started ignoring it, and this process notes it and stops once the start is over.
    out = tmp_path / "o"
    argv = (["map", *MAP] if command == "map" else
            ["robust", "--omega", "115", "--set", "panels.slack=0.03", "--set", "panels.k3=5e6", "--scatter",
             "panels.slack=0.002", "--samples", "400", "--workers", "2"])
    # the signal when the workers' processes exist but no work has shown: inside the cluster's start
    rc, _, text = interrupt_when([*argv, "--out", str(out)],
                                 lambda text, proc: len(_descendants(proc.pid)) >= 3 and "[" not in text)
    assert rc == 130, text
    assert "Traceback" not in text
    assert "vffs: interrupted" in text, text[-2000:]


def test_ctrl_c_during_a_bed_map_keeps_the_finished_cells(tmp_path):
    # Issue #36 item 5: a bed map in this process stops in its running cell and writes the cells
    # that finished (map.nc says partial = 1).
    out = tmp_path / "o"
    rc, _, text = interrupt_when(["map", "--preset", "paper-planar", "--omega", "100", "--vary",
                                  "bed.feed_rate=0.3:1.4:3", "--duration", "0.13", "--warmup", "0", "--start", "empty",
                                  "--no-empty", "--workers", "0", "--out", str(out)], done("bed map", 1))
    assert rc == 130, text
    line = check_one_line(text)
    assert "of 3 cells" in line, line
    rows = list(csv.DictReader(open(out / "map.csv")))
    assert 1 <= len(rows) < 3 and rows[0]["bed.feed_rate"] == "0.3"
    import xarray as xr

    assert xr.open_dataset(out / "map.nc", engine="scipy").attrs["partial"] == 1
    no_part_files(out)
