"""The step loop: recorded arrays are consistent, feedback makes the error decay as exp(-K t),
bounds hold at every step, the limits get the previous step's qd, Ctrl-C keeps the steps
done."""

from __future__ import annotations

import dataclasses
import os
import re
import signal

import numpy as np
import pinocchio as pin
import pytest
from conftest import Q_START, ROOT, paper_fk
from oracles import PANDA_LOCKED, gravity, inverse_dynamics, load_robot, mass_matrix
from scipy.spatial.transform import Rotation
from test_methods import lexicographic_by_faces

from prrr_pin.config import load_config, parse_config
from prrr_pin.experiment import Experiment, build
from prrr_pin.robot import Robot
from prrr_pin.sources.example_robot_data import ExampleRobotData
from prrr_pin.step import loop
from prrr_pin.step.limits import Limit, Limits
from prrr_pin.step.limits.position import PositionLimit
from prrr_pin.step.limits.velocity import VelocityLimit
from prrr_pin.step.loop import CHUNK, simulate
from prrr_pin.step.methods.analytic import Analytic
from prrr_pin.step.methods.drift_qp import DriftQP
from prrr_pin.step.objective import Objective, ObjectiveTerm
from prrr_pin.step.objective.kinetic import Kinetic
from prrr_pin.step.objective.potential import Potential
from prrr_pin.step.problem import Status
from prrr_pin.step.recording import EnergyRecord, Recording
from prrr_pin.step.state import KinematicState
from prrr_pin.step.tasks.frame_orientation import FrameOrientation
from prrr_pin.step.tasks.frame_position import FramePosition
from prrr_pin.step.trajectories.circle import paper_circle
from prrr_pin.step.trajectories.line import Line
from prrr_pin.step.trajectories.orientation import Orientation

DT = 1e-3
FREE = np.full(4, np.inf)
START = paper_fk(Q_START)  # the end effector at Q_START on the task axes x, z


def run(prrr: Robot, method, n_steps: int, q0=Q_START, K=0.0, limit=FREE, traj=None,
        wp: float = 0.5, metric: str = "mass", wt: float = 300.0, extra=(), **kw) -> Recording:
    """The PRRR's end effector on x, z following ``traj`` (the paper's circle)."""
    task = FramePosition("ee", prrr.frame_id("ee"), [0, 2], traj or paper_circle(START), K, wt)
    objective = Objective([Kinetic(1.0, metric), Potential(wp)])
    limits = Limits([VelocityLimit(-limit, limit), PositionLimit(prrr.position_limits, 4),
                     *extra], 4)
    return simulate(prrr, [task], objective, limits, method, q0, DT, n_steps, **kw)


def test_recorded_arrays_are_consistent(prrr: Robot) -> None:
    rec = run(prrr, Analytic(4, 2), 200)
    assert rec.t.shape == (201,) and rec.q.shape == (201, 4) and rec.qdot.shape == (200, 4)
    assert rec.task_error.shape == (201, 2)
    assert rec.status.shape == rec.alpha.shape == rec.iterations.shape == (200,)
    assert rec.step_time.shape == (200, 5)
    np.testing.assert_allclose(rec.t[1] - rec.t[0], DT)
    np.testing.assert_allclose(rec.q[1:], rec.q[:-1] + DT * rec.qdot, atol=1e-15)
    x_des, _ = paper_circle(START).sample(rec.t)
    for k in (0, 57, 200):  # e = x - x_d, x by the paper's closed form
        np.testing.assert_allclose(rec.task_error[k], paper_fk(rec.q[k]) - x_des[k], atol=1e-14)
    assert np.all(rec.status == Status.SOLVED)
    assert np.all(rec.alpha == 1.0) and np.all(rec.iterations == 0)  # no QP in analytic
    assert np.all(rec.step_time >= 0) and np.all(rec.step_time[:, 2] > 0)  # solver time
    assert not rec.interrupted


