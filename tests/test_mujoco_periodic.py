"""The MuJoCo model's period map: its orbits against eq. (13), its multipliers against the exact
monodromy, its folds against the stepped sweeps' jumps, and shooting sweeps against transients."""

import csv
import subprocess
import sys

import numpy as np
import pytest

from vffs_mj.analytic import linear_response
from vffs_mj.continuation import continue_frequency
from vffs_mj.errors import ParamError
from vffs_mj.frequency_sweep import METHODS, sweep
from vffs_mj.model import build
from vffs_mj.mujoco_engine import MujocoPeriodMap, MujocoSettings, Stepper, mujoco_sweep
from vffs_mj.params import PRESETS
from vffs_mj.periodic import newton, periodic_orbit

from data.paper import FIG9_K3_STRONG, FIG9_SLACK_M

# Folds of the exact periodic orbits of the strong case (vffs_mj.periodic, an independent closed form)
EXACT_FOLDS = (111.32, 121.25)


@pytest.fixture(scope="module")
def strong():
    return PRESETS["paper"].replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})


@pytest.fixture(scope="module")
def stepper(strong):
    return Stepper(build(strong), MujocoSettings())


@pytest.mark.parametrize("omega", [20.0, 60.0, 130.0])
def test_linear_orbit_equals_eq13(omega):
    # No panels: the screen is linear and its periodic orbit is eq. (13). RK4 at 48 steps a
    # period is within ~3e-5 of it (README convergence table); tolerance 1e-4, a margin of 3.
    # The MuJoCo orbit is found by Newton shooting from rest (not from eq. 13).
    p = PRESETS["paper"].replace(**{"panels.count": 0})
    pm = MujocoPeriodMap(Stepper(build(p), MujocoSettings()), omega)
    y, _, _, ok, _ = newton(pm, np.zeros(4), tol=1e-11)
    assert ok
    o = pm.orbit(y)
    ref = linear_response(omega, p)
    for got, want in ((o.B1, ref.B1), (o.B2, ref.B2), (o.B1_h1, ref.B1), (o.B2_h1, ref.B2)):
        assert got == pytest.approx(float(want), rel=1e-4)
    assert o.beta1 == pytest.approx(float(ref.beta1), abs=1e-4)
    assert o.beta2 == pytest.approx(float(ref.beta2), abs=1e-4)
    # a linear damped system: one orbit, stable
    assert o.stable and o.max_multiplier < 1


