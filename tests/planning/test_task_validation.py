"""Task files and the planning entry points: bad or physically contradictory input is one line
naming the field; valid built-in tasks keep their meaning (and their plans)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nonprehensile.model import Params
from nonprehensile.planning.search.problem import GoalRegion, PlanningProblem
from nonprehensile.planning.search.state_space import StateSpace
from nonprehensile.planning.tasks.single_mode import MAX_SAMPLES, builtin_task_data, builtin_task_names, load_task, task_from_mapping

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"
P = Params()


def task(_name: str, **over):
    d = builtin_task_data(_name)
    for k, v in over.items():
        d[k] = {**d[k], **v} if isinstance(v, dict) and isinstance(d.get(k), dict) else v
    return d


def error_of(data) -> str:
    with pytest.raises(ValueError) as exc:
        task_from_mapping(data)
    msg = str(exc.value)
    assert "\n" not in msg, msg
    return msg


def on_corner_a(theta: float, x_a: float = -P.l_o, v_a: float = 0.0) -> dict:
    """Object state in M with corner A on the palm at x_a, tilted by theta (analytic)."""
    return {"x": x_a + P.l_o * math.cos(theta) - P.w_o * math.sin(theta),
            "y": P.w_m + P.l_o * math.sin(theta) + P.w_o * math.cos(theta), "theta": theta, "vx": v_a}


@pytest.mark.parametrize("name", builtin_task_names())
def test_builtins_and_examples_validate(name):
    t = load_task(name)
    assert load_task(EXAMPLES / f"{name}.yaml") == t
    assert t.combination == {"grasp": "FF", "slide": "LL", "roll": "FN", "slide-roll": "LN",
                             "free-flight": "NN"}[t.mode]


def test_builtin_plan_unchanged():
    # README: RG-RRT on grasp-8.2 with seed 0 solves with 2129 nodes.
    from nonprehensile.planning.registry import plan

    r = plan("grasp-8.2", planner="rg-rrt", seed=0)
    assert bool(r.status) and r.samples == 2129


# ------------------------------------------------------------ the combination and the mode
@pytest.mark.parametrize("name, comb, message", [
    ("slide-5cm", "FN", "combination: FN is a roll combination, not one of mode slide (LL, RR)"),
    ("grasp-8.1", "NN", "combination: NN is a free-flight combination, not one of mode grasp (FF)"),
    ("flight-catch", "LL", "combination: LL is a slide combination, not one of mode free-flight (NN)"),
    ("roll-balance", "XY", "combination: unknown combination 'XY'"),
    ("roll-balance", None, "combination: empty value (null)"),
])
def test_combination_must_belong_to_the_mode(name, comb, message):
    assert error_of(task(name, combination=comb)).startswith(message)


# --------------------------------------------------------------------------- the palm
@pytest.mark.parametrize("x, corner, at", [(10.0, "A", 10.0 - P.l_o), (0.08, "B", 0.08 + P.l_o),
                                           (-0.08, "A", -0.08 - P.l_o)])
def test_x_on_palm_must_keep_the_block_on_the_palm(x, corner, at):
    msg = error_of(task("grasp-8.1", x_on_palm=x))
    assert msg == (f"x_on_palm: corner {corner} is at x = {at:.4g} m, beyond the palm's end (|x| <= 0.1 m), "
                   "but the grasp has it on the palm")


def test_x_on_palm_at_the_end_is_accepted():
    assert task_from_mapping(task("grasp-8.1", x_on_palm=P.l_m - P.l_o)).x_on_palm == P.l_m - P.l_o


def test_params_must_fit_the_palm():
    assert error_of(task("grasp-8.1", params={"l_o": 5})) == \
        "params.l_o: the block (2 l_o = 10 m) must be shorter than the palm (2 l_m = 0.2 m)"
    assert error_of(task("grasp-8.1", params={"mu": None})) == "params.mu: must be a number (got None)"


# ------------------------------------------------- start and goal in the claimed combination
def test_analytic_corner_state_is_accepted():
    # a start built from the analytic formula (not the module's helper) is in FN
    t = task_from_mapping(task("roll-balance", start=on_corner_a(0.5), goal=on_corner_a(0.7)))
    assert t.start.theta == 0.5


def test_start_above_the_palm_in_a_contact_combination():
    start = on_corner_a(0.3)
    start["y"] += 0.003
    assert error_of(task("roll-balance", start=start)) == \
        "start.y: corner A is 0.003 m above the palm surface, but combination FN has it in contact"


def test_goal_below_the_palm():
    goal = on_corner_a(math.atan2(P.l_o, P.w_o))
    goal["y"] -= 0.003
    assert error_of(task("roll-balance", goal=goal)) == \
        "goal.y: corner A is 0.003 m below the palm surface, but combination FN has it in contact"


def test_gap_tolerance_is_one_micrometre():
    start = on_corner_a(0.3)
    start["y"] += 0.9e-6
    task_from_mapping(task("roll-balance", start=start))
    start["y"] += 0.2e-6
    assert error_of(task("roll-balance", start=start)).startswith("start.y: corner A is 1.1e-06 m above")


@pytest.mark.parametrize("name, over, message", [
    ("roll-balance", {"start": {"vx": 0.1}}, "start.vx: corner A slips at 0.1 m/s along the palm, but combination FN has it fixed"),
    ("roll-balance", {"start": {"vy": 0.05}}, "start.vy: corner A moves at 0.05 m/s normal to the palm"),
    ("slide-5cm", {"start": {"y": 0.0355}}, "start.y: corner A is 0.003 m above the palm surface, but combination LL"),
    ("slide-5cm", {"start": {"vx": 0.2}}, "start.vx: corner A slips right (at 0.2 m/s), but combination LL has it sliding left"),
    ("slide-5cm", {"combination": "RR"}, "start.vx: corner A slips left (at -0.2 m/s), but combination RR has it sliding right"),
    ("slide-5cm", {"start": {"x": 0.08}}, "start.x: corner B is at x = 0.1055 m, beyond the palm's end"),
    ("slide-roll", {"combination": "RN"}, "start.vx: corner A slips left (at -0.1 m/s), but combination RN"),
    ("flight-catch", {"start": {"y": 0.04, "theta": 0.4}}, "start.y: corner A is "),
])
def test_contact_contradictions_name_the_field(name, over, message):
    assert error_of(task(name, **over)).startswith(message)


def test_a_pivot_is_corner_a_of_one_face_and_corner_b_of_the_next():
    # roll-balance's start pivots on its face-0 corner A; that vertex is corner B of the
    # adjacent face, so "NF" from the same state is the same pivot, on that face
    from nonprehensile.planning.tasks.shapes import contact_face

    fn = task_from_mapping(task("roll-balance"))
    nf = task_from_mapping(task("roll-balance", combination="NF"))
    face_fn = contact_face(fn.physical_params, fn.start_z(), "FN")
    face_nf = contact_face(nf.physical_params, nf.start_z(), "NF")
    assert face_fn == 0 and face_nf != face_fn


def test_sliding_the_right_way_is_accepted():
    t = task_from_mapping(task("slide-5cm", combination="RR", start={"vx": 0.2}, goal={"vx": 0.2}))
    assert t.combination == "RR"


def test_flight_start_below_the_surface():
    # tilted 0.4 rad at 4 cm: the low corner is at 0.04 - l_o sin 0.4 - w_o cos 0.4 < w_m
    low = 0.04 - P.l_o * math.sin(0.4) - P.w_o * math.cos(0.4) - P.w_m
    msg = error_of(task("flight-catch", start={"y": 0.04, "theta": 0.4}))
    assert msg == f"start.y: corner A is {-low:.3g} m below the palm surface, but combination NN has it off the palm"


# ------------------------------------------------------------------------- values and caps
@pytest.mark.parametrize("name, over, message", [
    ("roll-balance", {"accel_center": [float("nan"), 0, 0]}, "accel_center.0: must be finite (got nan)"),
    ("roll-balance", {"coef": float("nan")}, "coef: must be finite (got nan)"),
    ("roll-balance", {"coef": float("inf")}, "coef: must be finite (got inf)"),
    ("roll-balance", {"workspace": {"v_max": float("nan")}}, "workspace.v_max: must be finite (got nan)"),
    ("roll-balance", {"accel_bounds": [1e308, 1, 1]}, "accel_bounds.0: must be <= 10000 (got 1e+308)"),
    ("roll-balance", {"accel_center": [0, "1e400", 0]}, "accel_center.1: must be finite (got inf)"),
    ("grasp-8.1", {"max_samples": 0}, "max_samples: must be in [1, 5,000,000] (got 0)"),
    ("grasp-8.1", {"max_samples": 1.5}, "max_samples: must be a whole number (got 1.5)"),
    ("grasp-8.1", {"max_samples": MAX_SAMPLES + 1}, "max_samples: must be in [1, 5,000,000]"),
    ("grasp-8.1", {"max_samples": True}, "max_samples: must be a whole number (got True)"),
    ("grasp-8.1", {"dt": True}, "dt: must be a number (got True)"),
    ("grasp-8.1", {"dt": 0}, "dt: must be > 0 (got 0)"),
    ("grasp-8.1", {"goal_bias": 1}, "goal_bias: must be < 1 (got 1)"),
    ("grasp-8.1", {"weights": [0] * 6}, "weights: must not be all zero"),
    ("grasp-8.1", {"tolerance": [0, 1, 1, 1, 1, 1]}, "tolerance.0: must be > 0 (got 0)"),
    ("grasp-8.1", {"workspace": {"x": [0.1, -0.1]}}, "workspace.x: needs low < high (got [0.1, -0.1])"),
    ("grasp-8.1", {"workspace": {"x": [-1e300, 1]}}, "workspace.x.0: must be >= -1000 (got -1e+300)"),
    ("grasp-8.1", {"start": {"vx": "fast"}}, "start.vx: must be a number (got 'fast')"),
    ("grasp-8.1", {"name": "a\nb"}, "name: must be one line of printable text"),
    ("grasp-8.1", {"num_inputs": 10**6}, "num_inputs: must be in [1, 1,000]"),
    ("grasp-8.1", {"n_check": -1}, "n_check: must be in [1, 100]"),
    ("grasp-8.1", {"params": [1, 2]}, "params: expected a mapping (got list)"),
    ("grasp-8.1", {"params": {"mu": -1}}, "params.mu: must be >= 0 (got -1.0)"),
    ("grasp-8.1", {"params": {"colour": 1}}, "params.colour: unknown parameter"),
])
def test_bad_values_name_the_field(name, over, message):
    assert error_of(task(name, **over)).startswith(message)


def test_yaml11_exponents_are_numbers(tmp_path):
    f = tmp_path / "t.yaml"
    f.write_text("mode: grasp\nmax_samples: 1e4\ngoal: {x: -2e-1, y: 0.1}\n")
    t = load_task(f)
    assert t.max_samples == 10_000 and t.goal.x == -0.2


# ------------------------------------------------------------------- files cut off mid-line
def _cut_after(text: str, key_line: str) -> str:
    i = text.index(key_line)
    return text[: i + len(key_line)]


@pytest.mark.parametrize("name, cut, field", [
    ("roll-balance", "combination:", "combination"),
    ("slide-5cm", "goal:", "goal"),
    ("grasp-8.2", "params:", "params"),
    ("slide-roll", "workspace:", "workspace"),
    ("grasp-8.1", "max_samples:", "max_samples"),
])
def test_file_cut_off_after_a_key_is_an_error(tmp_path, name, cut, field):
    text = (EXAMPLES / f"{name}.yaml").read_text()
    f = tmp_path / f"{name}.yaml"
    f.write_text(_cut_after(text, cut))
    with pytest.raises(ValueError) as exc:
        load_task(f)
    assert str(exc.value).startswith(f"{field}: empty value (null)")


def test_file_cut_inside_a_contact_coordinate_is_an_error(tmp_path):
    # "y: 0.0327..." cut to "y: 0.03": the block is no longer on its corner
    text = (EXAMPLES / "roll-balance.yaml").read_text()
    start = text.index("start:")
    y_at = text.index("  y: ", start) + len("  y: 0.03")
    f = tmp_path / "roll.yaml"
    f.write_text(text[:y_at])
    with pytest.raises(ValueError, match=r"^start\.y: corner A is .* below the palm surface"):
        load_task(f)


def test_duplicated_key_from_a_bad_merge_is_an_error(tmp_path):
    f = tmp_path / "t.yaml"
    f.write_text("mode: grasp\ngoal: {x: -0.2}\ngoal: {x: -0.1}\n")
    with pytest.raises(ValueError, match=r"duplicate key 'goal' \(line 3\)$"):
        load_task(f)


def test_load_task_arguments(tmp_path):
    with pytest.raises(ValueError, match=r"^task: expected a built-in name or a YAML path \(got int\)$"):
        load_task(3)
    with pytest.raises(ValueError, match="no such task file$"):
        load_task(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="not a regular file$"):
        load_task(tmp_path)


# ------------------------------------------------------- StateSpace, GoalRegion, PlanningProblem
LO, HI = -np.ones(6), np.ones(6)


def one_line(func) -> str:
    with pytest.raises(ValueError) as exc:
        func()
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("make, message", [
    (lambda: StateSpace(LO[:5], HI), "low: expected 6 values (x, y, theta, vx, vy, omega), got shape (5,)"),
    (lambda: StateSpace(LO, LO), "high: must exceed low (x: -1 <= -1)"),
    (lambda: StateSpace(LO, np.r_[HI[:5], np.inf]), "high: must be finite (omega is inf)"),
    (lambda: StateSpace(LO, HI, [0] * 6), "weights: must be >= 0 and not all zero"),
    (lambda: StateSpace(LO, HI, [1, 1, 1, 1, 1, np.nan]), "weights: must be finite (omega is nan)"),
    (lambda: StateSpace(LO, HI, angle_range=float("nan")), "angle_range: must be a finite number > 0"),
    (lambda: StateSpace(-1e308 * HI, 1e308 * HI), "high: the extent high - low overflows"),
    (lambda: StateSpace("abc", HI), "low: expected 6 numbers (x, y, theta, vx, vy, omega), got a string"),
    (lambda: StateSpace([[1, 2], [3]], HI), "low: expected 6 numbers"),
    (lambda: StateSpace(LO, HI).distance([0] * 5, [0] * 6), "a: expected states of 6 values (..., 6), got shape (5,)"),
    (lambda: StateSpace(LO, HI).contains(3.0), "s: expected states of 6 values (..., 6), got shape ()"),
    (lambda: StateSpace(LO, HI).sample(np.random.default_rng(0), [0] * 6, 2.0), "bias: must be a number in [0, 1]"),
    (lambda: StateSpace(LO, HI).sample(None, [0] * 6), "rng: expected a numpy.random.Generator"),
    (lambda: StateSpace(LO, HI).sample(np.random.default_rng(0), [0] * 3), "goal: expected 6 values"),
    (lambda: GoalRegion([0] * 6, [0.1] * 5), "tolerance: expected 6 values"),
    (lambda: GoalRegion([0] * 6, [0.1, 0, 1, 1, 1, 1]), "tolerance: must be > 0 (y is 0)"),
    (lambda: GoalRegion([np.nan] + [0] * 5), "goal: must be finite (x is nan)"),
    (lambda: GoalRegion([0] * 6).contains([1, 2]), "s: expected states of 6 values"),
    (lambda: PlanningProblem(StateSpace(LO, HI), [0] * 6, GoalRegion([0] * 6), [0] * 11),
     "start_z: expected 12 values (x_o ... thd_m), got shape (11,)"),
    (lambda: PlanningProblem(StateSpace(LO, HI), [0] * 6, GoalRegion([0] * 6), [np.nan] * 12),
     "start_z: must be finite (x_o is nan)"),
    (lambda: PlanningProblem(StateSpace(LO, HI), [0] * 6, [0] * 6, [0] * 12), "goal: expected a GoalRegion (got list)"),
    (lambda: PlanningProblem("space", [0] * 6, GoalRegion([0] * 6), [0] * 12), "space: expected a StateSpace (got str)"),
    (lambda: PlanningProblem(StateSpace(LO, HI), [2] + [0] * 5, GoalRegion([0] * 6), [0] * 12),
     "start.x: outside the state space (2 not in [-1, 1])"),
])
def test_planning_entry_points(make, message):
    assert one_line(make).startswith(message)


def test_planning_entry_points_accept_valid_input():
    sp = StateSpace(LO, HI)
    assert sp.distance(np.zeros((4, 6)), np.zeros(6)).shape == (4,)
    assert sp.distance(np.zeros(6), np.r_[1.0, 0, 0, 0, 0, 0]) == 0.5  # |1| / range 2
    g = GoalRegion([0] * 6)
    assert g.contains(np.zeros((3, 6))).tolist() == [True] * 3 and g.contains([np.nan] * 6) is False
    pb = PlanningProblem(sp, np.zeros((1, 6)), g, np.zeros((1, 12)))
    assert pb.start.shape == (6,) and pb.start_z.shape == (12,)
    rng1, rng2 = np.random.default_rng(3), np.random.default_rng(3)
    draws = [sp.sample(rng1, np.zeros(6), 0.3) for _ in range(5)]
    ref = [np.zeros(6) if rng2.random() < 0.3 else LO + (HI - LO) * rng2.random(6) for _ in range(5)]
    np.testing.assert_array_equal(draws, ref)
