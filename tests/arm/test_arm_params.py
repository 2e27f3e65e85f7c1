"""The arm's parameter file: the package default, validation, one-line errors naming the field."""

from __future__ import annotations

import math

import pytest

from nonprehensile.arm import ArmParams, default_arm_file, load_arm


def test_default_file_is_the_class_defaults():
    assert default_arm_file().is_file()
    arm = load_arm()
    assert arm == ArmParams()
    assert (arm.l1, arm.l2) == (0.20, 0.20)        # the thesis's two 20 cm links
    assert arm.reach == (0.0, 0.4)
    assert arm.q_max[0] == pytest.approx(math.radians(170))


def test_round_trip_and_frozen(tmp_path):
    arm = ArmParams(l1=0.3, elbow=1, base_xy=(0.0, -0.2))
    assert ArmParams(**arm.to_dict()) == arm
    with pytest.raises(Exception):
        arm.l1 = 0.1
    f = tmp_path / "arm.yaml"
    f.write_text("arm:\n  l1: 0.3\n  elbow: 1\n  base_xy: [0.0, -0.2]\n")
    assert load_arm(f) == arm
    f.write_text("")
    assert load_arm(f) == ArmParams()


@pytest.mark.parametrize("text, message", [
    ("l1: -0.2\n", "l1: must be > 0 (got -0.2)"),
    ("l2: .inf\n", "l2: must be finite"),
    ("l2: yes\n", "l2: must be a number"),
    ("elbow: 0\n", "elbow: Input should be 1 or -1"),
    ("qd_max: [1, 2]\n", "qd_max.2: Field required"),
    ("qdd_max: [1, 2, 0]\n", "qdd_max.2: must be > 0"),
    ("q_min: [0, 0, 3]\nq_max: [1, 1, 2]\n", "q_min.2: must be below q_max.2"),
    ("q_max: [7, 1, 1]\n", "q_max.0: must be <= 6.28319"),
    ("min_abs_det: 0.05\n", "min_abs_det: must be below l1 l2"),
    ("wrist_in_palm:\n", "wrist_in_palm: empty value (null)"),
    ("reach: 1\n", "reach: Extra inputs are not permitted"),
    ("- 1\n", "expected a mapping of arm parameters"),
    ("l1: [unclosed\n", "malformed YAML"),
])
def test_bad_file_is_one_line_with_path_and_field(tmp_path, text, message):
    f = tmp_path / "arm.yaml"
    f.write_text(text)
    with pytest.raises(ValueError) as exc:
        load_arm(f)
    line = str(exc.value)
    assert line.startswith(str(f)) and "\n" not in line
    assert message in line


def test_missing_file():
    with pytest.raises(ValueError, match="no-such-arm.yaml"):
        load_arm("no-such-arm.yaml")
