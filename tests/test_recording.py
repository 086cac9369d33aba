"""rerun recordings read back with rerun.chunk.RrdReader."""

import numpy as np
import pyarrow as pa
from rerun.chunk import RrdReader

from vffs_mj.mj.engine import simulate
from vffs_mj.output.rerun import log_simulation, log_sweep
from vffs_mj.sweeps import sweep as run


def _columns(path):
    out = {}
    for chunk in RrdReader(path).stream().to_chunks():
        out.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())
    return out


def _values(batches, column):
    vals = []
    for b in batches:
        if column in b.schema.names:
            col = b.column(column)
            while pa.types.is_list(col.type) or pa.types.is_large_list(col.type) or pa.types.is_fixed_size_list(col.type):
                col = col.flatten()
            vals.append(np.asarray(col.to_numpy(zero_copy_only=False), dtype=float))
    return np.concatenate(vals) if vals else np.array([])


def test_simulation_round_trip(tmp_path, paper):
    series = simulate(paper, 100.0, 0.3, from_rest=True)
    path = log_simulation(series, tmp_path / "sim.rrd")
    cols = _columns(path)
    for entity in ["/screen/main_frame", "/screen/main_frame/floating_frame", "/signals/x1_mm",
                   "/signals/x2_mm", "/signals/panel_force_N", "/signals/exciter_force_N",
                   "/screen/exciter_force", *(f"/screen/panels/panel{i}" for i in range(1, 9))]:
        assert entity in cols, entity
    x1 = _values(cols["/signals/x1_mm"], "Scalars:scalars")
    np.testing.assert_allclose(x1, series.x1 * 1e3, rtol=1e-12, atol=1e-12)
    force = _values(cols["/signals/panel_force_N"], "Scalars:scalars")
    np.testing.assert_allclose(force, series.panel_forces.sum(axis=1), rtol=1e-9, atol=1e-9)
    t = _values(cols["/signals/x1_mm"], "sim_time")
    np.testing.assert_allclose(t * 1e-9, series.time, atol=1e-9)  # durations are stored in ns


def test_sweep_round_trip(tmp_path, paper):
    result = run(paper, np.linspace(60, 120, 7), method="all", direction="both")
    path = log_sweep(result, tmp_path / "sweep.rrd")
    cols = _columns(path)
    b2 = _values(cols["/curves/B2/mujoco_up"], "Scalars:scalars")
    np.testing.assert_allclose(b2, result.curve("mujoco", "up").B2 * 1e3, rtol=1e-12)
    w = _values(cols["/curves/B2/mujoco_up"], "omega_mrad_s")
    np.testing.assert_allclose(w, np.round(result.curve("mujoco", "up").omega * 1e3))
    assert any(e.startswith("/curves/B2/analytic/branch") for e in cols)
    assert "/signals/omega_rad_s" in cols and "/screen/panels/panel1" in cols
    assert len(RrdReader(path).blueprints()) == 1


def test_sweep_motion_is_on_the_frequency_timeline(tmp_path, paper):
    result = run(paper, np.linspace(60, 120, 4), method="mujoco", direction="up")
    cols = _columns(log_sweep(result, tmp_path / "sweep.rrd"))
    seq = _values(cols["/signals/x2_mm"], "omega_mrad_s")
    x2 = _values(cols["/signals/x2_mm"], "Scalars:scalars")
    assert len(seq) == len(x2) and np.all(np.diff(seq) > 0)
    # Each point's samples lie between its frequency and the next one's.
    assert seq.min() == 60000 and seq.max() < 120000 + 20000
