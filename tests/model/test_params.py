import math

import pytest
from hypothesis import given, strategies as st

from nonprehensile.model import Params


def test_defaults():
    p = Params()
    assert p.m == 0.075 and p.mu == 1.5
    assert math.isclose(p.g, 9.81 * math.sin(math.radians(23)), rel_tol=1e-12)
    assert round(p.g, 3) == 3.833
    assert (p.l_o, p.w_o, p.l_m, p.w_m) == (0.0255, 0.0225, 0.10, 0.01)
    assert math.isclose(p.I_o, 0.075 * (0.051 ** 2 + 0.045 ** 2) / 12)
    assert p.packed == (p.m, p.mu, p.g, p.l_m, p.w_m, p.I_o) + tuple(p.shape.packed())
    assert p.shape.vertices.tolist() == [[-p.l_o, -p.w_o], [p.l_o, -p.w_o], [p.l_o, p.w_o], [-p.l_o, p.w_o]]


def test_overrides_and_derived_inertia():
    p = Params(mu=0.5, m=0.15)
    assert p.mu == 0.5
    assert math.isclose(p.I_o, 0.15 * (0.051 ** 2 + 0.045 ** 2) / 12)
    assert Params(I_o=5e-5).I_o == 5e-5  # below m (l_o^2 + w_o^2) = 8.7e-5
    assert math.isclose(Params(incline_deg=90).g, 9.81)
    assert math.isclose(Params(g=9.81 * 0.5).incline_deg, 30.0)


def test_frozen():
    with pytest.raises(Exception):
        Params().m = 1.0


def test_roundtrip(tmp_path):
    p = Params(mu=0.7, l_m=0.2)
    assert Params.from_mapping(p.to_dict()) == p
    f = tmp_path / "p.yaml"
    f.write_text("mu: 0.7\nl_m: 0.2\n")
    assert Params.from_yaml(f) == p
    f.write_text("")
    assert Params.from_yaml(f) == Params()


@pytest.mark.parametrize("kwargs, field", [
    (dict(m=-1.0), "m"), (dict(m=0.0), "m"), (dict(mu=-0.1), "mu"),
    (dict(l_o=0.0), "l_o"), (dict(w_o=-1), "w_o"), (dict(l_m=0), "l_m"), (dict(w_m=-2), "w_m"),
    (dict(I_o=0), "I_o"), (dict(mu=float("nan")), "mu"), (dict(m=float("inf")), "m"),
    (dict(l_o="big"), "l_o"), (dict(mu=True), "mu"), (dict(colour=1), "colour"),
    (dict(incline_deg=120), "incline_deg"), (dict(g=-1), "g"),
])
def test_invalid_values_name_the_field(kwargs, field):
    with pytest.raises(ValueError) as e:
        Params(**kwargs)
    msg = str(e.value)
    assert msg.startswith(field + ":")
    assert "\n" not in msg


def test_message_format():
    with pytest.raises(ValueError, match=r"^m: must be > 0 \(got -1.0\)$"):
        Params(m=-1)


