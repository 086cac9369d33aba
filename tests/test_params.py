"""Parameters: TOML layout, overrides, validation (property-based)."""

import math
import subprocess
import sys

import pytest
from hypothesis import given, settings, strategies as st

from vffs_mj.params import PRESETS, ParamError, Params, PanelParams, ScreenParams, from_mapping, load, to_toml

SCREEN_KEYS = ["m1", "m2", "m3", "m0", "r", "k1x", "c1x", "k2x", "c2x"]
POSITIVE = {"m1", "m2", "m3", "m0", "r"}


def test_paper_preset_is_table_2():
    # Table 2 of the paper; k3 = 4 x 121,000 = 484,000 N/m (Section IV.A.3).
    s, p = PRESETS["paper"].screen, PRESETS["paper"].panels
    assert (s.m1, s.m2, s.m3, s.m0, s.r) == (916.0, 310.0, 39.0, 48.78, 0.08545)
    assert (s.k1x, s.c1x, s.k2x, s.c2x) == (630000.0, 9866.0, 2.7e6, 2605.0)
    assert p.count == 8 and p.stiffness == 121000.0 and p.slack == 0.006
    assert p.k3 == 484000.0


def test_issue_layout_loads(tmp_path):
    f = tmp_path / "screen.toml"
    f.write_text(
        "[screen]\nm1 = 916.0\nm2 = 310.0\nm3 = 39.0\nm0 = 48.78\nr = 0.08545\nk1x = 630000.0\n"
        "c1x = 9866.0\nk2x = 2.7e6\nc2x = 2605.0\n[panels]\ncount = 8\nstiffness = 121000.0\nslack = 0.006\n"
    )
    assert load(f) == PRESETS["paper"]


def test_k3_sets_the_per_panel_stiffness():
    p = from_mapping({"panels": {"k3": 5e6}})
    assert p.panels.stiffness == pytest.approx(5e6 / 4) and p.panels.k3 == pytest.approx(5e6)


finite = st.floats(min_value=1e-3, max_value=1e7, allow_nan=False)


@st.composite
def params_strategy(draw):
    screen = ScreenParams(**{k: draw(finite) for k in SCREEN_KEYS})
    panels = PanelParams(count=2 * draw(st.integers(0, 20)), stiffness=draw(finite),
                         slack=draw(st.floats(0, 0.1)))
    return Params(screen=screen, panels=panels)


@settings(max_examples=60, deadline=None)
@given(params_strategy())
def test_toml_round_trip(tmp_path_factory, params):
    f = tmp_path_factory.mktemp("cfg") / "p.toml"
    f.write_text(to_toml(params))
    assert load(f) == params


bad_numbers = st.one_of(
    st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.floats(max_value=-1e-9, min_value=-1e9),
    st.text(max_size=5), st.booleans(),
)


@settings(max_examples=80, deadline=None)
@given(key=st.sampled_from(SCREEN_KEYS), value=bad_numbers)
def test_bad_screen_values_are_rejected_by_name(key, value):
    with pytest.raises(ParamError) as err:
        from_mapping({"screen": {key: value}})
    msg = str(err.value)
    assert f"screen.{key}" in msg and "\n" not in msg


@settings(max_examples=30, deadline=None)
@given(key=st.sampled_from(sorted(POSITIVE)))
def test_zero_mass_is_rejected(key):
    with pytest.raises(ParamError, match=f"screen.{key}"):
        from_mapping({"screen": {key: 0.0}})


@settings(max_examples=40, deadline=None)
@given(count=st.integers(min_value=0, max_value=1000).filter(lambda n: n % 2 == 1))
def test_odd_panel_count_is_rejected(count):
    with pytest.raises(ParamError, match="even"):
        from_mapping({"panels": {"count": count}})


@settings(max_examples=40, deadline=None)
@given(name=st.text(alphabet="abcdefghijklmnopqrstuvwxyz_0123456789", min_size=1, max_size=8).filter(
    lambda s: s not in SCREEN_KEYS))
def test_unknown_keys_are_rejected(name):
    with pytest.raises(ParamError, match="unknown key"):
        from_mapping({"screen": {name: 1.0}})


def test_did_you_mean():
    with pytest.raises(ParamError, match="did you mean 'k1x'"):
        from_mapping({"screen": {"k1": 1.0}})
    with pytest.raises(ParamError, match="did you mean 'slack'"):
        from_mapping({"panels": {"slak": 0.01}})
    with pytest.raises(ParamError, match=r"unknown table \[panel\].*did you mean 'panels'"):
        from_mapping({"panel": {"slack": 0.01}})


