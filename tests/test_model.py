"""The MJCF screen: panel forces against eq. (10), masses of eq. (9), scenes that load and step."""

import mujoco
import numpy as np
import pytest

from vffs_mj.files import MJCF_DIR
from vffs_mj.mj.model import build, exciter_control, export_xml, panel_force
from vffs_mj.screens.two_dof_mjcf import SCREEN_SCENE_XML as SCENE_XML


def eq10(x2, k3, e):
    """Dead-zone restoring force of the panels, eq. (10) of the paper."""
    x2 = np.asarray(x2)
    return np.where(x2 > e, k3 * (x2 - e), np.where(x2 < -e, k3 * (x2 + e), 0.0))


def panel_generalized_force(sm, x2):
    """-(generalised spring force on the shear joint) minus the shear spring: the panels' pull."""
    m = sm.model
    d = mujoco.MjData(m)
    out = []
    dof = m.jnt_dofadr[m.joint("shear").id]
    for x in x2:
        d.qpos[:] = 0
        d.qpos[sm.qpos_x2] = x
        mujoco.mj_forward(m, d)
        out.append(-(d.qfrc_spring[dof] + m.jnt_stiffness[m.joint("shear").id] * x))
    return np.array(out)


@pytest.mark.parametrize("count, stiffness, slack", [(8, 121000.0, 0.006), (4, 3e5, 0.012), (12, 5e4, 0.0)])
def test_tendon_panels_reproduce_eq10(paper, count, stiffness, slack):
    params = paper.replace(**{"panels.count": count, "panels.stiffness": stiffness, "panels.slack": slack})
    sm = build(params)
    assert len(sm.panels) == count
    e = slack
    # Offset by an irrational step so that no sample sits on +-e within round-off, where the
    # force is zero to 1e-12 N either way and a relative error means nothing.
    x2 = np.concatenate([np.linspace(-0.05, 0.05, 101) + 1e-5 * np.sqrt(2),
                         [e * 1.0001, -e * 1.0001, e * 1.5, -e * 3, e * 0.9999, -e * 0.5]])
    force = panel_generalized_force(sm, x2)
    expected = eq10(x2, params.panels.k3, e)
    pulling = expected != 0
    assert np.all(force[~pulling] == 0.0)
    np.testing.assert_allclose(force[pulling], expected[pulling], rtol=1e-9)
    # Same force from the tendon lengths.
    d = mujoco.MjData(sm.model)
    d.qpos[sm.qpos_x2] = 0.03
    mujoco.mj_forward(sm.model, d)
    assert sm.panel_forces(d.ten_length).sum() == pytest.approx(float(eq10(0.03, params.panels.k3, e)), rel=1e-9)
    # the MjData itself is taken; a length array of the wrong size is one clear line, not an IndexError
    np.testing.assert_array_equal(sm.panel_forces(d), sm.panel_forces(d.ten_length))
    from vffs_mj.errors import ParamError

    with pytest.raises(ParamError, match=r"expected the model's \d+ tendon lengths"):
        sm.panel_forces(d.ten_length[:1])


def test_no_panels(paper):
    sm = build(paper.replace(**{"panels.count": 0}))
    assert sm.panels == () and sm.model.ntendon == 0
    np.testing.assert_array_equal(panel_generalized_force(sm, [-0.05, 0.05]), 0.0)


def test_masses_and_springs_follow_eq9(paper):
    m = build(paper).model
    s = paper.screen
    assert m.body("main_frame").mass[0] == pytest.approx(916 + 39 / 2)
    assert m.body("floating_frame").mass[0] == pytest.approx(310 + 39 / 2)
    # Mass matrix in (x1, x2): [[m1+m2+m3, -(m2+m3/2)], [-(m2+m3/2), m2+m3/2]] (eq. 9).
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    np.testing.assert_allclose(M, [[1265.0, -329.5], [-329.5, 329.5]], rtol=1e-12)
    assert m.jnt_stiffness[m.joint("main").id] == s.k1x
    assert m.dof_damping[m.joint("shear").id] == s.c2x
    assert m.actuator_gear[m.actuator("exciter").id, 0] == pytest.approx(48.78 * 0.08545)


