"""The benchmark of docs/benchmarks.md, ``python benchmarks/bench.py`` or, from a checkout,
``prrr-pin bench`` (pin-pink, the peer, comes with the bench extra): the per-step cost of every
method against pink and the bare library floor, and how it scales with run length and degrees
of freedom.

Every number is a median over steps (and p95), then the median over repetitions, in
microseconds of wall time on this machine. A repetition is the whole table, so that a burst of
load on the machine spoils one sample of each row it meets rather than every sample of a row.
The problems are the shipped configs (``configs/drift_corrected.yaml``, ``ur5_circle.yaml``,
``panda_circle.yaml``) with the method swapped; pink (``pin-pink``, optional) solves the
closest equivalent problem: a frame task on the same rows, the robot's velocity and
configuration limits, proxsuite's QP through qpsolvers.
The floor is the same run's Pinocchio calls and proxsuite update-and-solve with no prrr_pin
code between them; ``floor_no_box`` the same with one LAPACK Cholesky solve in place of
proxsuite, the bare cost of a step where no bound is active (prrr_pin then skips proxsuite).
The energy account that every run makes after its loop is timed on its own, and against the
loop and the whole command of each shipped config. The collision rows are ``panda_box.yaml``
(the Panda, its SRDF's self pairs and three obstacles) with its limit, without its broadphase
and without the limit, against pink's SelfCollisionBarrier on the same bodies and pairs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import platform
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import proxsuite
from scipy.linalg import lapack

from prrr_pin import pipeline
from prrr_pin.config import ExperimentConfig, load_config, parse_config
from prrr_pin.experiment import Experiment, build
from prrr_pin.native import core
from prrr_pin.step.energy import account
from prrr_pin.step.limits.collision import clearance
from prrr_pin.step.objective import defines
from prrr_pin.step.problem import StepProblem
from prrr_pin.step.recording import PHASES, Recording
from prrr_pin.step.state import KinematicState
from prrr_pin.step.tasks import task_blocks
from prrr_pin.step.tasks.frame_orientation import FrameOrientation
from prrr_pin.step.tasks.frame_position import FramePosition

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
ROBOTS = {"prrr": "drift_corrected.yaml", "ur5": "ur5_circle.yaml", "panda": "panda_circle.yaml"}
METHODS = ("analytic", "qp", "drift_qp", "prioritized")
#: the PRRR's limits beyond the velocity and position ones, timed per QP method
#: the limits after the velocity and position limits, by the name of their row
BOX = [{"type": "velocity"}, {"type": "position"}]
ACCELERATION, TORQUE = {"type": "acceleration", "qddot_max": 5.0}, {"type": "torque"}
LIMIT_SETS = {"box": BOX, "acceleration": [*BOX, ACCELERATION], "torque": [*BOX, TORQUE],
              "both": [*BOX, ACCELERATION, TORQUE]}
PINK_SOLVERS = {"proxqp": "pink", "daqp": "pink/daqp"}  #: pink's QP solvers and their rows
ABSENT = "(pin-pink or daqp not installed: pip install -e '.[bench]')"  #: a peer's row without it
#: the targets (PRRR drift_qp): its step [us]; one step called from Python [us]; at most this
#: many times the floor (bare Pinocchio and proxsuite); how many times faster than pink with
#: proxqp and with daqp, and than pink on the UR5 and the Panda
TARGET_STEP_US, TARGET_CALL_US, TARGET_FLOOR_RATIO = 6.0, 10.0, 3.0
TARGET_PINK, TARGET_DAQP, TARGET_PINK_ARMS = 15.0, 10.0, 10.0


def configured(robot: str, method: str, n_steps: int, limits: list[dict] | None = None
               ) -> ExperimentConfig:
    """The shipped config of ``robot`` with ``method`` (with its default options),
    ``n_steps`` steps and ``limits`` (default: the config's)."""
    config, _ = load_config(CONFIGS / ROBOTS[robot])
    data = config.model_dump()
    data["ik"] = {key: data["ik"][key] for key in ("K", "wt")} | {"method": method}
    data["trajectory"]["duration"] = n_steps * config.trajectory.dt
    if limits is not None:
        data["limits"] = limits
    return parse_config(data, ROBOTS[robot])


def first(exp: Experiment, kind: type) -> Any:
    """The experiment's first task of a built-in ``kind`` (the peers are given the same), or
    None."""
    return next((task for task in exp.tasks if isinstance(task, kind)), None)


def _summary(per_step: np.ndarray, phases: np.ndarray | None = None) -> dict[str, Any]:
    """Median and p95 of (N,) step times [s] -> [us]; medians of (N, k) phase times."""
    out = {"median_us": float(np.median(per_step) * 1e6), "p95_us": float(np.percentile(
        per_step, 95) * 1e6)}
    if phases is not None:
        out["phases_us"] = [float(v) for v in np.median(phases, axis=0) * 1e6]
    return out


def _median_of(reps: list[dict[str, Any]]) -> dict[str, Any]:
    """The repetition with the median step time (its p95 and phases with it)."""
    return sorted(reps, key=lambda r: r["median_us"])[len(reps) // 2]


def _medians(samples: dict[Any, list[dict[str, Any] | None]]) -> dict[Any, dict | None]:
    """Per key, the median repetition (None where a sample is None: pink absent), with the
    largest joint-velocity difference over all repetitions where there is one."""
    out: dict[Any, dict | None] = {}
    for key, reps in samples.items():
        if any(r is None for r in reps):
            out[key] = None
            continue
        out[key] = dict(_median_of(reps))  # type: ignore[arg-type]
        if "max_qdot_difference" in out[key]:
            out[key]["max_qdot_difference"] = max(r["max_qdot_difference"] for r in reps)
    return out


def active_box_share(rec: Recording, tol: float = 1e-6) -> float:
    """The share of steps whose joint velocity lies on a side of its box (or past it: the
    analytic method ignores the box)."""
    on_a_side = (rec.qdot <= rec.qdot_min + tol) | (rec.qdot >= rec.qdot_max - tol)
    return float(np.mean(on_a_side.any(axis=1)))


def time_method(robot: str, method: str, n_steps: int) -> tuple[dict, Experiment, Recording]:
    """One run of prrr_pin's step loop, and the energy account that follows it [us per step];
    also returns its experiment and recording."""
    exp = build(configured(robot, method, n_steps))
    rec = exp.simulate()
    timed = _summary(rec.step_time.sum(axis=1), rec.step_time)
    start = time.perf_counter()
    rec.energy = account(exp.robot, rec, exp.objective, exp.config.trajectory.dt)
    account_us = (time.perf_counter() - start) / rec.n_steps * 1e6
    return timed | {"active_box_share": active_box_share(rec), "account_us": account_us}, exp, rec


def time_pink(exp: Experiment, n_steps: int, solver: str) -> dict[str, Any] | None:
    """One run of pink on the same robot, start and path, its QP solved by ``solver`` (through
    qpsolvers); None when pin-pink or the solver is absent."""
    try:
        import pink
        import qpsolvers
        from pink.tasks import FrameTask
    except ImportError:
        return None
    if solver not in qpsolvers.available_solvers:
        return None
    path, dt = first(exp, FramePosition), exp.config.trajectory.dt
    assert path is not None, "the benchmark's configs have a frame-position task"
    model, frame, rows = exp.robot.model, path.frame, path.axes
    position_cost = [1.0 if i in rows else 0.0 for i in range(3)]
    t = np.arange(n_steps + 1) * dt
    x_des, _ = path.reference(t)
    turn = first(exp, FrameOrientation)
    R_des = None if turn is None else turn.reference(t)[0]
    q = exp.q0.copy()
    configuration = pink.Configuration(model, model.createData(), q)
    task = FrameTask(frame, position_cost, 0.0 if turn is None else 1.0)
    target = configuration.get_transform_frame_to_world(frame).copy()
    per_step, phases = np.empty(n_steps), np.empty((n_steps, 3))
    for k in range(n_steps):
        start = time.perf_counter()
        configuration.update(q)
        updated = time.perf_counter()
        target.translation[rows] = x_des[k + 1]  # pink reaches its target in one step
        if R_des is not None:
            target.rotation = R_des[k + 1]
        task.set_target(target)
        v = pink.solve_ik(configuration, [task], dt, solver=solver, damping=1e-12)
        solved = time.perf_counter()
        q = pin.integrate(model, q, v * dt)
        done = time.perf_counter()
        per_step[k] = done - start
        phases[k] = (updated - start, solved - updated, done - solved)
    return _summary(per_step, phases)


def time_compiled_step(exp: Experiment, rec: Recording) -> dict[str, Any]:
    """The compiled core's step called once per step from a Python loop, as a user's own loop
    calls it (:func:`prrr_pin.pipeline`), along the recorded run: the call alone [us],
    the references set beforehand, q integrated by the core in between."""
    core = pipeline(exp.robot, exp.tasks, exp.objective, exp.limits, exp.method)
    for i, task in enumerate(exp.tasks):
        core.set_reference(i, *(np.ascontiguousarray(a).reshape(rec.t.size, -1)
                                for a in task.reference(rec.t)))
    dt, q, previous = exp.config.trajectory.dt, rec.q[0].copy(), np.zeros(exp.robot.nv)
    per_step, clock = np.empty(rec.n_steps), time.perf_counter
    for k in range(rec.n_steps):
        start = clock()
        result = core.step(q, previous, dt, k)
        per_step[k] = clock() - start
        previous = result.qdot.copy()
        q = core.integrate(q, previous, dt)
    return _summary(per_step) | {"max_q_difference": float(np.abs(q - rec.q[-1]).max())}


class PythonFramePosition(FramePosition):
    """The frame task as a user's own Python task: its ``compute`` is Python's (the built-in's
    call, from Python), so the core calls it from each step."""

    def compute(self, state: Any, reference: Any, i: int) -> Any:
        return super().compute(state, reference, i)


def time_python_task(exp: Experiment) -> dict[str, Any]:
    """The compiled run with its frame task written in Python (the other parts built in): what
    a task of your own costs inside the compiled loop [us per step]."""
    task = exp.tasks[0]
    own = PythonFramePosition(task.frame, task.frame_id, task.axes, task.trajectory, task.gain,
                              task.weight)
    rec = dataclasses.replace(exp, tasks=[own, *exp.tasks[1:]]).simulate()
    return _summary(rec.step_time.sum(axis=1), rec.step_time)


def floor_problems(exp: Experiment, rec: Recording) -> list[tuple[np.ndarray, ...]]:
    """The drift QP of every recorded step, (H, g, lower, upper): the tasks' rows and the
    objective from prrr_pin's parts, H and g assembled here in numpy."""
    wt, state = exp.config.ik.wt, KinematicState(exp.robot)
    rows = [block for _, block in task_blocks(exp.tasks)]
    problem = StepProblem(exp.robot.nv, rows[-1].stop)
    problems = []
    for k in range(rec.n_steps):
        state.update(rec.q[k])
        for task, r in zip(exp.tasks, rows, strict=True):
            e, problem.J[r], ff = task.compute(state, task.reference(rec.t[k : k + 1]), 0)
            problem.v[r] = ff - task.gain * e
        W = sum(s * A for term in exp.objective.terms if defines(term, "quadratic")
                for s, A in [term.quadratic(state)])
        c = sum(r * b for term in exp.objective.terms if defines(term, "linear")
                for r, b in [term.linear(state)])
        J, v = problem.J, problem.v
        H = W + wt * J.T @ J
        g = c - wt * J.T @ v
        problems.append((H, g, rec.qdot_min[k].copy(), rec.qdot_max[k].copy()))
    return problems


def time_floor(exp: Experiment, rec: Recording) -> dict[str, dict[str, Any]]:
    """One replay of the recorded drift_qp run with bare Pinocchio (terms, integrate) and bare
    proxsuite (update, solve), with the largest difference to prrr_pin's joint velocities:
    ``floor``; the same with LAPACK's Cholesky solve of H qd = -g in place of proxsuite:
    ``floor_no_box``."""
    model, data = exp.robot.model, exp.robot.model.createData()
    frame_id = exp.marker_frame
    problems = floor_problems(exp, rec)
    n, nv, dt = rec.n_steps, exp.robot.nv, exp.config.trajectory.dt
    turn = first(exp, FrameOrientation)
    R_des = None if turn is None else turn.reference(rec.t)[0]
    qp = proxsuite.proxqp.dense.QP(nv, 0, 0, True)
    for setting, value in core.QP_SETTINGS.items():  # the same settings as drift_qp's
        setattr(qp.settings, setting, value)
    H, g, lower, upper = problems[0]
    qp.init(H, g, None, None, None, None, None, lower, upper)
    qp.solve()
    qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
    phases, qdot = np.empty((n, 4)), np.empty((n, nv))
    for k in range(n):
        q = rec.q[k]
        start = time.perf_counter()
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, frame_id)
        pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
        pin.crba(model, data, q)
        pin.computeGeneralizedGravity(model, data, q)
        if R_des is not None:  # a pose task's error and its Jacobian
            R_err = R_des[k].T @ data.oMf[frame_id].rotation
            pin.Jlog3(R_err)
            pin.log3(R_err)
        terms = time.perf_counter()
        H, g, lower, upper = problems[k]
        lapack.dposv(H, g)
        unbounded = time.perf_counter()
        qp.update(H=H, g=g, l_box=lower, u_box=upper)
        qp.solve()
        solved = time.perf_counter()
        pin.integrate(model, q, rec.qdot[k] * dt)
        done = time.perf_counter()
        phases[k] = (terms - start, unbounded - terms, solved - unbounded, done - solved)
        qdot[k] = qp.results.x
    with_qp, without = phases[:, [0, 2, 3]], phases[:, [0, 1, 3]]
    return {"floor": _summary(with_qp.sum(axis=1), with_qp)
            | {"max_qdot_difference": float(np.max(np.abs(qdot - rec.qdot)))},
            "floor_no_box": _summary(without.sum(axis=1), without)}


# -- collision -------------------------------------------------------------------------------
COLLISION = "panda_box.yaml"  #: the Panda among three obstacles, its SRDF's self pairs
#: the collision row's target: its step [us] at most, and how many times faster than pink
TARGET_COLLISION_US, TARGET_COLLISION_PINK = 20.0, 10.0


def collision_config(n_steps: int, limit: bool = True) -> ExperimentConfig:
    """panda_box.yaml over ``n_steps`` steps, with its collision limit or without it."""
    config, _ = load_config(CONFIGS / COLLISION)
    data = config.model_dump()
    data["trajectory"]["duration"] = n_steps * config.trajectory.dt
    if not limit:
        data["limits"] = [entry for entry in data["limits"] if entry["type"] != "collision"]
    return parse_config(data, COLLISION)


def time_collision(n_steps: int) -> dict[str, dict[str, Any]]:
    """panda_box.yaml's run with its collision limit (``collision``), with the limit's
    broadphase off (``no broadphase``), and without the limit (``no limit``), each with the
    pairs and the most rows with a bound in a step."""
    out = {}
    for name, limit, broadphase in (("collision", True, True), ("no broadphase", True, False),
                                    ("no limit", False, True)):
        exp = build(collision_config(n_steps, limit))
        if exp.collision is not None:
            exp.collision.broadphase = broadphase
        rec = exp.simulate()
        out[name] = _summary(rec.step_time.sum(axis=1), rec.step_time)
        if exp.collision is not None:
            near = clearance(exp.collision, exp.robot, rec.q)
            out[name] |= {"pairs": len(exp.collision.pairs),
                          "active_rows_max": int(near.active_rows.max()),
                          "least_distance": float(near.least_distance.min())}
    return out


def pink_geometry(exp: Experiment) -> pin.GeometryModel:
    """The collision limit's bodies (the robot's hulls and the obstacles, as coal shapes) and
    its pairs, as Pinocchio's geometry model: what pink's SelfCollisionBarrier reads."""
    import coal

    def shape(kind: str, p: np.ndarray) -> Any:
        if kind == "convex":
            points = coal.StdVec_Vec3s()
            for vertex in p.reshape(-1, 3):
                points.append(vertex)
            return coal.ConvexBase.convexHull(points, False, "")
        made = {"sphere": coal.Sphere, "box": coal.Box, "capsule": coal.Capsule,
                "cylinder": coal.Cylinder}
        return (coal.Halfspace(p[:3], p[3]) if kind == "halfspace" else made[kind](*p))

    limit, geometry = exp.collision, pin.GeometryModel()
    for body in limit.bodies:
        geometry.addGeometryObject(pin.GeometryObject(
            body.name, body.joint, pin.SE3(body.placement), shape(body.kind, body.parameters)))
    for a, b in limit.pairs:
        geometry.addCollisionPair(pin.CollisionPair(a, b))
    return geometry


def time_pink_collision(exp: Experiment, n_steps: int, solver: str) -> dict[str, Any] | None:
    """pink on panda_box.yaml's robot, start and pose path, its SelfCollisionBarrier on the
    same bodies and pairs (d_min the limit's safety distance), its QP solved by ``solver``;
    None when pin-pink or the solver is absent; where its QP finds no answer, the step it
    stopped at."""
    try:
        import pink
        import qpsolvers
        from pink.barriers import SelfCollisionBarrier
        from pink.exceptions import NoSolutionFound
        from pink.tasks import FrameTask
    except ImportError:
        return None
    if solver not in qpsolvers.available_solvers:
        return None
    path, turn = first(exp, FramePosition), first(exp, FrameOrientation)
    model, dt, limit = exp.robot.model, exp.config.trajectory.dt, exp.collision
    t = np.arange(n_steps + 1) * dt
    x_des, R_des = path.reference(t)[0], turn.reference(t)[0]
    geometry = pink_geometry(exp)
    q = exp.q0.copy()
    configuration = pink.Configuration(model, model.createData(), q, collision_model=geometry,
                                       collision_data=geometry.createData())
    task = FrameTask(path.frame, 1.0, 1.0)
    barrier = SelfCollisionBarrier(n_collision_pairs=len(limit.pairs), d_min=limit.safety)
    target = configuration.get_transform_frame_to_world(path.frame).copy()
    per_step, least = np.empty(n_steps), np.inf
    for k in range(n_steps):
        start = time.perf_counter()
        configuration.update(q)
        target.translation[:] = x_des[k + 1]
        target.rotation = R_des[k + 1]
        task.set_target(target)
        try:
            v = pink.solve_ik(configuration, [task], dt, solver=solver, barriers=[barrier],
                              damping=1e-12)
        except NoSolutionFound:
            done = _summary(per_step[:k]) if k else {"median_us": np.nan, "p95_us": np.nan}
            return done | {"stopped_at": k}
        q = pin.integrate(model, q, v * dt)
        per_step[k] = time.perf_counter() - start
        least = min(least, min(r.min_distance for r in configuration.collision_data
                               .distanceResults))
    return _summary(per_step) | {"least_distance": least}


# -- scaling ---------------------------------------------------------------------------------
# -- whole body -----------------------------------------------------------------------------
#: the whole-body runs: Solo12's squat on four point feet, Talos's sway on two flat ones
WHOLE_BODY = {"solo12": "solo12_squat.yaml", "talos": "talos_sway.yaml"}
TARGET_WHOLE_BODY_PINK = 10.0  #: how many times faster than pink a whole-body step should be
FOOT_COST = 1e3  #: pink's cost on a held point foot's position, against 1 on its other tasks


def whole_body_config(robot: str, n_steps: int) -> ExperimentConfig:
    """The robot's whole-body config over ``n_steps`` steps."""
    config, _ = load_config(CONFIGS / WHOLE_BODY[robot])
    data = config.model_dump()
    data["trajectory"]["duration"] = n_steps * config.trajectory.dt
    return parse_config(data, WHOLE_BODY[robot])


def time_whole_body(robot: str, n_steps: int) -> dict[str, dict[str, Any]]:
    """The run's compiled step, and its floor: Pinocchio's terms alone for the same q (joint
    Jacobians, CRBA, gravity, the centre of mass's Jacobian, the frame Jacobians of its tasks
    and held frames), no QP."""
    exp = build(whole_body_config(robot, n_steps))
    rec = exp.simulate()
    model, data = exp.robot.model, exp.robot.model.createData()
    frames = [task.frame_id for task in exp.tasks if hasattr(task, "frame_id")]
    frames += [exp.robot.frame_id(name) for name in exp.contacts.names]
    per_step = np.empty(rec.n_steps)
    for k in range(rec.n_steps):
        start = time.perf_counter()
        pin.computeJointJacobians(model, data, rec.q[k])
        pin.crba(model, data, rec.q[k])
        pin.computeGeneralizedGravity(model, data, rec.q[k])
        pin.jacobianCenterOfMass(model, data, rec.q[k], False)
        for frame in frames:
            pin.updateFramePlacement(model, data, frame)
            pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        per_step[k] = time.perf_counter() - start
    return {"drift_qp": _summary(rec.step_time.sum(axis=1), rec.step_time),
            "floor": _summary(per_step)}


def time_pink_whole_body(exp: Experiment, n_steps: int, solver: str) -> dict[str, Any] | None:
    """pink on a whole-body run's robot, start and tasks: its ComTask on the centre of mass's
    reference, FrameTasks on the base's start orientation and on each frame-position task's
    path, and the held frames: flat feet as pink's equality constraints (FrameTasks on their
    start poses, which hold all six rows of a frame), point feet as FrameTasks on their start
    positions at a cost FOOT_COST times the others' (six rows would over-constrain them); its
    QP solved by ``solver``. With the most a held frame drifted and the centre of mass's
    largest error [m]. None when pin-pink or the solver is absent."""
    try:
        import pink
        import qpsolvers
        from pink.tasks import ComTask, FrameTask
    except ImportError:
        return None
    if solver not in qpsolvers.available_solvers:
        return None
    model, dt = exp.robot.model, exp.config.trajectory.dt
    t = np.arange(n_steps + 1) * dt
    com_des = exp.tasks[0].reference(t)[0]
    q = exp.q0.copy()
    configuration = pink.Configuration(model, model.createData(), q)
    com = ComTask(1.0)
    turns = [FrameTask(exp.robot.model.frames[task.frame_id].name, 0.0, 1.0)
             for task in exp.tasks if isinstance(task, FrameOrientation)]
    paths = [(FrameTask(task.frame, 1.0, 0.0), task.reference(t)[0]) for task in exp.tasks
             if isinstance(task, FramePosition)]
    flat = exp.contacts.orientation
    feet = [FrameTask(name, 1.0 if flat else FOOT_COST, 1.0 if flat else 0.0)
            for name in exp.contacts.names]
    for task in [*turns, *feet, *(path for path, _ in paths)]:
        task.set_target_from_configuration(configuration)
    held = [configuration.get_transform_frame_to_world(f.frame).translation.copy() for f in feet]
    tasks = [com, *turns, *(path for path, _ in paths), *([] if flat else feet)]
    per_step, drift, error = np.empty(n_steps), 0.0, 0.0
    # pink's own check would stop a run whose joint sits 1e-6 past a limit (Talos starts on
    # one, and pink's position limit lets it through by that much), and it logs each one
    logging.disable(logging.WARNING)
    for k in range(n_steps):
        start = time.perf_counter()
        configuration.update(q)
        com.set_target(com_des[k + 1])  # pink reaches its target in one step
        for path, x_des in paths:
            target = path.transform_target_to_world.copy()
            target.translation = x_des[k + 1]
            path.set_target(target)
        v = pink.solve_ik(configuration, tasks, dt, solver=solver, damping=1e-12,
                          constraints=feet if flat else None, safety_break=False)
        q = pin.integrate(model, q, v * dt)
        per_step[k] = time.perf_counter() - start
        configuration.update(q)
        drift = max(drift, *(float(np.abs(configuration.get_transform_frame_to_world(
            f.frame).translation - x).max()) for f, x in zip(feet, held, strict=True)))
        error = max(error, float(np.abs(pin.centerOfMass(model, configuration.data, q)
                                        - com_des[k + 1]).max()))
    logging.disable(logging.NOTSET)
    return _summary(per_step) | {"foot_drift_max": drift, "com_error_max": error}


def whole_body_table(report: dict[str, dict[str, dict[str, Any] | None]]) -> list[str]:
    lines = []
    for robot, rows in report.items():
        lines += ["", f"{robot} ({WHOLE_BODY[robot]}): centre of mass and base orientation on "
                  "held feet (hard rows) [us per step]"]
        for name, r in rows.items():
            if r is None:
                lines.append(f"{name:<14} {ABSENT}")
                continue
            what = {"drift_qp": "the compiled step", "floor": "Pinocchio's terms alone (no QP)"
                    }.get(name, "pink, the same tasks")
            more = (f"; feet drift {r['foot_drift_max']:.1e} m, CoM error "
                    f"{r['com_error_max']:.1e} m" if "foot_drift_max" in r else "")
            lines.append(f"{name:<14} {r['median_us']:>8.1f} {r['p95_us']:>8.1f}   {what}{more}")
        ours = rows["drift_qp"]
        for peer in PINK_SOLVERS.values():
            if rows.get(peer) is not None:
                ratio = rows[peer]["median_us"] / ours["median_us"]
                met = "met" if ratio >= TARGET_WHOLE_BODY_PINK else "missed"
                lines.append(f"  >= {TARGET_WHOLE_BODY_PINK:g}x faster than {peer}: {ratio:.1f} x "
                             f"({met})")
    return lines


def _memory_mb(field: str) -> float:
    """VmRSS (resident now) or VmHWM (peak since the last reset) of this process [MB]."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1e3  # kB
    raise RuntimeError(f"no {field} in /proc/self/status")


def length_child(n_steps: int) -> dict[str, Any]:
    """One drift_qp run of ``n_steps`` on the PRRR: per-step time and memory, in a child
    process whose peak-memory mark is reset just before the run (Linux clear_refs)."""
    exp = build(configured("prrr", "drift_qp", n_steps))
    Path("/proc/self/clear_refs").write_text("5")  # 5: reset the peak resident set size
    before = _memory_mb("VmRSS")
    rec = exp.run()
    peak = _memory_mb("VmHWM")
    arrays = sum(a.nbytes for a in vars(rec).values() if isinstance(a, np.ndarray))
    arrays += sum(a.nbytes for a in vars(rec.energy).values())
    return {"steps": n_steps, **_summary(rec.step_time.sum(axis=1)),
            "rss_before_mb": before,
            "peak_rss_mb": peak, "arrays_mb": arrays / 1e6}


def time_lengths(lengths: list[int]) -> list[dict[str, Any]]:
    rows = []
    for n in lengths:
        out = subprocess.run(
            [sys.executable, __file__, "--length-child", str(n)],
            capture_output=True, text=True, check=True,
        ).stdout
        rows.append(json.loads(out))
    return rows


def chain_urdf(n_dof: int) -> str:
    """A planar chain like the PRRR: a carriage on x, then n_dof - 1 links about -y
    (0.5 m, 1 kg, 5 cm bars), velocity limits 0.5 m/s and 1 rad/s."""
    def inertial(mass: float, length: float) -> str:
        side, ixx = 0.05, mass * 0.05**2 / 6
        iyy = mass * (length**2 + side**2) / 12
        return (f'<inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
                f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{iyy}" ixy="0" ixz="0" iyz="0"/>'
                "</inertial>")

    parts = ['<robot name="chain"><link name="world"/><link name="l0">', inertial(2.0, 0.0),
             "</link>", '<joint name="j0" type="prismatic"><parent link="world"/>'
             '<child link="l0"/><axis xyz="1 0 0"/>'
             '<limit lower="-3" upper="3" velocity="0.5" effort="100"/></joint>']
    for i in range(1, n_dof):
        origin = 0.0 if i == 1 else 0.5
        parts += [f'<link name="l{i}">', inertial(1.0, 0.5), "</link>",
                  f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
                  f'<child link="l{i}"/><origin xyz="{origin} 0 0"/><axis xyz="0 -1 0"/>'
                  '<limit lower="-3" upper="3" velocity="1" effort="100"/></joint>']
    parts += ['<link name="ee"/><joint name="ee_joint" type="fixed">'
              f'<parent link="l{n_dof - 1}"/><child link="ee"/><origin xyz="0.5 0 0"/></joint>',
              "</robot>"]
    return "".join(parts)


#: the chains' boxes: their URDF limits (0.5 m/s, 1 rad/s), which the circle seldom reaches,
#: and 0.1 m/s or rad/s on every joint, which it always does (proxsuite solves every step)
CHAIN_BOXES = {"slack": None, "tight": 0.1}


def time_dofs(dofs: list[int], n_steps: int, reps: int) -> list[dict[str, Any]]:
    """drift_qp on chains of ``dofs`` joints following a 0.3 m circle, each with a slack and
    a tight velocity box; no potential term (wp = 0: with it the last link swings down at its
    speed limit, and even the slack box is always active)."""
    configs, samples, shares = {}, defaultdict(list), {}
    with tempfile.TemporaryDirectory() as folder:
        for n in dofs:
            urdf = Path(folder) / f"chain{n}.urdf"
            urdf.write_text(chain_urdf(n))
            q0 = [0.0] + [0.6] + [-0.5] * (n - 2)
            for box, limit in CHAIN_BOXES.items():
                velocity: dict[str, Any] = {"type": "velocity"}
                if limit is not None:
                    velocity |= {"qdot_min": [-limit] * n, "qdot_max": [limit] * n}
                configs[n, box] = parse_config({
                    "robot": {"urdf": str(urdf), "task_axes": ["x", "z"], "q0": q0},
                    "ik": {"method": "drift_qp", "K": 10.0},
                    "limits": [velocity, {"type": "position"}],
                    "trajectory": {"type": "circle", "radius": 0.3, "dt": 0.001,
                                   "duration": n_steps * 0.001},
                }, str(urdf))
        for _ in range(reps):
            for key, config in configs.items():
                rec = build(config).run()
                samples[key].append(_summary(rec.step_time.sum(axis=1), rec.step_time))
                shares[key] = active_box_share(rec)
    return [{"dof": n, "box": box, "active_box_share": shares[n, box]} | row
            for (n, box), row in _medians(samples).items()]


def time_limits(n_steps: int, reps: int) -> dict[str, dict[str, Any]]:
    """The PRRR's QP methods with each set of LIMIT_SETS (drift_corrected.yaml otherwise)."""
    samples: dict[tuple[str, str], list[dict[str, Any] | None]] = defaultdict(list)
    for _ in range(reps):
        for method in ("qp", "drift_qp", "prioritized"):
            for name, limits in LIMIT_SETS.items():
                rec = build(configured("prrr", method, n_steps, limits)).simulate()
                samples[method, name].append(_summary(rec.step_time.sum(axis=1)))
    out: dict[str, dict[str, Any]] = {}
    for (method, name), row in _medians(samples).items():
        out.setdefault(method, {})[name] = row
    return out


def time_shipped(names: list[str], reps: int) -> list[dict[str, Any]]:
    """Shipped configs as they ship: the step loop and the energy account after it [s], in
    process (medians of ``reps`` runs), and the whole ``prrr-pin run`` command once [s], in a
    fresh interpreter (imports, model, loop, account, files, plots, replay)."""
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for name in names:
            path = CONFIGS / f"{name}.yaml"
            loops, accounts = [], []
            for _ in range(reps):
                exp = build(load_config(path)[0])
                start = time.perf_counter()
                rec = exp.simulate()
                loops.append(time.perf_counter() - start)
                start = time.perf_counter()
                account(exp.robot, rec, exp.objective, exp.config.trajectory.dt)
                accounts.append(time.perf_counter() - start)
            start = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "prrr_pin.app.cli", "run", str(path), "--quiet",
                 "--out", str(Path(folder) / name)],
                capture_output=True, check=True,
            )
            rows.append({"config": name, "steps": rec.n_steps, "loop_s": float(np.median(loops)),
                         "account_s": float(np.median(accounts)),
                         "command_s": time.perf_counter() - start})
    return rows


