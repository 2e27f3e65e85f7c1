"""The plant and sensor seam (issue 19, item 4): the runtime against plants written here.

* a plant that replays a recorded ``execute`` run (its states, combinations and faces) gives
  the same inputs, estimates and summary as ``execute`` with the default simulator, bit for bit;
* so does a thin plant written here on the forward simulator alone, and a camera written here
  that sends its frames without the palm's state (the runtime places them from its encoders);
* the protocols: the defaults conform, bad input is one ValueError naming the argument.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.control.execute import execute
from nonprehensile.control.plant import Plant, PlantState, PlantStep, SimulatedPlant
from nonprehensile.control.robustness import run_world
from nonprehensile.control.runtime import ControlRuntime, RunRecord, run_loop
from nonprehensile.control.sensors import Camera, CameraStream, Frame, Sensor
from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params
from nonprehensile.model.dynamics import contact_dynamics
from nonprehensile.model.geometry import object_pose_world
from nonprehensile.model.layout import PALM
from nonprehensile.model.simulator import simulate
from nonprehensile.model.state import flat_rest_state

HOLD_S = 0.3


@pytest.fixture(scope="module")
def roll_plan():
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    return plan_hybrid("grasp-roll-8.3", seed=0)


@pytest.fixture(scope="module")
def grasp_plan():
    from nonprehensile.planning.registry import plan

    return plan("grasp-8.2", seed=0)


@pytest.fixture(scope="module")
def roll_run(roll_plan):
    world, cam_seed = run_world(roll_plan.params, 0, 1)
    return world, cam_seed, execute(roll_plan, world=world, seed=cam_seed, hold_s=HOLD_S)


class ReplayPlant:
    """Replays a recorded run: the state, combination and face of each period, whatever the input;
    it keeps the inputs it was given, to be compared with the recorded ones."""

    def __init__(self, result):
        self.result = result
        self.i = -1
        self.inputs: list[np.ndarray] = []

    def reset(self, z0, *, combination, face=0):
        if not np.array_equal(np.asarray(z0, dtype=float), self.result.z[0]):
            raise ValueError("z0: not the recorded run's start")
        self.i = 0

    def step(self, u, dt):
        self.inputs.append(np.array(u, dtype=float))
        self.i += 1
        return PlantStep(dt)

    def palm(self):
        return self.result.z[self.i, PALM].copy()

    def object_pose(self):
        return object_pose_world(self.result.z[self.i])

    def state(self):
        r = self.result
        return PlantState(r.z[self.i], r.combinations[self.i], int(r.faces[self.i]))


class ThinSimulatorPlant:
    """The forward simulator driven here directly (not through SimulatedPlant)."""

    def __init__(self, world):
        self.world = world

    def reset(self, z0, *, combination, face=0):
        self.z, self.comb, self.face = np.array(z0, dtype=float), combination, face

    def step(self, u, dt):
        u = np.asarray(u, dtype=float)
        keep = contact_dynamics(self.world, self.z, u, self.comb, self.face).consistent
        tr = simulate(self.world, self.z, PiecewiseConstantInput([0.0], [u]), dt,
                      combination=self.comb if keep else None, face=self.face)
        self.z, self.comb, self.face = np.array(tr.final_state), tr.final_combination, int(tr.faces[-1])
        done = tr.t[-1] < dt * (1 - 1e-9) or not np.all(np.isfinite(self.z))
        why = f"the simulation stopped ({tr.termination}: {tr.message})" if done else ""
        return PlantStep(float(tr.t[-1]), done, why, tuple(tr.notes))

    def palm(self):
        return self.z[PALM].copy()

    def object_pose(self):
        return object_pose_world(self.z)

    def state(self):
        return PlantState(self.z, self.comb, self.face)


class PalmlessCamera:
    """A camera written here: every ``every`` polls a noisy pose, delivered one frame late and
    without the palm's state (as a real camera's driver would: the runtime places it)."""

    def __init__(self, camera, seed, dt):
        self.camera, self.rng = camera, np.random.default_rng(seed)
        self.every = max(1, int(round(camera.period_s / dt)))
        self.k, self.queue = 0, []

    def poll(self, t, plant):
        if self.k % self.every == 0:
            noise = self.rng.normal(size=3) * np.array([self.camera.sigma_position_m, self.camera.sigma_position_m,
                                                        self.camera.sigma_angle_rad])
            self.queue.append((self.k + self.every * self.camera.latency_frames, Frame(t, plant.object_pose() + noise)))
        out = [f for due, f in self.queue if due <= self.k]
        self.queue = [(due, f) for due, f in self.queue if due > self.k]
        self.k += 1
        return out


def _same(a, b):
    for name in ("t", "z", "u", "estimates", "faces"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.combinations == b.combinations
    # the same run whatever the plant; only the record of which plant ran it differs (a plant
    # without a name is recorded by its class's name)
    sa, sb = a.summary(), b.summary()
    assert {sa.pop("plant"), sb.pop("plant")} <= {"simulator", "ReplayPlant", "ThinSimulatorPlant"}
    assert sa == sb


def test_test_plants_and_sensor_conform():
    assert isinstance(ReplayPlant(None), Plant) and isinstance(ThinSimulatorPlant(Params()), Plant)
    assert isinstance(SimulatedPlant(Params()), Plant)
    assert isinstance(PalmlessCamera(Camera(), 0, 1e-3), Sensor)
    assert isinstance(CameraStream(Camera(), seed=0, dt=1e-3), Sensor)
    assert not isinstance(object(), Plant) and not isinstance(object(), Sensor)


def test_replay_plant_gives_execute_bit_for_bit(roll_plan, roll_run):
    world, cam_seed, ref = roll_run
    assert ref.mode_sequence == ("FF", "FN") and ref.t.size > 1000
    plant = ReplayPlant(ref)
    again = execute(roll_plan, world=world, seed=cam_seed, hold_s=HOLD_S, plant=plant)
    _same(again, ref)
    # the inputs the plant was stepped with: the recorded ones, every period but the last
    assert np.array_equal(np.array(plant.inputs), ref.u[:-1])


def test_runtime_by_hand_against_the_replay(roll_plan, roll_run):
    """The runtime driven without run_loop: frames in, palm in, input out."""
    _, cam_seed, ref = roll_run
    rt = ControlRuntime.for_plan(roll_plan, camera=Camera(), hold_s=HOLD_S)
    plant = ReplayPlant(ref)
    plant.reset(rt.start.z, combination=rt.start.combination, face=rt.start.face)
    cam = CameraStream(Camera(), seed=np.random.default_rng(cam_seed), dt=rt.dt)
    us = []
    while not rt.finished:
        us.append(rt.tick(plant.palm(), cam.poll(rt.t, plant)))
        plant.step(us[-1], rt.dt)
    assert np.array_equal(np.array(us), ref.u)


def test_palmless_frames_placed_by_the_runtime(roll_plan, roll_run):
    world, cam_seed, ref = roll_run
    again = execute(roll_plan, world=world, seed=cam_seed, hold_s=HOLD_S, plant=ReplayPlant(ref),
                    sensor=PalmlessCamera(Camera(), cam_seed, 1e-3))
    _same(again, ref)


def test_thin_simulator_plant_gives_execute_bit_for_bit(grasp_plan):
    world, cam_seed = run_world(grasp_plan.params, 0, 0)
    ref = execute(grasp_plan, world=world, seed=cam_seed, hold_s=HOLD_S)
    again = execute(grasp_plan, world=world, seed=cam_seed, hold_s=HOLD_S, plant=ThinSimulatorPlant(world))
    _same(again, ref)
    assert ref.succeeded


def test_true_state_runtime_against_the_replay(roll_plan):
    ref = execute(roll_plan, camera=None, hold_s=HOLD_S)
    again = execute(roll_plan, camera=None, hold_s=HOLD_S, plant=ReplayPlant(ref))
    _same(again, ref)


def test_run_loop_record(grasp_plan):
    rt = ControlRuntime.for_plan(grasp_plan, camera=None, hold_s=0.0)
    rec = run_loop(SimulatedPlant(grasp_plan.params), rt)
    assert isinstance(rec, RunRecord) and rec.periods == rec.t.size == rt.n_steps + 1
    assert not rec.z.flags.writeable and np.array_equal(rec.u[-1], np.zeros(3))
    with pytest.raises(RuntimeError, match="run is over"):
        rt.tick(np.zeros(6), state=np.zeros(12))


# ------------------------------------------------------------------------------ bad input
def _one_line(exc_info, name):
    msg = str(exc_info.value)
    assert "\n" not in msg and msg.startswith(f"{name}:"), msg


@pytest.mark.parametrize("call, name", [
    (lambda p: p.reset(np.zeros(5), combination="FF"), "z0"),
    (lambda p: p.reset(np.full(12, math.nan), combination="FF"), "z0"),
    (lambda p: p.reset(flat_rest_state(Params()), combination="XX"), "combination"),
    (lambda p: p.reset(flat_rest_state(Params()), combination="FF", face=-1), "face"),
    (lambda p: p.reset(flat_rest_state(Params()), combination="FF", face=True), "face"),
])
def test_simulated_plant_bad_reset(call, name):
    with pytest.raises(ValueError) as e:
        call(SimulatedPlant(Params()))
    _one_line(e, name)


@pytest.mark.parametrize("u, dt, name", [
    ([0.0, 0.0], 1e-3, "u"), ([math.nan, 0.0, 0.0], 1e-3, "u"), ("abc", 1e-3, "u"),
    ([0.0] * 3, 0.0, "dt"), ([0.0] * 3, -1e-3, "dt"), ([0.0] * 3, math.inf, "dt"), ([0.0] * 3, True, "dt"),
])
def test_simulated_plant_bad_step(u, dt, name):
    p = SimulatedPlant(Params())
    p.reset(flat_rest_state(Params()), combination="FF")
    with pytest.raises(ValueError) as e:
        p.step(u, dt)
    _one_line(e, name)


def test_plant_misuse():
    with pytest.raises(ValueError) as e:
        SimulatedPlant("world")
    _one_line(e, "world")
    with pytest.raises(RuntimeError, match="reset"):
        SimulatedPlant(Params()).step(np.zeros(3), 1e-3)
    with pytest.raises(ValueError) as e:
        PlantState(np.zeros(3), "FF")
    _one_line(e, "z")


def test_runtime_bad_input(grasp_plan):
    rt = ControlRuntime.for_plan(grasp_plan, camera=Camera(), hold_s=0.0)
    palm = rt.start.z[PALM]
    for kwargs, name in [({"palm": np.zeros(5)}, "palm"), ({"palm": [math.nan] * 6}, "palm"),
                         ({"palm": "palm"}, "palm"), ({"palm": palm, "frames": [object()]}, "frames"),
                         ({"palm": palm, "frames": [Frame(5.0, np.zeros(3))]}, "frames")]:
        with pytest.raises(ValueError) as e:
            rt.tick(**kwargs)
        _one_line(e, name)
    true_state = ControlRuntime.for_plan(grasp_plan, camera=None, hold_s=0.0)
    with pytest.raises(ValueError) as e:
        true_state.tick(palm)
    _one_line(e, "state")
    with pytest.raises(ValueError) as e:
        true_state.tick(palm, state=np.zeros(7))
    _one_line(e, "state")
    with pytest.raises(ValueError) as e:
        true_state.tick(palm, [Frame(0.0, np.zeros(3))], state=rt.start.z)
    _one_line(e, "frames")
    for kwargs, name in [({"controller": object()}, "controller"), ({"start": None}, "start"),
                         ({"estimator": object()}, "estimator"), ({"control_rate_hz": 0}, "control_rate_hz"),
                         ({"hold_s": -1.0}, "hold_s"), ({"palm_history": 0}, "palm_history")]:
        args = {"controller": rt.controller, "start": rt.start, **kwargs}
        with pytest.raises(ValueError) as e:
            ControlRuntime(args.pop("controller"), **args)
        _one_line(e, name)


def test_loop_and_execute_bad_seam(grasp_plan):
    rt = ControlRuntime.for_plan(grasp_plan, camera=None, hold_s=0.0)
    for call, name in [(lambda: run_loop(object(), rt), "plant"),
                       (lambda: run_loop(SimulatedPlant(grasp_plan.params), object()), "runtime"),
                       (lambda: run_loop(SimulatedPlant(grasp_plan.params), rt, object()), "sensor"),
                       (lambda: run_loop(SimulatedPlant(grasp_plan.params), rt,
                                         CameraStream(Camera(), seed=0, dt=1e-3)), "sensor"),
                       (lambda: execute(grasp_plan, plant=object()), "plant"),
                       (lambda: execute(grasp_plan, sensor=object()), "sensor"),
                       (lambda: execute(grasp_plan, camera=None, sensor=CameraStream(Camera(), seed=0, dt=1e-3)),
                        "sensor")]:
        with pytest.raises(ValueError) as e:
            call()
        _one_line(e, name)


@pytest.mark.parametrize("call, name", [
    (lambda: Frame(math.nan, np.zeros(3)), "t"), (lambda: Frame(0.0, np.zeros(2)), "pose"),
    (lambda: Frame(0.0, np.zeros(3), np.zeros(5)), "palm"),
    (lambda: CameraStream("camera", seed=0, dt=1e-3), "camera"),
    (lambda: CameraStream(Camera(), seed=-1, dt=1e-3), "seed"),
    (lambda: CameraStream(Camera(), seed=0, dt=0.0), "dt"),
])
def test_sensor_bad_input(call, name):
    with pytest.raises(ValueError) as e:
        call()
    _one_line(e, name)