def _exact_points(strong):
    c = continue_frequency(strong, 100.0, 130.0)
    stable = [i for i in range(len(c.omega)) if c.stable[i] and c.n_switches[i] > 0]
    unstable = [i for i in range(len(c.omega)) if not c.stable[i] and c.n_switches[i] > 0]
    return c, stable[len(stable) // 2], unstable[len(unstable) // 2]


def test_multipliers_equal_the_exact_ones(strong, stepper):
    # The difference-quotient monodromy of the MuJoCo map against the closed-form monodromy of
    # the exact map, at an orbit with panel contact on a stable and on the unstable branch.
    # Measured (analysis/mujoco_periodic.py): the error of |mu| is flat in eps (1e-3 .. 1e-8)
    # at the integrator's error, <= 2e-5 here; tolerance 1e-4, a margin of 5. A dropped
    # perturbation column or a half-step shift of the control moves them by > 1e-3.
    c, i_s, i_u = _exact_points(strong)
    for i, stable in ((i_s, True), (i_u, False)):
        w = float(c.omega[i])
        ex = periodic_orbit(strong, w, state0=c.state0[i])
        assert ex.stable is stable
        pm = MujocoPeriodMap(stepper, w)
        y, _, _, ok, _ = newton(pm, ex.state0, tol=1e-11)
        assert ok
        o = pm.orbit(y)
        assert o.stable is stable
        np.testing.assert_allclose(np.sort(np.abs(o.multipliers)), np.sort(np.abs(ex.multipliers)), atol=1e-4)
        np.testing.assert_allclose(o.monodromy, ex.monodromy, atol=1e-3 * np.abs(ex.monodromy).max())


def test_mujoco_fold_inside_the_jump_bracket(strong):
    # The MuJoCo curve from the upper branch at 118 rad/s turns at the upper fold and comes back
    # on the unstable branch; the fold must lie between the two up-sweep points around the jump
    # (0.25 rad/s grid), and within 0.05 rad/s of the exact fold (measured: 0.015 rad/s).
    ex = continue_frequency(strong, 100.0, 130.0)
    k = int(np.argmin(np.abs(ex.omega - 118.0) + 1e3 * (ex.B2 < 0.035)))
    c = _mj_curve(strong, ex.state0[k])
    folds = [b.omega for b in c.events("fold")]
    assert folds
    top = max(folds)
    assert abs(top - EXACT_FOLDS[1]) < 0.05, folds
    up = mujoco_sweep(strong, np.arange(118.0, 123.01, 0.25), directions=("up",))[0]
    j = int(np.argmax(np.abs(np.diff(up.B2))))
    assert up.omega[j] <= top <= up.omega[j + 1], (top, up.omega[j], up.omega[j + 1])


def _mj_settings():
    from vffs_mj.continuation import ContinuationSettings

    return ContinuationSettings(ds_min=1e-5, max_angle=0.5, tol=1e-7, rel_residual=1e-9, corner_steps=True,
                                max_points=300)


def _mj_curve(strong, state0):
    from vffs_mj.errors import SimulationError
    from vffs_mj.mujoco_periodic import mujoco_map_family

    try:
        return continue_frequency(strong, 118.0, 123.0, state0=state0, settings=_mj_settings(),
                                  period_map=mujoco_map_family(strong))
    except SimulationError as exc:  # it turns back and leaves through its start: that is expected
        return exc.partial


def test_shooting_and_transient_sweeps_agree(strong):
    # Same branch and the same jumps (0.5 rad/s grid across both folds), and the amplitudes
    # equal to the transient's steady-state tolerance: 1e-4 per period over 3 periods; measured
    # largest difference 1.9e-3 just below the upper fold, where the transient converges
    # slowest; tolerance 5e-3 near the folds, 5e-4 elsewhere.
    grid = np.arange(105.0, 128.01, 0.5)
    tr = mujoco_sweep(strong, grid, steady="transient")
    sh = mujoco_sweep(strong, grid, steady="shooting")
    for a, b in zip(tr, sh):
        assert a.direction == b.direction
        ja, jb = int(np.argmax(np.abs(np.diff(a.B2)))), int(np.argmax(np.abs(np.diff(b.B2))))
        assert a.omega[ja] == b.omega[jb] and a.omega[ja + 1] == b.omega[jb + 1]
        rel = np.abs(a.B2 - b.B2) / b.B2
        near = (np.abs(a.omega - EXACT_FOLDS[0]) < 1.5) | (np.abs(a.omega - EXACT_FOLDS[1]) < 1.5)
        assert rel[near].max() < 5e-3 and rel[~near].max() < 5e-4, rel.max()
        assert np.all(b.converged)
        assert np.sum(b.periods) < np.sum(a.periods)


def test_mujoco_periodic_method_not_in_all():
    assert "mujoco-periodic" not in METHODS
    with pytest.raises(ParamError):
        sweep(PRESETS["paper"], [10.0, 20.0], method="mujoco", steady="bogus")


def test_cli_mujoco_periodic_files(tmp_path):
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "sweep", "--method", "mujoco-periodic", "--set",
                        "panels.slack=0.03", "--set", "panels.k3=5e6", "--omega", "100:125:6", "--out", str(out),
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert {x["method"] for x in rows} == {"mujoco-periodic"}
    assert {x["stable"] for x in rows} == {"true", "false"}
    bif = list(csv.DictReader(open(out / "bifurcations.csv")))
    assert all(x["method"] == "mujoco-periodic" for x in bif)
    folds = sorted(float(x["omega_rad_s"]) for x in bif if x["type"] == "fold")
    assert folds and min(abs(f - EXACT_FOLDS[0]) for f in folds) < 0.05
    assert min(abs(f - EXACT_FOLDS[1]) for f in folds) < 0.05
