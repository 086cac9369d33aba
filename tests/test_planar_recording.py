"""The rerun recording of the planar screen (vffs_mj.output.rerun, written once for every screen): the
frames pitching, the panels coloured by tension, the measuring points' paths; read back and compared
with the exact orbit."""

import numpy as np
import pytest
from rerun.chunk import RrdReader
from test_recording import _columns, _values  # the readers of the 2-DOF recording's tests

import vffs_mj as vf
from vffs_mj.errors import ParamError
from vffs_mj.exact.periodic import periodic_orbit
from vffs_mj.output.rerun import log_orbit, log_simulation, log_sweep
from vffs_mj.results import ROTOR_COLUMNS


@pytest.fixture(scope="module")
def planar():
    return vf.Params.preset("paper-planar")


def test_recording_holds_the_exact_orbit(tmp_path, planar):
    omega = 100.0
    path = log_orbit(planar, omega, tmp_path / "planar.rrd", periods=1)
    cols = _columns(path)
    orbit = periodic_orbit(planar, omega)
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
    for k in range(1, n + 1):
        colours = _values(cols[f"/screen/panels/panel{k}"], "Capsules3D:colors").astype(np.uint32)
        grey = colours == ((150 << 24) | (150 << 16) | (150 << 8) | 255)
        np.testing.assert_array_equal(grey, forces[:, k - 1] <= 0)
    # The measuring points of both frames, each with its closed path over the period.
    for place in ("feed", "centre", "discharge"):
        for frame in ("main", "floating"):
            assert f"/screen/points/{place}_{frame}/path" in cols
    # The bodies move in the MJCF's tree: the main frame pitches under the deck.
    quat = _values(cols["/screen/deck/main_frame"], "Transform3D:quaternion").reshape(-1, 4)
    # a rotation about y by theta has quaternion (0, sin(theta/2), 0, cos(theta/2)); magnified x40
    theta = 2 * np.arcsin(quat[:, 1])
    np.testing.assert_allclose(theta.max(), 40 * orbit.hi[2], rtol=1e-3)
    assert len(RrdReader(path).blueprints()) == 1


def test_a_sweep_recording_of_the_planar_screen(tmp_path, planar):
    sweep = vf.sweep(planar, [95.0, 100.0, 105.0], method="periodic")
    cols = _columns(log_sweep(sweep, tmp_path / "sweep.rrd"))
    b2 = _values(cols["/curves/B2/periodic/branch0"], "Scalars:scalars").astype(float)
    curve = sweep.curve("periodic")
    np.testing.assert_allclose(np.sort(b2), np.sort(np.unique(np.round(curve.B2 * 1e3, 12))), rtol=1e-9)
    assert "/signals/main_pitch_mrad" in cols  # the exact orbit at three quarters of the range


def test_recording_bad_input_is_one_line(tmp_path, planar):
    with pytest.raises(ParamError, match="omega"):
        log_orbit(planar, -1.0, tmp_path / "x.rrd")
    assert not (tmp_path / "x.rrd").exists()


def test_cli_sweep_writes_the_planar_recording(tmp_path):
    from vffs_mj.cli import main

    rrd = tmp_path / "p.rrd"
    assert main(["sweep", "--preset", "paper-planar", "--method", "periodic", "--omega", "90:110:3",
                 "--out", str(tmp_path / "out"), "--rrd", str(rrd), "--quiet"]) == 0
    assert "/signals/main_pitch_mrad" in _columns(rrd)


def test_recording_of_a_rotor_driven_run(tmp_path, planar):
    # vffs simulate --rrd with a planar config: the run's samples, the rotors' signals added.
    from vffs_mj.cli import main

    series = vf.simulate(planar.replace(**{"planar.exciter_drive": "twin-motors"}), 100.0, 0.3)
    path = log_simulation(series, tmp_path / "run.rrd", max_frames=100)
    cols = _columns(path)
    pitch = _values(cols["/signals/main_pitch_mrad"], "Scalars:scalars").astype(float)
    step = int(np.ceil(len(series.time) / 100))
    np.testing.assert_array_equal(pitch, series.q[::step, 2] * 1e3)  # every k-th step, true values
    assert 50 <= pitch.size <= 100, pitch.size
    for k, name in enumerate(ROTOR_COLUMNS):
        np.testing.assert_array_equal(_values(cols[f"/signals/{name}"], "Scalars:scalars").astype(float),
                                      series.rotor[::step, k])
    rrd = tmp_path / "cli.rrd"
    assert main(["simulate", "--preset", "paper-planar", "--omega", "100", "--duration", "0.1", "--out",
                 str(tmp_path / "out"), "--rrd", str(rrd), "--quiet"]) == 0
    assert "/signals/floating_pitch_mrad" in _columns(rrd) and "/signals/rotor1_speed_rad_s" not in _columns(rrd)
