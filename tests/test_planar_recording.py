"""The planar screen's rerun recording (issue #23 item 5): the frames pitching, the panels coloured
by tension, the trajectories at the three places; read back and compared with the exact orbit."""

import numpy as np
import pytest
from rerun.chunk import RrdReader
from test_recording import _columns, _values  # the readers of the 2-DOF recording's tests

import vffs_mj as vf
from vffs_mj.errors import ParamError
from vffs_mj.planar.recording import log_planar


@pytest.fixture(scope="module")
def planar():
    return vf.Params.preset("paper-planar")


def test_recording_holds_the_exact_orbit(tmp_path, planar):
    omega = 100.0
    sweep = vf.planar_sweep(planar, [95.0, 100.0, 105.0], method="periodic", progress=False)
    path = log_planar(planar, omega, tmp_path / "planar.rrd", periods=1, sweep=sweep)
    cols = _columns(path)
    orbit = vf.planar_orbit(planar, omega)
    # The pitch signals against the orbit's extremes from the exact kernel (720 samples a period:
    # the sampled extreme is within 1 - cos(pi / 720) = 1e-5 of the true one).
    for frame, j in (("main", 2), ("floating", 5)):
        pitch = _values(cols[f"/signals/{frame}_pitch_mrad"], "Scalars:scalars").astype(float)
        assert pitch.size == 720
        np.testing.assert_allclose(pitch.max(), orbit.hi[j] * 1e3, rtol=1e-4)
        np.testing.assert_allclose(pitch.min(), orbit.lo[j] * 1e3, rtol=1e-4)
    # One force signal a panel, and the colours: grey exactly where a panel is slack.
    n = planar.panels.count
    forces = np.stack([_values(cols[f"/signals/panel{k}_force_N"], "Scalars:scalars").astype(float)
                       for k in range(1, n + 1)], axis=1)
    assert forces.max() > 0 and (forces == 0).any()
    colours = _values(cols["/screen/panels"], "LineStrips3D:colors").astype(np.uint32)
    assert colours.size == forces.size
    grey = colours == ((150 << 24) | (150 << 16) | (150 << 8) | 255)
    np.testing.assert_array_equal(grey.reshape(forces.shape), forces <= 0)
    # The trajectories at the three places of both frames, closed, and the sweep's curves.
    for place in ("feed", "centre", "discharge"):
        for frame in ("main", "floating"):
            assert f"/screen/trajectories/{place}_{frame}/path" in cols
    b2 = _values(cols["/curves/B2/periodic_grid"], "Scalars:scalars").astype(float)
    np.testing.assert_allclose(b2, [float(r.values["B2_mm"]) for r in sweep.method_rows("periodic", "grid")],
                               rtol=1e-12)
    assert len(RrdReader(path).blueprints()) == 1


def test_recording_refuses_a_screen_on_one_line(tmp_path, paper):
    with pytest.raises(ParamError, match="planar screen"):
        log_planar(paper, 100.0, tmp_path / "x.rrd")
    assert not (tmp_path / "x.rrd").exists()


def test_cli_sweep_writes_the_planar_recording(tmp_path):
    from vffs_mj.cli import main

    rrd = tmp_path / "p.rrd"
    assert main(["sweep", "--preset", "paper-planar", "--method", "periodic", "--omega", "90:110:3",
                 "--out", str(tmp_path / "out"), "--rrd", str(rrd), "--quiet"]) == 0
    assert "/signals/main_pitch_mrad" in _columns(rrd)


def test_recording_of_a_rotor_driven_run(tmp_path, planar):
    # vffs simulate --rrd with a planar config: the run's own samples, the rotors' signals added.
    from vffs_mj.cli import main
    from vffs_mj.planar.recording import log_planar_series
    from vffs_mj.planar.simulate import ROTOR_COLUMNS

    series = vf.planar_simulate(planar.replace(**{"planar.exciter_drive": "twin-motors"}), 100.0, 0.3)
    path = log_planar_series(series, tmp_path / "run.rrd", max_frames=100)
    cols = _columns(path)
    pitch = _values(cols["/signals/main_pitch_mrad"], "Scalars:scalars").astype(float)
    np.testing.assert_array_equal(pitch, series.q[:, 2] * 1e3)  # every step, true values
    for k, name in enumerate(ROTOR_COLUMNS):
        np.testing.assert_array_equal(_values(cols[f"/signals/{name}"], "Scalars:scalars").astype(float),
                                      series.rotor[:, k])
    # the 3D view at every k-th step: no more than max_frames frames
    frames = sum(b.num_rows for b in cols["/screen/main_frame/centre_of_mass"] if "Points3D:positions" in b.schema.names)
    assert 50 <= frames <= 100, frames
    rrd = tmp_path / "cli.rrd"
    assert main(["simulate", "--preset", "paper-planar", "--omega", "100", "--duration", "0.1", "--out",
                 str(tmp_path / "out"), "--rrd", str(rrd), "--quiet"]) == 0
    assert "/signals/floating_pitch_mrad" in _columns(rrd) and "/signals/rotor1_speed_rad_s" not in _columns(rrd)