@pytest.mark.parametrize("xml", sorted(MJCF_DIR.glob("*/scene.xml")) + sorted(MJCF_DIR.glob("*/[!s]*.xml")),
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_scene_loads_and_steps_without_warnings(xml):
    m = mujoco.MjModel.from_xml_path(str(xml))
    d = mujoco.MjData(m)
    for i in range(500):
        if m.nu:
            d.ctrl[:] = 100.0 * np.sin(0.01 * i)
        mujoco.mj_step(m, d)
    assert np.all(d.warning.number == 0), d.warning.number
    assert np.all(np.isfinite(d.qpos))


def test_screen_scene_steps_with_the_exciter(paper):
    sm = build(paper, SCENE_XML)
    m, d = sm.model, mujoco.MjData(sm.model)
    w = 100.0
    for _ in range(4000):
        d.ctrl[0] = w * w * np.sin(w * d.time)
        mujoco.mj_step(m, d)
    assert np.all(d.warning.number == 0)
    assert 1e-3 < abs(d.qpos[sm.qpos_x2]) < 0.1


def test_export_loads_in_mujoco(tmp_path, paper):
    params = paper.replace(**{"panels.count": 6, "panels.slack": 0.01})
    path = export_xml(params, tmp_path / "screen.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.ntendon == 6
    assert m.body("floating_frame").mass[0] == pytest.approx(329.5)
    np.testing.assert_allclose(m.tendon_lengthspring[:, 1], 2.7 / 6 + 0.01, rtol=1e-12)


@pytest.mark.parametrize("n", [16, 48, 97])
def test_held_exciter_control_has_the_exact_first_harmonic(n):
    # MuJoCo holds the control constant over each step. The first Fourier coefficients of the
    # held signal, by a midpoint quadrature with 2000 points per step (independent of the
    # closed form used to build it), must be those of w^2 sin(w t): amplitude w^2, no cosine.
    # Quadrature error below 1e-9 of w^2; tolerance 1e-7.
    omega = 100.0
    held = exciter_control(omega, n)
    sub = (np.arange(2000) + 0.5) / 2000
    phase = 2 * np.pi * (np.arange(n)[:, None] + sub[None, :]) / n
    values = np.repeat(held[:, None], sub.size, axis=1)
    a_sin = 2 * np.mean(values * np.sin(phase))
    a_cos = 2 * np.mean(values * np.cos(phase))
    assert a_sin == pytest.approx(omega**2, rel=1e-7)
    assert abs(a_cos) < 1e-7 * omega**2


def test_panel_force_is_eq10():
    # Eq. (10) written out case by case.
    k3, e = 484000.0, 0.006
    for x2, want in ((0.0, 0.0), (e, 0.0), (-e, 0.0), (0.01, k3 * 0.004), (-0.01, -k3 * 0.004), (0.005, 0.0)):
        assert panel_force(x2, k3, e) == pytest.approx(want, abs=1e-9)


@pytest.mark.parametrize("changes", [{}, {"screen.m1": 458.0, "screen.m2": 155.0, "screen.m3": 60.0,
                                          "screen.k1x": 9e4, "screen.c2x": 1800.0, "panels.count": 12,
                                          "panels.stiffness": 9e4, "panels.slack": 0.004}])
def test_the_compiled_mjcf_has_the_matrices_and_panel_law_of_physics(paper, changes):
    # The MJCF keeps its own structure (bodies, joints, tendons); compiled, it must carry the
    # M, C, K and the panel law that every other solver takes from vffs_mj.physics.
    from vffs_mj import physics

    params = paper.replace(**changes)
    eq = physics.equations(params)
    sm = build(params)
    m, d = sm.model, mujoco.MjData(sm.model)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    dofs = [m.jnt_dofadr[m.joint("main").id], m.jnt_dofadr[m.joint("shear").id]]
    np.testing.assert_allclose(M[np.ix_(dofs, dofs)], eq.M, rtol=1e-12)
    np.testing.assert_allclose(np.diag(m.dof_damping[dofs]), eq.C, rtol=1e-12)
    np.testing.assert_allclose(np.diag(m.jnt_stiffness[[m.joint("main").id, m.joint("shear").id]]), eq.K,
                               rtol=1e-12)
    x2 = np.linspace(-0.03, 0.03, 61) + 1e-5 * np.sqrt(2)
    np.testing.assert_allclose(panel_generalized_force(sm, x2), eq.panel_force(x2), rtol=1e-9, atol=1e-9)


def test_build_with_the_scene(paper):
    # A helper's note (issue #24 review): vf.build had no scene option; export_xml had.
    from vffs_mj.errors import ParamError
    from vffs_mj.mj.model import build

    scene, alone = build(paper, scene=True), build(paper)
    assert scene.model.nlight >= 1 and alone.model.nlight == 0
    assert scene.model.nq == alone.model.nq and scene.panels == alone.panels
    with pytest.raises(ParamError, match="give one of them"):
        build(paper, "other.xml", scene=True)
