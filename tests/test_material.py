"""Material constants against Table 1 and eq. (1)-(4) of the paper."""

import math

import pytest
from hypothesis import given, strategies as st

from vffs_mj import cli
from vffs_mj.panel import material
from vffs_mj.params import ParamError


def test_table1_shore_89():
    # Table 1: Shore A 89 -> E = 17.22 MPa, C10 = 2.3 MPa, C01 = 0.57 MPa (Section II.A)
    m = material.from_shore(89)
    assert m.youngs_modulus == pytest.approx(17.22e6, rel=5e-4)
    assert m.c10 == pytest.approx(2.30e6, rel=5e-3)
    assert m.c01 == pytest.approx(0.57e6, rel=1e-2)


def test_eq3_in_psi():
    # NOTES.md: eq. (3) at H_A = 89 gives 2497 psi; 1 psi = 6894.757 Pa (definition)
    assert material.youngs_modulus_psi(89) == pytest.approx(2497.4, abs=0.1)
    assert material.PSI == pytest.approx(0.45359237 * 9.80665 / 0.0254**2, rel=1e-6)


@given(st.floats(30, 100))
def test_relations_eq2_eq4(h):
    m = material.from_shore(h)
    assert m.shear_modulus == pytest.approx(m.youngs_modulus / 3)  # eq. (3)
    assert m.c10 + m.c01 == pytest.approx(m.shear_modulus / 2)  # eq. (4)
    assert m.c10 == pytest.approx(4 * m.c01)  # eq. (2)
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