# -- the report --------------------------------------------------------------------------------
def cpu_name() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def run(
    n_steps: int, reps: int, lengths: list[int], dofs: list[int], shipped: list[str]
) -> dict[str, Any]:
    report: dict[str, Any] = {
        "machine": {"cpu": cpu_name(), "python": platform.python_version(),
                    "pinocchio": pin.__version__, "proxsuite": proxsuite.__version__},
        "steps": n_steps, "repetitions": reps, "phases": list(PHASES), "robots": {},
    }
    samples: dict[tuple[str, str], list[dict[str, Any] | None]] = defaultdict(list)
    collisions: dict[str, list[dict[str, Any] | None]] = defaultdict(list)
    whole_body: dict[tuple[str, str], list[dict[str, Any] | None]] = defaultdict(list)
    for _ in range(reps):
        for robot in ROBOTS:
            for method in METHODS:
                timed, exp, rec = time_method(robot, method, n_steps)
                samples[robot, method].append(timed)
                if method == "drift_qp":
                    samples[robot, "drift_qp step"].append(time_compiled_step(exp, rec))
                    samples[robot, "drift_qp+py"].append(time_python_task(exp))
                    drift = exp, rec
            exp, rec = drift  # the peers and the floor: drift_qp's problem
            for solver in PINK_SOLVERS:
                samples[robot, PINK_SOLVERS[solver]].append(time_pink(exp, n_steps, solver))
            for name, timed in time_floor(exp, rec).items():
                samples[robot, name].append(timed)
        for name, timed in time_collision(n_steps).items():
            collisions[name].append(timed)
        exp = build(collision_config(n_steps))
        for solver in PINK_SOLVERS:
            collisions[PINK_SOLVERS[solver]].append(time_pink_collision(exp, n_steps, solver))
        for robot in WHOLE_BODY:
            for name, timed in time_whole_body(robot, n_steps).items():
                whole_body[robot, name].append(timed)
            exp = build(whole_body_config(robot, n_steps))
            for solver in PINK_SOLVERS:
                whole_body[robot, PINK_SOLVERS[solver]].append(
                    time_pink_whole_body(exp, n_steps, solver))
    for (robot, name), row in _medians(samples).items():
        report["robots"].setdefault(robot, {})[name] = row
    report["collision"] = _medians(collisions)
    report["whole_body"] = {}
    for (robot, name), row in _medians(whole_body).items():
        report["whole_body"].setdefault(robot, {})[name] = row
    report["limits"] = time_limits(n_steps, reps)
    report["lengths"] = time_lengths(lengths)
    report["dofs"] = time_dofs(dofs, n_steps, reps)
    report["shipped"] = time_shipped(shipped, reps)
    return report


