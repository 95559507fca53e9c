"""The compiled core against the Python path, its oracle: every shipped config runs compiled
by default and gives the same statuses and q at every step; a part without a counterpart runs
on the Python path, and without a core ``ik.backend: compiled`` is refused in one line."""

from __future__ import annotations

import dataclasses
import os
import re
import signal
from importlib.metadata import version

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st
from test_methods import lexicographic_by_faces

from prrr_pin import compiled, native
from prrr_pin.config import load_config
from prrr_pin.experiment import build
from prrr_pin.limits import Limits
from prrr_pin.limits.position import PositionLimit
from prrr_pin.limits.velocity import VelocityLimit
from prrr_pin.loop import simulate
from prrr_pin.methods.analytic import Analytic
from prrr_pin.methods.bounded_qp import BoundedQP
from prrr_pin.methods.drift_qp import DriftQP
from prrr_pin.methods.prioritized import Prioritized
from prrr_pin.objective import Objective
from prrr_pin.objective.kinetic import Kinetic
from prrr_pin.objective.potential import Potential
from prrr_pin.problem import Status, StepProblem
from prrr_pin.robot import Robot
from prrr_pin.state import KinematicState
from prrr_pin.tasks.frame_position import FramePosition
from prrr_pin.trajectories.line import Line

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))


def on(config, backend: str):
    return build(load_config(config, {"ik.backend": backend})[0])


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_the_compiled_run_is_the_python_run(config) -> None:
    """Same statuses and q to 1e-9 at every step. Iteration counts too, except where steps are
    LIMITED (prioritized, the box short of the task): there proxsuite's wheel and its headers
    compiled into the core take different paths to stage 2's optimum, which each side then
    solves exactly on its face (docs/benchmarks.md)."""
    exp = on(config, "auto")
    assert exp.backend == "compiled", compiled.unsupported(exp)
    fast, slow = exp.simulate(), on(config, "python").simulate()
    assert (fast.status == slow.status).all()
    if not (fast.status == Status.LIMITED).any():
        assert (fast.iterations == slow.iterations).all()
    assert np.abs(fast.q - slow.q).max() < 1e-9
    for name in ("qdot", "qdot_min", "qdot_max", "alpha", "task_error", "x", "x_des"):
        assert np.abs(getattr(fast, name) - getattr(slow, name)).max() < 1e-8, name


#: the parts no shipped config uses, on both paths for 2 s: the torque limit's rows, the
#: posture term, the acceleration limit with another method, the exact scaling
PART_CASES = [
    ("drift_corrected", {"ik.torque_limits": True}),
    ("drift_corrected", {"ik.posture": {"weight": 0.5, "gain": 2.0}}),
    ("drift_corrected", {"ik.qddot_max": 5.0, "ik.torque_limits": True,
                         "ik.posture": {"weight": 0.5}}),
    ("bounded_qp", {"ik.torque_limits": True}),
    ("bounded_qp", {"ik.scaling": "exact"}),
    ("panda_circle", {"ik.torque_limits": True, "ik.torque_limit_scale": 0.3}),
    ("ur5_circle", {"ik.method": "prioritized", "ik.qddot_max": 2.0}),
]


@pytest.mark.parametrize(("stem", "keys"), PART_CASES, ids=lambda c: str(c))
def test_every_part_runs_compiled_as_it_runs_in_python(stem: str, keys: dict) -> None:
    settings = {**keys, "trajectory.duration": 2.0}
    fast, slow = (build(load_config(ROOT / "configs" / f"{stem}.yaml",
                                    {**settings, "ik.backend": backend})[0]).simulate()
                  for backend in ("compiled", "python"))
    assert (fast.status == slow.status).all()
    assert np.abs(fast.q - slow.q).max() < 1e-9


