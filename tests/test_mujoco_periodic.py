"""The MuJoCo model's period map: its orbits against eq. (13), its multipliers against the exact
monodromy, its folds against the stepped sweeps' jumps, and shooting sweeps against transients."""

import csv
import subprocess
import sys

import numpy as np
import pytest

from vffs_mj.analytic import linear_response
from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.errors import ParamError
from vffs_mj.sweeps import METHODS, sweep
from vffs_mj.mj.model import build
from vffs_mj.mj.engine import MujocoPeriodMap, MujocoSettings, Stepper, mujoco_sweep
from vffs_mj.params import PRESETS
from vffs_mj.mj.periodic import mujoco_continuation
from vffs_mj.exact.periodic import newton, periodic_orbit

from data.paper import FIG9_K3_STRONG, FIG9_SLACK_M

# Folds of the exact periodic orbits of the strong case (vffs_mj.exact.periodic, an independent closed form)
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
    # the exact map, at an orbit with panel contact in the middle of the stable branch above
    # the lower fold (115.9 rad/s) and of the unstable branch (116.2 rad/s).
    # Measured (analysis/mujoco_periodic.py, /README): the error is flat in eps from 1e-3 to
    # 1e-8, i.e. it is not the perturbation's. Stable: 7.8e-6 relative (|mu| <= 0.81), tolerance
    # 5e-5, a margin of 6. Unstable (|mu| = 1.32): 1.6e-2 relative, flat in the steps a period
    # too (48: 1.57e-2, 192: 1.74e-2): the MuJoCo panels' own difference from eq. (10),
    # amplified on the unstable branch; tolerance 5e-2, a margin of 3, which still tells the
    # unstable multiplier (> 1.25) from the stable side. A dropped perturbation column or a
    # transposed difference quotient changes them by O(1).
    c, i_s, i_u = _exact_points(strong)
    for i, stable, rtol in ((i_s, True, 5e-5), (i_u, False, 5e-2)):
        w = float(c.omega[i])
        ex = periodic_orbit(strong, w, state0=c.state0[i])
        assert ex.stable is stable
        pm = MujocoPeriodMap(stepper, w)
        y, _, _, ok, _ = newton(pm, ex.state0, tol=1e-11)
        assert ok
        o = pm.orbit(y)
        assert o.stable is stable
        want = np.sort(np.abs(ex.multipliers))
        np.testing.assert_allclose(np.sort(np.abs(o.multipliers)), want, atol=rtol * want.max())
        # the orbit itself: the integrator's error at contact (48 steps: 1.7e-4 / 4e-4), margin 3
        assert o.B2 == pytest.approx(ex.B2, rel=1.5e-3)


@pytest.fixture(scope="module")
def strong_curve(strong):
    return mujoco_continuation(strong, 100.0, 130.0)  # over 100-130 the curve has both of the step's pairs


def test_mujoco_folds_inside_the_jump_brackets(strong, strong_curve):
    # The MuJoCo model's continued curve has its outermost folds within 0.05 rad/s of the exact
    # ones (measured: +0.015 and +0.000 rad/s), and each lies between the two points around the
    # jump of the MuJoCo stepped sweep (0.25 rad/s grid) that leaves its branch there.
    c = strong_curve
    assert c.complete, c.message
    folds = sorted(b.omega for b in c.events("fold"))
    low, high = folds[0], folds[-1]
    assert abs(low - EXACT_FOLDS[0]) < 0.05 and abs(high - EXACT_FOLDS[1]) < 0.05, folds
    up, down = mujoco_sweep(strong, np.arange(110.0, 123.01, 0.25))
    for curve, fold in ((up, high), (down, low)):
        j = int(np.argmax(np.abs(np.diff(curve.B2))))
        lo, hi = sorted((curve.omega[j], curve.omega[j + 1]))
        assert lo <= fold <= hi, (curve.direction, lo, hi, fold)
    # stability along the curve: stable below the lower and above the upper fold
    assert c.stable[c.omega < 110].all() and c.stable[c.omega > 122].all()
    assert not c.stable.all()