def table(report: dict[str, Any]) -> str:
    lines = [f"CPU: {report['machine']['cpu']}; Python {report['machine']['python']}, "
             f"pinocchio {report['machine']['pinocchio']}, proxsuite "
             f"{report['machine']['proxsuite']}; {report['steps']} steps, median of "
             f"{report['repetitions']} runs", "",
             f"{'robot':<6} {'method':<12} {'median':>8} {'p95':>8}   phases [us]: "
             + " / ".join(PHASES)]
    for robot, row in report["robots"].items():
        for method, r in row.items():
            if r is None:
                lines.append(f"{robot:<6} {method:<12} {ABSENT}")
                continue
            names = {"pink": "update / solve_ik / integrate",
                     "pink/daqp": "update / solve_ik / integrate",
                     "drift_qp step": "one compiled step called from Python",
                     "drift_qp+py": "its frame task written in Python",
                     "floor": "pin terms / proxsuite update+solve / pin.integrate",
                     "floor_no_box": "pin terms / LAPACK Cholesky solve / pin.integrate"}
            phases = " / ".join(f"{v:.1f}" for v in r.get("phases_us", []))
            note = (names[method] if method in names
                    else f"at or past a bound in {r['active_box_share']:.0%} of steps")
            lines.append(f"{robot:<6} {method:<12} {r['median_us']:>8.1f} {r['p95_us']:>8.1f}"
                         f"   {phases}  ({note})")
    lines += ["", "targets (PRRR, drift_qp):"]
    prrr = report["robots"]["prrr"]
    step, call = prrr["drift_qp"]["median_us"], prrr["drift_qp step"]["median_us"]
    floor = step / prrr["floor"]["median_us"]
    checks = [(f"step <= {TARGET_STEP_US:g} us", step, step <= TARGET_STEP_US, "us"),
              (f"one step called from Python <= {TARGET_CALL_US:g} us", call,
               call <= TARGET_CALL_US, "us"),
              (f"<= {TARGET_FLOOR_RATIO:g}x the floor", floor, floor <= TARGET_FLOOR_RATIO, "x")]
    for robot, row in report["robots"].items():
        for peer, want in (("pink", TARGET_PINK if robot == "prrr" else TARGET_PINK_ARMS),
                           ("pink/daqp", TARGET_DAQP if robot == "prrr" else None)):
            if row[peer] is None or want is None:
                continue
            ratio = row[peer]["median_us"] / row["drift_qp"]["median_us"]
            checks.append((f"{robot} >= {want:g}x faster than {peer}", ratio, ratio >= want, "x"))
    for what, value, met, unit in checks:
        lines.append(f"  {what}: {value:.1f} {unit} ({'met' if met else 'missed'})")
    lines += ["", "energy account after the run [us per step] (against the median step):"]
    for robot, row in report["robots"].items():
        lines.append(f"{robot:<6} " + ", ".join(
            f"{m} {row[m]['account_us']:.1f} ({row[m]['account_us'] / row[m]['median_us']:.0%})"
            for m in METHODS))
    lines += ["", f"collision: {COLLISION} (drift_qp) [us per step]", *collision_table(
        report["collision"]), *whole_body_table(report["whole_body"]), "",
        "PRRR, limits beyond the velocity and position ones [us per step, median / p95]:",
              f"{'method':<12} " + " ".join(f"{name:>18}" for name in LIMIT_SETS)]
    for method, row in report["limits"].items():
        lines.append(f"{method:<12} " + " ".join(
            f"{row[name]['median_us']:>8.1f} / {row[name]['p95_us']:>7.1f}" for name in LIMIT_SETS))
    lines += ["", f"{'steps':>9} {'median':>8} {'p95':>8} {'arrays MB':>10} "
              f"{'RSS before':>11} {'peak RSS':>9} {'peak - before - arrays':>23}"]
    for r in report["lengths"]:
        extra = r["peak_rss_mb"] - r["rss_before_mb"] - r["arrays_mb"]
        lines.append(f"{r['steps']:>9} {r['median_us']:>8.1f} "
                     f"{r['p95_us']:>8.1f} "
                     f"{r['arrays_mb']:>10.1f} {r['rss_before_mb']:>11.1f} "
                     f"{r['peak_rss_mb']:>9.1f} {extra:>23.1f}")
    lines += ["", f"{'dof':>4} {'box':>6} {'active':>7} {'median':>8} {'p95':>8}   phases [us]"]
    for r in report["dofs"]:
        phases = " / ".join(f"{v:.1f}" for v in r["phases_us"])
        lines.append(f"{r['dof']:>4} {r['box']:>6} {r['active_box_share']:>7.0%} "
                     f"{r['median_us']:>8.1f} {r['p95_us']:>8.1f}   {phases}")
    lines += ["", f"{'config':<22} {'steps':>6} {'loop [s]':>9} {'account [s]':>12} "
              f"{'of loop':>8} {'command [s]':>12} {'of command':>11}"]
    for r in report["shipped"]:
        lines.append(f"{r['config']:<22} {r['steps']:>6} {r['loop_s']:>9.3f} "
                     f"{r['account_s']:>12.3f} {r['account_s'] / r['loop_s']:>8.0%} "
                     f"{r['command_s']:>12.2f} {r['account_s'] / r['command_s']:>11.1%}")
    return "\n".join(lines)