def test_limited_steps_of_the_compiled_run_are_the_two_stage_optimum() -> None:
    """Sampled LIMITED steps of the compiled prioritized run, rebuilt in Python at its own q:
    both stages solved on every face of the box (the least task residual the box allows, then
    the least energy at that task velocity), to 1e-9."""
    exp = on(ROOT / "configs" / "prioritized.yaml", "compiled")
    rec = exp.simulate()
    limited = np.flatnonzero(rec.status == Status.LIMITED)
    assert limited.size > 1000
    task, state = exp.tasks[0], KinematicState(exp.robot)
    for k in limited[:: limited.size // 100]:
        state.update(rec.q[k])
        e, J, ff = task.compute(state, task.reference(rec.t[k : k + 1]), 0)
        W, c = np.zeros((4, 4)), np.zeros(4)
        exp.objective.fill(state, W, c)
        lower, upper = (a.copy() for a in exp.limits.box(rec.q[k], rec.qdot[k - 1], 0.001))
        best = lexicographic_by_faces(W, c, J, ff - task.gain * e, lower, upper)
        assert np.abs(rec.qdot[k] - best).max() < 1e-9, k


def test_every_shipped_run_is_compiled_by_default() -> None:
    assert {p.stem: on(p, "auto").backend for p in CONFIGS} == {
        p.stem: "compiled" for p in CONFIGS}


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
    exp = on(ROOT / "configs" / "drift_corrected.yaml", "compiled")
    own = own_parts(exp)
    assert exp.backend == "compiled" and compiled.part_missing(
        own.robot, own.tasks, own.objective, own.limits, own.method) is None
    assert [compiled.in_core(part) for part in (*own.tasks, *own.objective.terms,
                                                  *own.limits.limits)] == [None] * 5
    built_in, python = exp.simulate(), own.simulate()
    assert (python.status == built_in.status).all()
    assert np.abs(python.q - built_in.q).max() <= 1e-12
    assert np.abs(python.task_error - built_in.task_error).max() <= 1e-12


def test_a_part_that_computes_nothing_of_its_own_is_copied_into_the_core() -> None:
    exp = on(ROOT / "configs" / "drift_corrected.yaml", "compiled")
    task = exp.tasks[0]
    renamed = Renamed(task.frame, task.frame_id, task.axes, task.trajectory, task.gain,
                      task.weight)
    assert compiled.in_core(renamed) == compiled.in_core(task) == "task"
    assert compiled.in_core(OwnTask(task.frame, task.frame_id, task.axes, task.trajectory)) is None


class WrongRows(FramePosition):
    def compute(self, state, reference, i):
        e, J_e, ff = super().compute(state, reference, i)
        return np.append(e, 0.0), J_e, ff


class NeedsPinocchio(OwnKinetic):
    def quadratic(self, state):
        return self.wk, state.data.M


def test_a_python_part_that_answers_wrongly_is_named() -> None:
    exp = on(ROOT / "configs" / "drift_corrected.yaml", "compiled")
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
            "the kinematic state has q, D, g, frame(frame_id) and nonlinear_effects(v), not data "
            "(Pinocchio's model and data stay in the core)")):
        reads_data.simulate()


class OwnMethod(DriftQP):
    """A method of the user's: the core has no counterpart."""


def test_a_method_of_your_own_runs_on_the_python_path() -> None:
    exp = on(ROOT / "configs" / "drift_corrected.yaml", "python")
    assert compiled.part_missing(exp.robot, exp.tasks, exp.objective, exp.limits,
                                 OwnMethod(4, 2)) == (
        "its method is a built-in one (OwnMethod is not)")
    assert compiled.part_missing(exp.robot, exp.tasks, exp.objective, exp.limits,
                                 exp.method) is None


def test_one_compiled_step_is_the_pipelines_step_in_a_run() -> None:
    """The step a user's loop calls, fed the run's own q and references, gives the run's
    joint velocity and status at every step."""
    exp = on(ROOT / "configs" / "drift_corrected.yaml", "compiled")
    rec = exp.simulate()
    core = compiled.pipeline(exp.robot, exp.tasks, exp.objective, exp.limits, exp.method)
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


def test_a_model_built_in_a_script_runs_compiled_as_in_python() -> None:
    """A pin.Model with no file behind it (Pinocchio's sample manipulator, 6 joints) crosses
    to the core as Pinocchio's archive: its run equals the Python path's at every step."""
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
    core = compiled.pipeline(robot, [task], objective, limits, DriftQP(6, 3, 0))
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


def test_a_core_built_for_other_releases_is_refused_in_one_line() -> None:
    """Its libraries carry no version in their names: beside other releases it would load and
    misbehave, so prrr_pin says what to reinstall instead."""
    assert native.mismatch(native.built_for()) is None
    assert native.mismatch(None) == "prrr_pin's compiled core is not built"
    assert native.mismatch({"pin": "0.0.1", "proxsuite": "0.8.0"}) == (
        f"prrr_pin's compiled core was built against pin 0.0.1, and pin {version('pin')} is "
        "installed")


def motion_dynamics(robot, q, qdot, velocity, acceleration):
    """T, U, g, tau along recorded steps by Pinocchio's calls from Python, one step at a
    time."""
    model, data = robot.model, robot.model.createData()
    n = len(qdot)
    T, U, g, tau = np.empty(n), np.empty(n), np.empty((n, model.nv)), np.empty((n, model.nv))
    for k in range(n):
        T[k] = pin.computeKineticEnergy(model, data, q[k], qdot[k])
        U[k] = pin.computePotentialEnergy(model, data)
        g[k] = pin.computeGeneralizedGravity(model, data, q[k])
        tau[k] = pin.rnea(model, data, q[k], velocity[k], acceleration[k])
    return T, U, g, tau


