"""Material constants against Table 1 and eq. (1)-(4) of the paper."""

import math

import pytest
from hypothesis import given, strategies as st

from vffs_mj import cli
from vffs_mj.panel import material
from vffs_mj.params import ParamError

from data.paper import TABLE_1


def test_table1_shore_89():
    # Table 1: Shore A 89 -> E = 17.22 MPa, C10 = 2.3 MPa, C01 = 0.57 MPa (Section II.A), each
    # to half a unit of its last printed digit.
    m = material.from_shore(TABLE_1["shore_a"])
    assert abs(m.youngs_modulus / 1e6 - TABLE_1["youngs_modulus_mpa"]) <= 0.005
    assert abs(m.c10 / 1e6 - TABLE_1["c10_mpa"]) <= 0.05
    assert abs(m.c01 / 1e6 - TABLE_1["c01_mpa"]) <= 0.005


def test_eq3_in_psi():
    # docs/equations.md: eq. (3) at H_A = 89 gives 2497 psi; 1 psi = 6894.757 Pa (definition)
    assert material.youngs_modulus_psi(89) == pytest.approx(2497.4, abs=0.1)
    assert material.PSI == pytest.approx(0.45359237 * 9.80665 / 0.0254**2, rel=1e-6)


def _mooney_rivlin_uniaxial_stress(c10, c01, stretch):
    """Nominal stress of an incompressible Mooney-Rivlin bar in uniaxial tension, from eq. (1).

    With stretches (l, l^-1/2, l^-1/2): I1 = l^2 + 2/l, I2 = 2 l + 1/l^2, and the nominal stress
    is dW/dl = C10 dI1/dl + C01 dI2/dl, differentiated here numerically from W itself.
    """
    def W(l):
        return c10 * (l**2 + 2 / l - 3) + c01 * (2 * l + 1 / l**2 - 3)

    h = 1e-6
    return (W(stretch + h) - W(stretch - h)) / (2 * h)


@given(st.floats(30, 100))
def test_constants_describe_the_same_solid(h):
    # The Mooney-Rivlin constants (eq. 1, 2, 4) and Young's modulus (eq. 3) must describe one
    # material: the small-strain slope of the uniaxial stress-stretch curve of the strain energy
    # eq. (1) is Young's modulus. Central differences of W at 1 +- 1e-6 and 1 +- 1e-4: error
    # below 1e-6 relative; tolerance 1e-4.
    m = material.from_shore(h)
    d = 1e-4
    slope = (_mooney_rivlin_uniaxial_stress(m.c10, m.c01, 1 + d) -
             _mooney_rivlin_uniaxial_stress(m.c10, m.c01, 1 - d)) / (2 * d)
    assert slope == pytest.approx(m.youngs_modulus, rel=1e-4)
    assert m.c10 == pytest.approx(4 * m.c01)  # eq. (2) as the paper states it
    assert m.youngs_modulus > 0


@given(st.floats(30, 99.9), st.floats(0.01, 10))
def test_modulus_increases_with_hardness(h, dh):
    hi = min(h + dh, 100.0)
    assert material.from_shore(hi).youngs_modulus >= material.from_shore(h).youngs_modulus


@pytest.mark.parametrize("bad", [150, 101, 29.9, -5, math.nan, math.inf, "abc"])
def test_rejects_out_of_range(bad):
    with pytest.raises(ParamError) as exc:
        material.from_shore(bad)
    assert "\n" not in str(exc.value)


def test_cli_material(capsys):
    assert cli.main(["material", "--shore", "89"]) == 0
    out = capsys.readouterr().out
    assert "youngs_modulus_mpa: 17.22" in out and "c10_mpa: 2.296" in out


def test_cli_material_bad_hardness(capsys):
    assert cli.main(["material", "--shore", "150"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("vffs: error:") and "150" in err and len(err.splitlines()) == 1