def test_yaml_errors(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("m: -3\n")
    with pytest.raises(ValueError, match="^m:"):
        Params.from_yaml(f)


_fields = st.sampled_from(["m", "mu", "l_o", "w_o", "l_m", "w_m", "I_o"])


@given(_fields, st.one_of(st.floats(max_value=-1e-12), st.just(float("nan")), st.just(-float("inf"))))
def test_property_invalid_named(field, value):
    with pytest.raises(ValueError) as e:
        Params(**{field: value})
    assert str(e.value).split(":")[0] == field


# ---------------------------------------------------------------- caps and consistency
@pytest.mark.parametrize("kwargs, message", [
    (dict(l_o=5), "l_o: the block (2 l_o = 10 m) must be shorter than the palm (2 l_m = 0.2 m)"),
    (dict(l_m=0.02), "l_m: the block (2 l_o = 0.051 m) must be shorter than the palm (2 l_m = 0.04 m)"),
    (dict(l_o=0.1), "l_o: the block (2 l_o = 0.2 m) must be shorter than the palm (2 l_m = 0.2 m)"),
    (dict(I_o=1e-4), "I_o: larger than any block of this mass and size can have"),
    (dict(m=1e-9), "m: must be >= 1e-06 (got 1e-09)"),
    (dict(m=1e9), "m: must be <= 10000 (got 1000000000.0)"),
    (dict(mu=1e300), "mu: must be <= 100 (got 1e+300)"),
    (dict(w_m=1e-300), "w_m: must be >= 1e-05 (got 1e-300)"),
    (dict(l_m=1e308), "l_m: must be <= 100 (got 1e+308)"),
    (dict(g_earth=0), "g_earth: must be > 0 (got 0.0)"),
    (dict(g=20.0), "g: must be <= g_earth = 9.81 (got 20.0)"),
    (dict(mu=None), "mu: must be a number (got None)"),
    (dict(mu="slippery"), "mu: must be a number (got 'slippery')"),
    (dict(m=10**400), "m: must be finite"),
])
def test_caps_and_consistency(kwargs, message):
    with pytest.raises(ValueError) as e:
        Params(**kwargs)
    assert str(e.value).startswith(message) and "\n" not in str(e.value)


def test_inertia_bound_is_the_corner_masses():
    # All the mass in the four corners: I = m (l_o^2 + w_o^2) exactly; that is allowed, more is not.
    p = Params()
    i_max = p.m * (p.l_o ** 2 + p.w_o ** 2)
    assert Params(I_o=i_max).I_o == i_max
    with pytest.raises(ValueError, match="^I_o:"):
        Params(I_o=i_max * (1 + 1e-9))
    assert p.I_o < i_max  # the uniform block is well inside


def test_block_just_shorter_than_the_palm():
    assert Params(l_o=0.0999).l_o == 0.0999


def test_decimal_strings_and_numpy_scalars():
    import numpy as np

    assert Params(mu="1e-1").mu == 0.1  # YAML 1.1 reads 1e-1 as text
    assert Params(m=np.float32(0.5)).m == 0.5


def test_model_validate_runs_the_same_checks():
    with pytest.raises(Exception, match="m: must be > 0"):
        Params.model_validate({"m": -1})
    assert Params.model_validate(Params().to_dict()) == Params()


def test_from_mapping_and_yaml_refuse_bad_shapes(tmp_path):
    with pytest.raises(ValueError, match=r"^params: parameter names must be strings \(got 1\)$"):
        Params.from_mapping({1: 2})
    with pytest.raises(ValueError, match=r"^params: expected a mapping \(got list\)$"):
        Params.from_mapping([1, 2])
    f = tmp_path / "p.yaml"
    f.write_text("params:\n")  # cut off after the key: not the defaults
    with pytest.raises(ValueError, match=r"^params: empty \(null\)"):
        Params.from_yaml(f)
    f.write_text("mu:\n")
    with pytest.raises(ValueError, match=r"^mu: must be a number \(got None\)$"):
        Params.from_yaml(f)
    with pytest.raises(ValueError, match=r"^params: .*no such file$"):
        Params.from_yaml(tmp_path / "missing.yaml")


@pytest.mark.parametrize("kwargs, message", [
    (dict(g=0.0), "g: must be > 0 (got 0.0)"),
    (dict(incline_deg=0), "incline_deg: must be > 0 (got 0.0)"),
    (dict(incline_deg=1e-9), "incline_deg: too small (in-plane gravity"),
])
def test_level_table_is_refused(kwargs, message):
    # with no in-plane gravity nothing presses the block on a resting palm
    with pytest.raises(ValueError) as e:
        Params(**kwargs)
    assert str(e.value).startswith(message)
    assert Params(g=1e-3).g == 1e-3
