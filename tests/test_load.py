"""Issue #36 item 4: the ``[load]`` table, the material on the deck as an added mass and damping that
every screen model and solver takes."""

import math

import mujoco
import numpy as np
import pytest

import vffs_mj as vf
from vffs_mj.errors import ParamError
from vffs_mj.screens import screen_model

PAPER = vf.Params.preset("paper")
PLANAR = vf.Params.preset("paper-planar")
LOAD = {"load.mass": 60.0, "load.damping": 800.0}


def test_the_load_table_is_read_checked_and_written():
    p = PAPER.replace(**LOAD)
    assert p.load == vf.LoadParams(mass=60.0, damping=800.0)
    assert vf.Params.preset("paper").load == vf.LoadParams()  # none by default, and not in the TOML
    assert "[load]" not in vf.to_toml(PAPER) and "[load]" in vf.to_toml(p)
    for key, value in (("load.mass", -1.0), ("load.damping", math.nan), ("load.weight", 1.0)):
        with pytest.raises(ParamError, match=key.split(".")[1]):
            PAPER.replace(**{key: value})


def test_the_load_mass_is_carried_half_by_each_frame_in_every_model():
    # eq. (9) splits m3 half to each frame; the load mass is split the same way: every model of the
    # loaded screen is the model with m3 + mass, and its dashpot is c1x + damping on the main frame.
    p = PAPER.replace(**LOAD)
    same = PAPER.replace(**{"screen.m3": PAPER.screen.m3 + 60.0, "screen.c1x": PAPER.screen.c1x + 800.0})
    a, b = screen_model(p), screen_model(same)
    assert np.allclose(a.M, b.M, rtol=0, atol=1e-9) and np.allclose(a.C, b.C, rtol=0, atol=1e-9)
    ra, rb = vf.sweep(p, [90.0, 110.0, 130.0]), vf.sweep(same, [90.0, 110.0, 130.0])
    assert np.allclose(ra.curves[0].B2, rb.curves[0].B2, rtol=1e-12)
    # the foundation takes the isolation springs' force only: the load's dashpot is not on it
    assert a.foundation.Cv[0, 0] == PAPER.screen.c1x
    # the MJCF: the frames' bodies and the main joint's dashpot
    m = mujoco.MjModel.from_xml_string(a.mjcf_text())
    assert m.body("main_frame").mass[0] == pytest.approx(PAPER.screen.main_mass + 30.0, rel=1e-12)
    assert m.body("floating_frame").mass[0] == pytest.approx(PAPER.screen.floating_mass + 30.0, rel=1e-12)
    assert m.dof_damping[m.joint("main").dofadr[0]] == pytest.approx(PAPER.screen.c1x + 800.0, rel=1e-12)


def test_the_planar_screen_takes_the_load_on_both_frames_and_normal_to_the_deck():
    p = PLANAR.replace(**LOAD)
    a, e = screen_model(p), screen_model(PLANAR)
    m = mujoco.MjModel.from_xml_string(a.mjcf_text())
    me = mujoco.MjModel.from_xml_string(e.mjcf_text())
    assert m.body("main_frame").mass[0] - me.body("main_frame").mass[0] == pytest.approx(30.0, rel=1e-9)
    assert m.body("floating_frame").mass[0] - me.body("floating_frame").mass[0] == pytest.approx(30.0, rel=1e-9)
    assert m.dof_damping[m.joint("main_normal").dofadr[0]] == pytest.approx(800.0, rel=1e-12)
    assert np.trace(a.M) - np.trace(e.M) > 0 and np.trace(a.C) > np.trace(e.C)
    # the exact method and MuJoCo agree on the loaded screen as on the empty one (MuJoCo's time
    # marching against the closed-form orbit: 0.1 % at 100 rad/s on paper-planar; bound 1 %)
    r = vf.sweep(p, [100.0], method=("periodic", "mujoco"), direction="up")
    b2 = {c.method: c.B2[0] for c in r.curves}
    assert b2["mujoco"] == pytest.approx(b2["periodic"], rel=0.01)
    empty = vf.sweep(PLANAR, [100.0], method="periodic").curves[0].B2[0]
    assert abs(b2["periodic"] - empty) > 1e-3 * empty  # and the load moves the answer
