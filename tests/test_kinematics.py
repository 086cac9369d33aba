"""Relative motion and tension regimes against Section II.B (eq. 5-8) of the paper."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from vffs_mj.panel import kinematics as kin

MM = 1e-3


def test_always_stretched_case():
    # Section II.C.1 (Fig. 4): e = -6 mm, A2 = 6 mm, alpha2 = 0 -> Delta L = 12 mm = 2 A2
    dl = kin.tension_value(6 * MM, 0.0, -6 * MM)
    assert dl == pytest.approx(12 * MM)
    assert kin.regime(np.round(dl, 12), 6 * MM) == kin.ALWAYS_STRETCHED


def test_slack_cases_fig4():
    # Fig. 4: e = -3, 0, 3, 6 mm with A2 = 6 mm give Delta L = 9, 6, 3, 0 mm
    e = np.array([-3, 0, 3, 6]) * MM
    dl = kin.tension_value(6 * MM, 0.0, e)
    np.testing.assert_allclose(dl, np.array([9, 6, 3, 0]) * MM, atol=1e-15)
    reg = kin.regime(np.round(dl, 12), 6 * MM)
    assert list(reg) == [kin.STRETCHED_AND_SLACK] * 3 + [kin.ALWAYS_SLACK]


def test_amplitude_cases_fig5():
    # Fig. 5: A2 = 4, 8, 10, 12 mm with e = 6 mm give Delta L = -2, 2, 4, 6 mm
    a2 = np.array([4, 8, 10, 12]) * MM
    dl = kin.tension_value(a2, 0.0, 6 * MM)
    np.testing.assert_allclose(dl, np.array([-2, 2, 4, 6]) * MM, atol=1e-15)
    assert list(kin.regime(dl, a2)) == [kin.ALWAYS_SLACK] + [kin.STRETCHED_AND_SLACK] * 3


def test_phase_quadrant_uses_atan2():
    # x1 = 0, x3 = 1 mm sin(w t): x2 = -sin(w t) = sin(w t - pi), so alpha2 = pi (eq. 7);
    # a plain arctan of 0 / -1 would give 0
    a2, al2 = kin.relative_motion(0.0, 0.0, 1 * MM, 0.0)
    assert a2 == pytest.approx(1 * MM)
    assert abs(al2) == pytest.approx(np.pi)


@given(st.floats(0, 0.05), st.floats(-np.pi, np.pi), st.floats(0, 0.05), st.floats(-np.pi, np.pi))
def test_relative_motion_reproduces_difference(a1, al1, a3, al3):
    # eq. (5): A1 sin(w t - a1) - A3 sin(w t - a3) == A2 sin(w t - a2) at all times
    a2, al2 = kin.relative_motion(a1, al1, a3, al3)
    wt = np.linspace(0, 2 * np.pi, 17)
    lhs = a1 * np.sin(wt - al1) - a3 * np.sin(wt - al3)
    np.testing.assert_allclose(a2 * np.sin(wt - al2), lhs, atol=1e-12)
    assert a2 <= a1 + a3 + 1e-15


def test_vectorised_shapes():
    a1 = np.full((2, 3), 5 * MM)
    a2, al2 = kin.relative_motion(a1, 0.1, 2 * MM, np.zeros((2, 3)))
    assert a2.shape == al2.shape == (2, 3)
    assert kin.regime(kin.tension_value(a2, al2, 0.0), a2).shape == (2, 3)