def poses_along(robot, q, frame_id):
    """The joints' and a frame's world poses along configurations, by Pinocchio's forward
    kinematics from Python."""
    model, data = robot.model, robot.model.createData()
    joints, frame = np.empty((len(q), model.njoints, 4, 4)), np.empty((len(q), 4, 4))
    for k, q_k in enumerate(q):
        pin.forwardKinematics(model, data, q_k)
        joints[k] = [placement.homogeneous for placement in data.oMi]
        frame[k] = pin.updateFramePlacement(model, data, frame_id).homogeneous
    return joints, frame


@pytest.mark.parametrize("stem", ["drift_corrected", "panda_circle"])
def test_the_compiled_motion_dynamics_is_pinocchios_from_python(stem: str) -> None:
    """The energy account's loop over the steps, in the core, against the same Pinocchio
    calls from Python (the Panda with its fingers locked)."""
    exp = on(ROOT / "configs" / f"{stem}.yaml", "compiled")
    rec = exp.simulate()
    dt = exp.config.trajectory.dt
    v = 0.5 * (np.vstack([np.zeros(exp.robot.nv), rec.qdot[:-1]]) + rec.qdot)
    a = np.diff(np.vstack([np.zeros(exp.robot.nv), rec.qdot]), axis=0) / dt
    fast = compiled.motion_dynamics(exp.robot)(rec.q[:-1], rec.qdot, v, a)
    slow = motion_dynamics(exp.robot, rec.q[:-1], rec.qdot, v, a)
    for got, want in zip(fast, slow, strict=True):
        assert np.abs(got - want).max() <= 1e-12 * max(1.0, np.abs(want).max())


@pytest.mark.parametrize("stem", ["drift_corrected", "panda_circle"])
def test_the_compiled_poses_are_pinocchios_from_python(stem: str) -> None:
    """The replay's forward kinematics along a run, in the core, against the same Pinocchio
    calls from Python (the Panda with its fingers locked)."""
    exp = on(ROOT / "configs" / f"{stem}.yaml", "compiled")
    q = exp.simulate().q[::7]
    fast = compiled.poses_along(exp.robot)(q, exp.marker_frame)
    slow = poses_along(exp.robot, q, exp.marker_frame)
    for got, want in zip(fast, slow, strict=True):
        assert got.shape == want.shape and np.abs(got - want).max() <= 1e-12


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
@pytest.mark.parametrize("make", [Analytic, BoundedQP, DriftQP, Prioritized],
                         ids=lambda m: m.name)
def test_each_compiled_method_answers_as_the_python_one(make, seed: int) -> None:
    """A run of random problems (a box tight enough to bind, now and then too tight for the
    task) to the compiled method (CompiledMethod, the Method protocol) and to the Python one:
    the same statuses, and the same joint velocities to 1e-9 (SCALED and LIMITED steps
    included: their optima lie on a face of the box, where each path solves them exactly)."""
    rng = np.random.default_rng(seed)
    slow, fast = make(4, 2), compiled.CompiledMethod(make(4, 2))
    R = rng.standard_normal((4, 4))
    W, J = R @ R.T + 0.5 * np.eye(4), rng.standard_normal((2, 4))
    for _ in range(6):
        problem = StepProblem(4, 2)
        problem.W[:] = W + 0.05 * np.diag(rng.random(4))
        problem.c[:], problem.J[:] = rng.standard_normal(4), J + 0.05 * rng.standard_normal((2, 4))
        problem.v[:] = rng.standard_normal(2) * rng.choice([0.3, 3.0])
        width = rng.uniform(0.2, 2.0, 4)
        problem.lower, problem.upper = -width, width
        problem.set_weights(np.full(2, 300.0))
        want = slow.solve(problem)
        want_qdot, want_status = want.qdot.copy(), want.status
        got = fast.solve(problem)
        assert got.status == want_status
        assert np.abs(got.qdot - want_qdot).max() < 1e-9 * max(1.0, np.abs(want_qdot).max())


@pytest.mark.parametrize("stop", ["signal", "callback"])
def test_ctrl_c_in_the_compiled_loop_keeps_the_steps_done(stop: str) -> None:
    """SIGINT delivered while the core runs (or a KeyboardInterrupt from the progress
    callback): the run ends at the core's next report with the steps done, as on the Python
    path, and the finished steps are the uninterrupted run's."""
    exp = build(load_config(ROOT / "configs" / "drift_corrected.yaml",
                            {"trajectory.duration": 20.0})[0])
    assert exp.backend == "compiled"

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