def test_the_path_s_reference_is_kept_as_the_steps_were_given_it(prrr: Robot) -> None:
    n = CHUNK + 100  # two chunks of the reference
    rec = run(prrr, Analytic(4, 2), n, path=0)
    x_des, xdot_des = paper_circle(START).sample(rec.t)
    np.testing.assert_allclose(rec.x_des, x_des, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(rec.xdot_des, xdot_des, rtol=0.0, atol=1e-15)
    assert rec.x.shape == (n + 1, 0)  # the actual path is the experiment's to draw
    assert run(prrr, Analytic(4, 2), 10).x_des.shape == (11, 0)  # no path: none kept


def test_open_loop_pseudo_inverse_follows_the_paper_circle(prrr: Robot) -> None:
    rec = run(prrr, Analytic(4, 2), round(2 * np.pi / DT), wp=0.0, metric="identity")
    error = np.linalg.norm(rec.task_error, axis=1)
    assert error.max() < 5e-3  # Euler drift only, first order in dt
    np.testing.assert_allclose(paper_fk(rec.q[-1]), START, atol=5e-3)  # closed the circle


@pytest.mark.parametrize("K", [5.0, 20.0])
def test_feedback_error_decays_as_exp_minus_gain_times_t(prrr: Robot, K: float) -> None:
    """Task term dominating, no bound active: e' = -K e, so |e(t)| = |e0| exp(-K t)."""
    q0 = Q_START + np.array([0.0, 0.02, -0.03, 0.01])  # start off the path
    hold = Line(START, START, duration=1.0)
    rec = run(prrr, DriftQP(4, 2), 300, q0=q0, K=K, traj=hold, wp=0.0, wt=1e5)
    assert np.all(rec.status == Status.SOLVED)
    error = np.linalg.norm(rec.task_error, axis=1)
    assert error[0] > 0.01
    assert np.all(np.diff(error) < 0)
    rate = -np.diff(np.log(error)) / DT  # the decay rate, step by step
    np.testing.assert_allclose(rate, K, rtol=0.02)  # Euler's (1 - K dt)^k is within 1 %


def test_drift_qp_keeps_every_step_inside_the_box(prrr: Robot) -> None:
    limit = np.array([0.5, 1.0, 1.0, 1.0])
    rec = run(prrr, DriftQP(4, 2), 1500, K=10.0, limit=limit)
    assert np.all(rec.qdot >= rec.qdot_min - 1e-9) and np.all(rec.qdot <= rec.qdot_max + 1e-9)
    assert np.all(np.abs(rec.qdot) <= limit + 1e-9)
    on_a_bound = np.isclose(np.abs(rec.qdot), limit, atol=1e-9).any(axis=1)
    assert on_a_bound.sum() > 100  # bounds do bite, on many steps


class Witness(Limit):
    """A limit that keeps what it was given, and bounds nothing."""

    def __init__(self) -> None:
        self.seen: list[np.ndarray] = []

    def bounds(self, q, qdot_previous, dt):
        self.seen.append(qdot_previous.copy())
        return np.full(4, -np.inf), np.full(4, np.inf)


def test_limits_get_the_previous_steps_velocity_and_zero_first(prrr: Robot) -> None:
    witness, limit = Witness(), np.array([0.5, 1.0, 1.0, 1.0])
    rec = run(prrr, DriftQP(4, 2), 50, K=10.0, limit=limit, extra=[witness])
    np.testing.assert_array_equal(witness.seen[0], 0.0)
    np.testing.assert_array_equal(np.array(witness.seen[1:]), rec.qdot[:-1])
    without = run(prrr, DriftQP(4, 2), 50, K=10.0, limit=limit)  # a limit of +-inf: no change
    for name in ("qdot_min", "qdot_max", "qdot"):
        np.testing.assert_array_equal(getattr(rec, name), getattr(without, name))


def test_ctrl_c_keeps_the_steps_done(prrr: Robot) -> None:
    def stop_at_3000(k: int) -> None:
        if k >= 3000:
            raise KeyboardInterrupt

    rec = run(prrr, Analytic(4, 2), 20_000, on_progress=stop_at_3000, path=0)  # 20 ms and more
    assert rec.interrupted
    n = rec.n_steps
    assert 3000 <= n < 20_000
    assert rec.q.shape == (n + 1, 4) and rec.t.shape == (n + 1,) and rec.status.shape == (n,)
    x_des, _ = paper_circle(START).sample(rec.t[n : n + 1])
    np.testing.assert_allclose(rec.task_error[n], paper_fk(rec.q[n]) - x_des[0], atol=1e-14)
    assert rec.x_des.shape == (n + 1, 2)  # the path's reference to the last sample done
    np.testing.assert_allclose(rec.x_des[n], x_des[0], rtol=0.0, atol=1e-15)


@pytest.fixture(scope="module")
def panda_turn():
    """Panda, fingers locked: hold the hand's centre and turn it 0.4 rad in 1 s; a function
    of the number of steps and the orientation's weight that runs it (fresh parts)."""
    robot, q0 = ExampleRobotData().load("panda", PANDA_LOCKED)
    frame = robot.frame_id("panda_hand_tcp")
    start = robot.frame_pose(q0, frame)
    goal = start[:3, :3] @ Rotation.from_rotvec([0.0, 0.0, 0.4]).as_matrix()
    limit = robot.velocity_limit

    def turn(n_steps: int, turn_weight: float = 300.0) -> Recording:
        tasks = [
            FramePosition("panda_hand_tcp", frame, [0, 1, 2],
                          Line(start[:3, 3], start[:3, 3], duration=1.0), 10.0, 300.0),
            FrameOrientation("panda_hand_tcp", frame, Orientation(start[:3, :3], goal, 1.0),
                             10.0, turn_weight),
        ]
        limits = Limits([VelocityLimit(-limit, limit), PositionLimit(robot.position_limits, 7)],
                        7)
        return simulate(robot, tasks, Objective([Kinetic(1.0, "mass")]), limits, DriftQP(7, 6),
                        q0, 0.002, n_steps)

    return robot, frame, start, goal, turn


def test_pose_task_reaches_a_goal_orientation_while_holding_position(panda_turn) -> None:
    """The error decays and the goal is reached (scipy's rotations, not Pinocchio's)."""
    robot, frame, start, goal, turn = panda_turn
    rec = turn(750)
    assert rec.task_error.shape == (751, 6)
    assert np.all(rec.status == Status.SOLVED)
    final = robot.frame_pose(rec.q[-1], frame)
    angle = np.linalg.norm(Rotation.from_matrix(goal.T @ final[:3, :3]).as_rotvec())
    assert angle < 1e-3 and np.linalg.norm(rec.task_error[-1, 3:]) == pytest.approx(angle)
    assert np.linalg.norm(final[:3, 3] - start[:3, 3]) < 1e-3
    turned = np.linalg.norm(Rotation.from_matrix(start[:3, :3].T @ final[:3, :3]).as_rotvec())
    assert turned == pytest.approx(0.4, abs=1e-3)


def test_each_task_has_its_own_weight(panda_turn) -> None:
    """The orientation weighted 1e5 times less than the position: the hand still holds its
    centre, but the turn lags far behind the equally weighted run's."""
    *_, turn = panda_turn
    even, light = turn(400), turn(400, turn_weight=3e-3)
    lag_even = np.linalg.norm(even.task_error[-1, 3:])
    lag_light = np.linalg.norm(light.task_error[-1, 3:])
    assert lag_light > 0.1 > 100 * lag_even
    assert np.linalg.norm(light.task_error[:, :3], axis=1).max() < 2e-3


def test_a_reference_sampled_in_chunks_gives_the_same_run(panda_turn) -> None:
    """The core samples the references CHUNK samples at a time: across a chunk's end, each
    step is the one a pipeline gives fed the references sampled whole (a turn still under
    way there)."""
    robot, frame, start, goal, turn = panda_turn
    q0, dt, slow = turn(1).q[0], 0.002, 2.0 * CHUNK * 0.002  # half turned at the chunk's end

    def parts() -> tuple:
        tasks = [
            FramePosition("panda_hand_tcp", frame, [0, 1, 2],
                          Line(start[:3, 3], start[:3, 3] + 0.05, duration=slow), 10.0, 300.0),
            FrameOrientation("panda_hand_tcp", frame, Orientation(start[:3, :3], goal, slow),
                             10.0, 300.0),
        ]
        limits = Limits([VelocityLimit(-robot.velocity_limit, robot.velocity_limit),
                         PositionLimit(robot.position_limits, 7)], 7)
        return tasks, Objective([Kinetic(1.0, "mass")]), limits, DriftQP(7, 6)

    rec = simulate(robot, *parts(), q0, dt, CHUNK + 4)  # two chunks
    tasks, *others = parts()
    core = loop.pipeline(robot, tasks, *others)
    references = [task.reference(rec.t) for task in tasks]
    for k in range(CHUNK - 4, CHUNK + 4):
        for i, (x_des, xdot_des) in enumerate(references):
            core.set_reference(i, np.reshape(x_des[k : k + 1], (1, -1)),
                               np.reshape(xdot_des[k : k + 1], (1, -1)))
        result = core.step(rec.q[k], rec.qdot[k - 1], dt, 0)
        assert result.status == rec.status[k]
        assert np.abs(result.qdot - rec.qdot[k]).max() < 1e-12, k


@pytest.mark.parametrize("config", ["drift_corrected", "panda_circle"])
def test_the_memory_a_run_needs_is_that_of_its_arrays(config: str) -> None:
    exp = build(load_config(ROOT / "configs" / f"{config}.yaml")[0])
    exp = build(exp.config.model_copy(update={
        "trajectory": exp.config.trajectory.model_copy(update={"duration": 0.1})}))
    rec = exp.run()
    arrays = [a for a in (*vars(rec).values(), *vars(rec.energy).values())
              if isinstance(a, np.ndarray)]
    robot, m = exp.robot, rec.task_error.shape[1]
    shapes = Recording.row_shapes(robot.nq, robot.nv, m, rec.x.shape[1],
                                  rec.orientation_error.shape[1])
    needed = Recording.bytes_needed(rec.n_steps, shapes, EnergyRecord.row_bytes(robot.nv))
    assert needed == sum(a.nbytes for a in arrays)


def test_a_scaled_steps_alpha_is_recorded() -> None:
    """bounded_qp: the SCALED steps apply alpha v (alpha < 1, recorded), the others v whole."""
    exp = build(load_config(ROOT / "configs" / "bounded_qp.yaml")[0])
    exp = build(exp.config.model_copy(update={
        "trajectory": exp.config.trajectory.model_copy(update={"duration": 1.0})}))
    rec = exp.simulate()
    scaled = rec.status == Status.SCALED
    assert scaled.any() and np.all(rec.alpha[scaled] < 1.0) and np.all(rec.alpha[~scaled] == 1.0)
    task = exp.tasks[0]
    from prrr_pin.step.state import KinematicState

    for k in np.flatnonzero(scaled)[::25]:
        state = KinematicState(exp.robot).update(rec.q[k])
        _, J_e, ff = task.compute(state, task.reference(rec.t[k : k + 1]), 0)
        np.testing.assert_allclose(J_e @ rec.qdot[k], rec.alpha[k] * ff, atol=1e-8)
    assert rec.iterations[scaled].min() > 0


@pytest.mark.parametrize(("method", "q0"), [
    ("prioritized", [0.0, 0.5, -1.0, 0.8]),  # case2_smooth's start, at rest
    ("drift_qp", [0.0, 0.5, 2.55, 0.8]),  # q2 0.05 rad below its limit
    ("qp", [2.9, 0.5, -1.0, 0.8]),  # the carriage 0.1 m from its end
])
def test_acceleration_limits_hold_at_every_step(method: str, q0: list[float]) -> None:
    """From the recorded arrays: |qd[k] - qd[k-1]| <= qddot_max dt with qd[-1] = 0, the box
    never empty, the position limits never crossed."""
    config, _ = load_config(ROOT / "configs" / "case2_smooth.yaml")
    data = config.model_dump()
    data["ik"] = {"method": method, "K": 10.0}  # a method's options are its own
    data["robot"]["q0"], data["trajectory"]["duration"] = q0, 2.0
    exp = build(parse_config(data, "acceleration"))
    rec = exp.simulate()
    assert np.all(rec.status != Status.FAILED)
    step = np.diff(np.vstack([np.zeros(4), rec.qdot]), axis=0)
    assert np.abs(step).max() <= 5.0 * 1e-3 + 1e-9  # to the QP tolerance on the box
    assert np.all(rec.qdot_min <= rec.qdot_max)
    assert np.all(rec.qdot >= rec.qdot_min - 1e-9) and np.all(rec.qdot <= rec.qdot_max + 1e-9)
    assert all(exp.robot.within_limits(q) for q in rec.q)


@pytest.mark.parametrize(("method", "scale"), [("prioritized", 1.0), ("drift_qp", 0.5),
                                               ("qp", 1.0)])
def test_torque_limits_hold_at_every_step_up_to_the_linearisation(method, scale) -> None:
    """Case 2's energy with torque limits: the energy account's torques (RNEA at the
    recorded motion; its agreement with Lagrange's equations from yourdfpy is checked in
    tests/test_energy.py) stay within scale x effort, but for the difference between h at
    qd[k-1] (the limit's) and at the midpoint velocity (the account's): measured up to 0.2 %."""
    config, _ = load_config(ROOT / "configs" / "case2_energy.yaml")
    data = config.model_dump() | {"limits": [
        {"type": "velocity"}, {"type": "position"}, {"type": "torque", "scale": scale}]}
    data["ik"] = {"method": method, "K": 10.0}
    data["trajectory"]["duration"] = 2.0
    exp = build(parse_config(data, "torque"))
    rec = exp.run()
    assert np.all(rec.status != Status.FAILED)
    ratio = np.abs(rec.energy.torque) / (scale * exp.robot.effort_limit)
    assert ratio.max() <= 1.002
    assert ratio.max() > 0.99  # the limits bind
    assert np.all(rec.qdot >= rec.qdot_min - 1e-9) and np.all(rec.qdot <= rec.qdot_max + 1e-9)
    # where they bind most, the oracle's inverse dynamics (Lagrange's equations on yourdfpy's
    # model, no Pinocchio) agrees
    robot, dt = load_robot("prrr"), exp.config.trajectory.dt
    for k in np.argsort(ratio.max(axis=1))[-2:]:
        before = rec.qdot[k - 1] if k > 0 else np.zeros(4)
        tau = inverse_dynamics(robot, rec.q[k], 0.5 * (before + rec.qdot[k]),
                               (rec.qdot[k] - before) / dt)
        assert np.all(np.abs(tau) <= scale * exp.robot.effort_limit * 1.003)


def test_the_shipped_prioritized_run_ends_on_the_path() -> None:
    """configs/prioritized.yaml: within 1e-4 m at the end (drift_corrected: 3.9e-3 m)."""
    rec = build(load_config(ROOT / "configs" / "prioritized.yaml")[0]).simulate()
    assert np.all(rec.status != Status.FAILED) and np.any(rec.status == Status.LIMITED)
    assert np.linalg.norm(rec.x[-1] - rec.x_des[-1]) < 1e-4


def shipped_experiment(name: str) -> Experiment:
    return build(load_config(ROOT / "configs" / f"{name}.yaml")[0])


def test_limited_steps_are_the_two_stage_optimum() -> None:
    """Sampled LIMITED steps of the shipped prioritized run, rebuilt here at its own q (W, c
    from D and g, the box by the velocity and position rules): both stages solved on every
    face of the box (the least task residual the box allows, then the least energy at that
    task velocity), to 1e-9."""
    exp = shipped_experiment("prioritized")
    rec = exp.simulate()
    limited = np.flatnonzero(rec.status == Status.LIMITED)
    assert limited.size > 1000
    task, state = exp.tasks[0], KinematicState(exp.robot)
    for k in limited[:: limited.size // 100]:
        state.update(rec.q[k])
        e, J, ff = task.compute(state, task.reference(rec.t[k : k + 1]), 0)
        kinetic, potential = exp.objective.terms
        W, c = kinetic.wk * state.D, potential.wp * state.g
        limits = exp.robot.position_limits
        gain = exp.limits.limits[1].gain
        lower, upper = -exp.limits.limits[0].qdot_max, exp.limits.limits[0].qdot_max.copy()
        rows = limits.v_index
        lower[rows] = np.clip(gain * (limits.lower - rec.q[k, limits.q_index]) / 0.001,
                              lower[rows], upper[rows])
        upper[rows] = np.clip(gain * (limits.upper - rec.q[k, limits.q_index]) / 0.001,
                              lower[rows], upper[rows])
        best = lexicographic_by_faces(W, c, J, ff - task.gain * e, lower, upper)
        assert np.abs(rec.qdot[k] - best).max() < 1e-9, k


class OwnTask(FramePosition):
    """A task of the user's: its rows computed in Python (here by the built-in's own call),
    so the core calls it."""

    def compute(self, state, reference, i):
        return super().compute(state, reference, i)


class OwnKinetic(Kinetic):
    def quadratic(self, state):
        return super().quadratic(state)


class OwnPotential(Potential):
    def linear(self, state):
        return super().linear(state)


class OwnVelocity(VelocityLimit):
    def bounds(self, q, qdot_previous, dt):
        return super().bounds(q, qdot_previous, dt)


class OwnPosition(PositionLimit):
    def bounds(self, q, qdot_previous, dt):
        return super().bounds(q, qdot_previous, dt)


class Renamed(FramePosition):
    """A subclass that computes nothing of its own: the core copies it whole."""


def own_parts(exp):
    """``exp`` with each part replaced by a subclass of its own, which the core calls in
    Python (the drift-corrected QP's frame task, kinetic and potential terms, velocity and
    position limits)."""
    task = exp.tasks[0]
    kinetic, potential = exp.objective.terms
    velocity, position = exp.limits.limits
    return dataclasses.replace(
        exp, tasks=[OwnTask(task.frame, task.frame_id, task.axes, task.trajectory, task.gain,
                            task.weight)],
        objective=Objective([OwnKinetic(kinetic.wk, kinetic.metric),
                             OwnPotential(potential.wp)]),
        limits=Limits([OwnVelocity(velocity.qdot_min, velocity.qdot_max),
                       OwnPosition(position.limits, exp.robot.nv, position.gain)],
                      exp.robot.nv))


def test_parts_written_in_python_run_inside_the_compiled_loop() -> None:
    """Each part of the drift-corrected QP as a Python subclass, called from the C++ step with
    the core's state: the run is the built-in parts' run, at every step."""
    exp = shipped_experiment("drift_corrected")
    own = own_parts(exp)
    assert [loop.in_core(part) for part in (*own.tasks, *own.objective.terms,
                                                  *own.limits.limits)] == [None] * 5
    built_in, python = exp.simulate(), own.simulate()
    assert (python.status == built_in.status).all()
    assert np.abs(python.q - built_in.q).max() <= 1e-12
    assert np.abs(python.task_error - built_in.task_error).max() <= 1e-12


def test_the_account_of_terms_whose_parts_python_computes_is_the_built_ins() -> None:
    """Subclasses of the kinetic and potential terms that compute their parts in Python have
    the built-ins' values (the core's, along the recorded steps, where the loop recorded none
    of theirs); a term of your own adds its own value (damping, 1/2 d |qd|^2)."""
    exp = shipped_experiment("drift_corrected")
    built_in, python = exp.run(), own_parts(exp).run()
    np.testing.assert_allclose(python.energy.objective, built_in.energy.objective, rtol=1e-9,
                               atol=1e-12)

    class Damping(ObjectiveTerm):
        def quadratic(self, state):
            return 0.1, np.eye(state.D.shape[0])

        def value(self, steps):
            return 0.5 * 0.1 * np.einsum("ki,ki->k", steps.qdot, steps.qdot)

    damped = dataclasses.replace(exp, objective=Objective([*exp.objective.terms, Damping()]))
    rec, oracle = damped.run(), load_robot("prrr")
    kinetic, potential = exp.objective.terms
    for k in (0, 1, rec.n_steps // 2, rec.n_steps - 1):
        q, qdot = rec.q[k], rec.qdot[k]
        expected = (0.5 * kinetic.wk * qdot @ mass_matrix(oracle, q) @ qdot
                    + potential.wp * gravity(oracle, q) @ qdot + 0.05 * qdot @ qdot)
        assert rec.energy.objective[k] == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_a_part_that_computes_nothing_of_its_own_is_copied_into_the_core() -> None:
    exp = shipped_experiment("drift_corrected")
    task = exp.tasks[0]
    renamed = Renamed(task.frame, task.frame_id, task.axes, task.trajectory, task.gain,
                      task.weight)
    assert loop.in_core(renamed) == loop.in_core(task) == "task"
    assert loop.in_core(OwnTask(task.frame, task.frame_id, task.axes, task.trajectory)) is None


class WrongRows(FramePosition):
    def compute(self, state, reference, i):
        e, J_e, ff = super().compute(state, reference, i)
        return np.append(e, 0.0), J_e, ff


class NeedsPinocchio(OwnKinetic):
    def quadratic(self, state):
        return self.wk, state.data.M


def test_a_python_part_that_answers_wrongly_is_named() -> None:
    exp = shipped_experiment("drift_corrected")
    task = exp.tasks[0]
    wrong = dataclasses.replace(exp, tasks=[WrongRows(task.frame, task.frame_id, task.axes,
                                                      task.trajectory, task.gain, task.weight)])
    with pytest.raises(ValueError, match=r"^WrongRows.compute gave e of shape \(3\), the step "
                                         r"needs \(2\)$"):
        wrong.simulate()
    kinetic, potential = exp.objective.terms
    reads_data = dataclasses.replace(exp, objective=Objective([NeedsPinocchio(kinetic.wk),
                                                               potential]))
    with pytest.raises(AttributeError, match=re.escape(
            "the kinematic state has q, D, g, qdot_previous, dt, frame(frame_id), com(), "
            "com_jacobian(), nonlinear_effects(v) and set_step(qdot_previous, dt), not data "
            "(Pinocchio's model and data stay in the core)")):
        reads_data.simulate()


class OwnMethod(DriftQP):
    """A method of the user's: its answer computed in Python (here by the built-in's own
    call), so the core calls it."""

    def solve(self, problem):
        return super().solve(problem)


def test_a_method_of_your_own_runs_inside_the_compiled_loop() -> None:
    """Called from the C++ step with the step's problem: the run is the built-in method's."""
    exp = shipped_experiment("drift_corrected")
    own = dataclasses.replace(exp, method=OwnMethod(4, 2))
    assert loop.in_core(exp.method) == "method" and loop.in_core(own.method) is None
    built_in, python = exp.simulate(), own.simulate()
    assert (python.status == built_in.status).all()
    assert np.abs(python.q - built_in.q).max() <= 1e-12


def test_one_compiled_step_is_the_pipelines_step_in_a_run() -> None:
    """The step a user's loop calls, fed the run's own q and references, gives the run's
    joint velocity and status at every step."""
    exp = shipped_experiment("drift_corrected")
    rec = exp.simulate()
    core = loop.pipeline(exp.robot, exp.tasks, exp.objective, exp.limits, exp.method)
    x_des, xdot_des = exp.tasks[0].reference(rec.t)
    previous = np.zeros(4)
    for k in range(rec.n_steps):
        core.set_reference(0, x_des[k : k + 1], xdot_des[k : k + 1])
        result = core.step(rec.q[k], previous, 0.001, 0)
        assert result.status == rec.status[k]
        assert np.abs(result.qdot - rec.qdot[k]).max() < 1e-12, k
        previous = rec.qdot[k]
    assert len(core.phases) == 5 and min(core.phases) >= 0.0  # the last step's, in seconds
    assert core.nv == 4 and core.m == 2


def test_a_model_built_in_a_script_runs_and_steps_alike() -> None:
    """A pin.Model with no file behind it (Pinocchio's sample manipulator, 6 joints) crosses
    to the core as Pinocchio's archive: the run and the steps of a user's loop agree at every
    step, and the hand goes most of the way along the line."""
    robot = Robot(pin.buildSampleModelManipulator(), "a script's model")
    q0 = np.array([0.1, -0.6, 1.0, 0.3, 0.5, -0.2])
    ee = robot.frame_id("effector_body")
    start = KinematicState(robot).update(q0).frame(ee)[0].translation.copy()
    goal = start + np.array([0.05, -0.04, 0.08])
    task = FramePosition("effector_body", ee, [0, 1, 2], Line(start, goal, 0.3), gain=5.0,
                         weight=300.0)
    objective = Objective([Kinetic(1.0, "mass"), Potential(0.1)])
    limits = Limits([VelocityLimit(-robot.velocity_limit, robot.velocity_limit),
                     PositionLimit(robot.position_limits, robot.nv)], robot.nv)
    dt, n = 0.002, 200
    slow = simulate(robot, [task], objective, limits, DriftQP(6, 3, 0), q0, dt, n)
    # at the end the desired point is the goal: the hand has gone most of the way there
    assert np.linalg.norm(slow.task_error[-1]) < 0.3 * np.linalg.norm(goal - start)
    core = loop.pipeline(robot, [task], objective, limits, DriftQP(6, 3, 0))
    x_des, xdot_des = task.reference(slow.t)
    core.set_reference(0, x_des, xdot_des)
    q, previous = q0, np.zeros(6)
    for k in range(n):
        result = core.step(q, previous, dt, k)
        assert result.status == slow.status[k]
        previous = result.qdot.copy()
        q = core.integrate(q, previous, dt)
        assert np.abs(q - slow.q[k + 1]).max() < 1e-12, k
    assert np.abs(slow.q[-1] - q0).max() > 0.05  # the arm moved


@pytest.mark.parametrize("stop", ["signal", "callback"])
def test_ctrl_c_in_the_compiled_loop_keeps_the_steps_done(stop: str) -> None:
    """SIGINT delivered while the core runs (or a KeyboardInterrupt from the progress
    callback): the run ends at the core's next report with the steps done, and the finished
    steps are the uninterrupted run's."""
    exp = build(load_config(ROOT / "configs" / "drift_corrected.yaml",
                            {"trajectory.duration": 20.0})[0])

    def at_a_quarter(k: int) -> None:
        if k >= 5000:
            if stop == "signal":
                os.kill(os.getpid(), signal.SIGINT)
            else:
                raise KeyboardInterrupt

    rec = exp.simulate(at_a_quarter)
    n = rec.n_steps
    assert rec.interrupted and 5000 <= n < 20_000
    assert rec.q.shape == (n + 1, 4) and rec.status.shape == (n,) and rec.x.shape == (n + 1, 2)
    whole = exp.simulate()
    assert not whole.interrupted
    np.testing.assert_array_equal(rec.q, whole.q[: n + 1])
    np.testing.assert_array_equal(rec.task_error, whole.task_error[: n + 1])
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back
