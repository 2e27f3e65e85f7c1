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
    assert p.packed == (p.m, p.mu, p.g, p.l_o, p.w_o, p.l_m, p.w_m, p.I_o)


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