def test_the_steps_own_fold_pairs_are_flagged_and_the_stability_is_the_exact_orbits(strong, strong_curve):
    # Issue #33 item 4: RK4 at 48 steps a period makes small Z-shaped fold pairs below the upper
    # fold (121.234/121.245 and 120.522/120.595 rad/s), which shrink onto it at 96 and 192 steps
    # (docs/guide/mujoco-periodic.md). Unrefined, the curve has six folds and 30 orbits away from
    # the exact folds with the wrong stability. Refined (the default), it has the exact curve's
    # two folds (within 0.05 rad/s, as above), the pairs flagged fold_unresolved, and at every orbit
    # 0.05 rad/s or more from the exact folds the stability of the exact orbit on its branch (the
    # nearest in B2 at its frequency; exact: vffs_mj.exact, an independent closed form).
    from vffs_mj.exact.continuation import solutions_at

    c = strong_curve
    folds = sorted(b.omega for b in c.events("fold"))
    assert len(folds) == 2, folds
    assert abs(folds[0] - EXACT_FOLDS[0]) < 0.05 and abs(folds[1] - EXACT_FOLDS[1]) < 0.05, folds
    artefacts = [b.omega for b in c.events("fold_unresolved")]
    assert len(artefacts) >= 2 and len(artefacts) % 2 == 0, artefacts
    assert all(EXACT_FOLDS[1] - 1.0 < w < EXACT_FOLDS[1] for w in artefacts), artefacts
    exact_folds = [b.omega for b in continue_frequency(strong, 100.0, 130.0).events("fold")]
    sol = solutions_at(strong, c.omega)
    wrong = []
    for k, w in enumerate(c.omega):
        if min(abs(w - f) for f in exact_folds) < 0.05:
            continue
        o = min(sol.orbits[k], key=lambda o: abs(o.B2 - c.B2[k]))
        if bool(o.stable) != bool(c.stable[k]):
            wrong.append(round(float(w), 4))
    assert not wrong, wrong


def test_shooting_and_transient_sweeps_agree(strong):
    # Same branch and the same jumps (0.5 rad/s grid across both folds), and the same amplitudes
    # to the transient's own error: its stop test (1e-4 change per period) leaves up to 1.9e-3
    # at 119.5 rad/s, where the slowest multiplier is 0.95 (marched 100 periods further, the
    # transient reaches the shooting orbit to 1e-14); tolerance 5e-3, a margin of 2.6.
    grid = np.arange(105.0, 128.01, 0.5)
    tr = mujoco_sweep(strong, grid, steady="transient")
    sh = mujoco_sweep(strong, grid, steady="shooting")
    for a, b in zip(tr, sh):
        assert a.direction == b.direction
        ja, jb = int(np.argmax(np.abs(np.diff(a.B2)))), int(np.argmax(np.abs(np.diff(b.B2))))
        assert a.omega[ja] == b.omega[jb] and a.omega[ja + 1] == b.omega[jb + 1]
        fold = EXACT_FOLDS[1] if a.direction == "up" else EXACT_FOLDS[0]
        assert min(a.omega[ja], a.omega[ja + 1]) <= fold <= max(a.omega[ja], a.omega[ja + 1])
        np.testing.assert_allclose(b.B2, a.B2, rtol=5e-3)
        np.testing.assert_allclose(b.B2_h1, a.B2_h1, rtol=5e-3)
        assert np.all(b.converged)
        assert np.sum(b.periods) < np.sum(a.periods)


def test_mujoco_periodic_method_not_in_all():
    assert "mujoco-periodic" not in METHODS
    with pytest.raises(ParamError):
        sweep(PRESETS["paper"], [10.0, 20.0], method="mujoco", steady="bogus")


def test_cli_mujoco_periodic_files(tmp_path):
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "sweep", "--method", "mujoco-periodic", "--set",
                        "panels.slack=0.03", "--set", "panels.k3=5e6", "--omega", "60:80:3", "--out", str(out),
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert rows and {x["method"] for x in rows} == {"mujoco-periodic"}
    assert {x["stable"] for x in rows} == {"true"}
    assert all(0 < float(x["max_multiplier"]) < 1 for x in rows)
    assert (out / "bifurcations.csv").read_text().startswith("type,omega_rad_s,B1_mm,B2_mm,method")