def test_stiffness_and_k3_together_rejected():
    with pytest.raises(ParamError, match="both"):
        from_mapping({"panels": {"stiffness": 1.0, "k3": 4.0}})


def test_count_must_be_integer():
    with pytest.raises(ParamError, match="panels.count"):
        from_mapping({"panels": {"count": 8.0}})


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[screen\nm1 = 1", "not valid TOML"),
        ("[screen]\nm1 = 'heavy'\n", "screen.m1"),
        ("screen = 3\n", "must be a table"),
    ],
)
def test_bad_files(tmp_path, text, needle):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ParamError, match=needle):
        load(f)


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(ParamError, match="does not exist"):
        load(tmp_path / "nope.toml")
    with pytest.raises(ParamError, match="cannot be read"):
        load(tmp_path)  # a folder
    f = tmp_path / "bin.toml"
    f.write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(ParamError, match="cannot be read"):
        load(f)


def test_overrides():
    p = load(overrides=["panels.slack=0.012", "screen.m1=1000"])
    assert p.panels.slack == 0.012 and p.screen.m1 == 1000.0
    p = load(overrides=["panels.k3=5e6"])
    assert p.panels.k3 == pytest.approx(5e6)
    for bad in ["panels.slack", "slack=1", "panels.slack=abc", "panels.slack=-1", "=3"]:
        with pytest.raises(ParamError):
            load(overrides=[bad])


@pytest.mark.parametrize("override", [["screen.c1x=0", "screen.c2x=0"], ["screen.c2x=0", "screen.c1x=0.0"]])
def test_an_undamped_screen_is_rejected_in_one_line(override, capsys):
    # With c1x = c2x = 0 eq. (13) is unbounded at both resonances: the analytic curve has no
    # largest amplitude and no time marching converges there (it was a ValueError traceback).
    from vffs_mj.cli import main

    argv = ["sweep", "--method", "analytic", "--omega", "60:120:4", "--quiet"]
    for o in override:
        argv += ["--set", o]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "screen.c1x = 0 and screen.c2x = 0" in err, err
    # One damper alone is allowed.
    assert from_mapping({"screen": {"c1x": 0.0}}).screen.c1x == 0.0


@pytest.mark.parametrize("override, key, hint", [
    ("panels.slack=10", "panels.slack = 10 m", "did you mean 0.01"),
    ("panels.stiffness=90", "panels.stiffness = 90 N/m", "did you mean 90000"),
    ("screen.k2x=2700", None, None),  # 2.7 kN/m: soft, but not a slip of a factor 1000
])
def test_every_command_questions_a_likely_unit_slip(override, key, hint, tmp_path):
    # Issue #20 item 9: vffs design and vffs map with slack = 10 (metres) or a panel stiffness of
    # 90 (N/mm typed as N/m) ran without a word; only the sweep checked the slack, on its grid.
    import warnings

    from vffs_mj.errors import VffsWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load(None, [override])
    lines = [str(w.message) for w in caught if issubclass(w.category, VffsWarning)]
    if key is None:
        assert lines == []
        return
    assert len(lines) == 1 and lines[0].startswith(key) and hint in lines[0], lines
    # the command line says it too, for a command that never sweeps (config stands for all: every
    # command reads its parameters through load)
    proc = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "config", "--set", override],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0 and f"vffs: warning: {key}" in proc.stderr, proc.stderr


def test_set_takes_a_bare_word_as_a_string():
    # Issue #20 item 14: --set exciter.motor=dcmotor needed TOML quotes ('"dcmotor"').
    from vffs_mj.params import parse_override

    assert parse_override("exciter.motor=dcmotor") == ("exciter.motor", "dcmotor")
    assert parse_override('exciter.motor="dcmotor"') == ("exciter.motor", "dcmotor")
    assert load(None, ["exciter.motor=dcmotor"]).exciter.motor == "dcmotor"
    assert parse_override("panels.slack=inf")[1] == math.inf  # TOML words stay TOML
    with pytest.raises(ParamError, match="is not a TOML value"):
        parse_override("panels.slack=1 2")
    with pytest.raises(ParamError, match="must be a number"):
        load(None, ["panels.slack=abc"])