def collision_table(rows: dict[str, dict[str, Any] | None]) -> list[str]:
    """The collision rows: each run's step (median, p95, phases) and what it met, the rows'
    cost per pair and the broadphase's share of it, and the targets."""
    lines = [f"{'run':<14} {'median':>8} {'p95':>8}   phases / notes"]
    for name, r in rows.items():
        if r is None:
            lines.append(f"{name:<14} {ABSENT}")
            continue
        phases = " / ".join(f"{v:.1f}" for v in r.get("phases_us", []))
        notes = []
        if "pairs" in r:
            notes.append(f"{r['pairs']} pairs, {r['active_rows_max']} rows bounded at most")
        if "least_distance" in r:
            notes.append(f"least distance {1e3 * r['least_distance']:.2f} mm")
        if "stopped_at" in r:
            notes.append(f"its QP found no answer at step {r['stopped_at']}: the steps before")
        lines.append(f"{name:<14} {r['median_us']:>8.1f} {r['p95_us']:>8.1f}   {phases}  "
                     f"({'; '.join(notes)})")
    ours, free = rows["collision"], rows["no limit"]
    assembly = PHASES.index("assembly")
    rows_us = ours["phases_us"][assembly] - free["phases_us"][assembly]
    without = rows["no broadphase"]["phases_us"][assembly] - free["phases_us"][assembly]
    lines.append(f"the rows: {rows_us:.1f} us a step, {1e3 * rows_us / ours['pairs']:.0f} ns a "
                 f"pair ({without:.1f} us without the broadphase: it saves "
                 f"{1 - rows_us / without:.0%})")
    checks = [(f"step <= {TARGET_COLLISION_US:g} us", ours["median_us"],
               ours["median_us"] <= TARGET_COLLISION_US, "us")]
    for peer in PINK_SOLVERS.values():
        if rows.get(peer) is not None and "stopped_at" not in rows[peer]:
            ratio = rows[peer]["median_us"] / ours["median_us"]
            checks.append((f">= {TARGET_COLLISION_PINK:g}x faster than {peer}", ratio,
                           ratio >= TARGET_COLLISION_PINK, "x"))
    for what, value, met, unit in checks:
        lines.append(f"  {what}: {value:.1f} {unit} ({'met' if met else 'missed'})")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="prrr-pin bench", description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="steps per timed run")
    parser.add_argument("--reps", type=int, default=5, help="repetitions (median quoted)")
    parser.add_argument("--lengths", type=int, nargs="*", default=[10**3, 10**4, 10**5, 10**6])
    parser.add_argument("--dofs", type=int, nargs="*", default=list(range(4, 10)))
    parser.add_argument("--shipped", nargs="*", default=sorted(p.stem for p in CONFIGS.glob(
        "*.yaml")), help="shipped configs whose loop, energy account and command are timed")
    parser.add_argument("--json", default="bench.json", help="where to write the numbers")
    parser.add_argument("--length-child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.length_child:
        print(json.dumps(length_child(args.length_child)))
        return 0
    report = run(args.steps, args.reps, args.lengths, args.dofs, args.shipped)
    report["command"] = "prrr-pin bench " + " ".join(argv if argv is not None else sys.argv[1:])
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    print(table(report))
    print(f"\n{args.json} written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
