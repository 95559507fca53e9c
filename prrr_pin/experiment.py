"""A validated config becomes a robot model, a trajectory, a method and a velocity box: one run.

This is the one place that turns configuration into solver objects.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config import (
    ConfigError,
    ExperimentConfig,
    LineConfig,
    PaperCircleConfig,
    RobotConfig,
    TrajectoryConfig,
)
from .energy import account
from .limits import VelocityBox
from .loop import Recording, simulate
from .methods import Analytic, BoundedQP, DriftQP, Energy, Method
from .model import ModelError, RobotModel, mimic_joints
from .trajectories import Circle, Line, Orientation, Trajectory, paper_circle, rpy_matrix


@dataclass
class Experiment:
    config: ExperimentConfig
    model: RobotModel
    q0: np.ndarray
    trajectory: Trajectory
    method: Method
    box: VelocityBox
    K: np.ndarray
    energy: Energy  #: the objective's weights, for the run's energy account
    orientation: Orientation | None = None  #: the desired orientation of a pose task

    def simulate(self, on_progress: Callable[[int], None] | None = None) -> Recording:
        """The step loop alone (:func:`prrr_pin.loop.simulate`)."""
        timing = self.config.trajectory
        return simulate(
            self.model, self.method, self.trajectory, self.q0, timing.dt, timing.n_steps,
            self.box, self.K, on_progress, self.orientation,
        )

    def run(self, on_progress: Callable[[int], None] | None = None) -> Recording:
        """The step loop, then the energy account of the recorded motion. Ctrl-C during the
        account keeps the run, marked interrupted, without one."""
        rec = self.simulate(on_progress)
        try:
            rec.energy = account(self.model, rec, self.energy, self.config.trajectory.dt)
        except KeyboardInterrupt:
            rec.interrupted = True
        return rec


def _vector(values: list[float], size: int, key: str, what: str) -> np.ndarray:
    if len(values) != size:
        raise ConfigError(f"{key}: {len(values)} values, the robot needs {size} ({what})")
    return np.array(values, dtype=float)


def build(config: ExperimentConfig, source: str = "config") -> Experiment:
    """Check the config against the robot and build the run.

    Raises ConfigError, its message prefixed with ``source`` (the config file's name).
    """
    try:
        return _build(config)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load_robot(robot: RobotConfig) -> tuple[RobotModel, np.ndarray]:
    """The robot model a config's ``robot`` section names, and its default start: the SRDF's
    reference posture for example-robot-data, the neutral configuration for a URDF file.
    Raises ConfigError."""
    task = (robot.frame, robot.task_axes, robot.orientation, robot.locked_joints)
    try:
        if robot.example_robot_data is not None:
            model, q_default = RobotModel.from_example_robot_data(robot.example_robot_data, *task)
        else:
            model = RobotModel.from_urdf(robot.urdf, *task)
            q_default = model.neutral()
    except ModelError as exc:
        raise ConfigError(f"robot: {exc}") from None
    # Pinocchio would move a mimic joint on its own, breaking the coupling the URDF declares
    for name, leader in mimic_joints(model.urdf).items():
        if name not in robot.locked_joints or leader not in robot.locked_joints:
            raise ConfigError(f"robot.locked_joints: joint '{name}' mimics '{leader}', a coupling "
                              "prrr_pin cannot keep: lock both")
    return model, q_default


def _build(config: ExperimentConfig) -> Experiment:
    robot, ik, traj = config.robot, config.ik, config.trajectory
    model, q_default = load_robot(robot)
    nq, nv, m = model.nq, model.nv, model.n_task
    if robot.q0 is None:
        q0 = q_default
        start = (f"no q0 given, and the SRDF's reference posture of {model.source} has "
                 if robot.example_robot_data else "no q0 given, and the neutral configuration has ")
    else:
        joints = ", ".join(model.joint_names)
        q0 = model.configuration(_vector(robot.q0, nv, "robot.q0", f"one per joint: {joints}"))
        start = ""
    outside = model.outside_limits(q0)
    if outside:
        hint = "; give robot.q0" if robot.q0 is None else ""
        raise ConfigError(
            f"robot.q0: {start}{'; '.join(outside)} (the URDF's position limits){hint}")
    needed = Recording.bytes_needed(traj.n_steps, nq, nv, m, len(robot.task_axes))
    _check_memory(traj.n_steps, needed)
    _check_terms(model, q0, ik.metric)
    if ik.qdot_min is None or ik.qdot_max is None:
        qdot_min, qdot_max = -model.velocity_limit, model.velocity_limit
    else:
        qdot_min = _vector(ik.qdot_min, nv, "ik.qdot_min", "nv")
        qdot_max = _vector(ik.qdot_max, nv, "ik.qdot_max", "nv")
    K = _vector(ik.K, m, "ik.K", "one per task row") if isinstance(ik.K, list) else np.full(m, ik.K)
    trajectory = _trajectory(traj, model.frame_position(q0), robot.task_axes)

    energy = Energy(wk=ik.wk, wp=ik.wp, metric=ik.metric)
    method: Method
    if ik.method == "analytic":
        method = Analytic(nv, m, energy, ik.singular_tol)
    elif ik.method == "qp":
        method = BoundedQP(nv, m, energy)
    else:
        method = DriftQP(nv, m, energy, ik.wt)
    limits = model.position_limits if ik.position_limits else None
    box = VelocityBox(qdot_min, qdot_max, traj.dt, limits, ik.limit_gain)
    orientation = _orientation(traj, model, q0)
    return Experiment(config, model, q0, trajectory, method, box, K, energy, orientation)


def _check_terms(model: RobotModel, q0: np.ndarray, metric: str) -> None:
    """What would make every step meaningless, found at q0: a task frame that no joint moves,
    a mass metric whose D(q0) is singular (links without inertia)."""
    terms = model.compute_terms(q0)
    if not np.abs(terms.J).max() > 1e-12:
        raise ConfigError(f"robot.frame: no joint moves '{model.frame}' (its Jacobian is zero at "
                          "q0): pick a frame on the arm")
    if metric == "mass":
        eig = np.linalg.eigvalsh(terms.D)
        if not eig[0] > 1e-10 * max(eig[-1], 1.0):
            links = ", ".join(model.massless_links()) or "none without mass"
            raise ConfigError(f"ik.metric: mass, but D(q0) is singular (smallest eigenvalue "
                              f"{eig[0]:.3g}; links without inertia: {links}): give them an "
                              "<inertial> or use metric: identity")


def _check_memory(n_steps: int, needed: int) -> None:
    """A run's arrays must fit in the memory this machine has available (Linux), with half as
    much again for saving and plotting them."""
    try:
        lines = Path("/proc/meminfo").read_text().splitlines()
        available = 1024 * next(int(line.split()[1]) for line in lines
                                if line.startswith("MemAvailable:"))
    except (OSError, StopIteration, ValueError):
        return  # not Linux: nothing to check against
    if 1.5 * needed > available:
        raise ConfigError(f"trajectory.duration: {n_steps} steps need {_size(1.5 * needed)} of "
                          f"memory, {_size(available)} is available (shorten it or raise dt)")


def _size(n_bytes: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n_bytes < 1024 or unit == "TiB":
            return f"{n_bytes:.3g} {unit}"
        n_bytes /= 1024
    raise AssertionError("unreachable")


def _orientation(traj: TrajectoryConfig, model: RobotModel, q0: np.ndarray) -> Orientation | None:
    if not model.orientation:
        if traj.goal_rpy is not None:
            raise ConfigError("trajectory.goal_rpy: only for pose tasks (robot.orientation: true)")
        return None
    start = model.frame_pose(q0)[:3, :3]
    goal = start if traj.goal_rpy is None else rpy_matrix(traj.goal_rpy)
    return Orientation(start, goal, traj.rotate_time)


def _trajectory(traj: TrajectoryConfig, start: np.ndarray, axes: list[str]) -> Trajectory:
    if isinstance(traj, LineConfig):
        goal = _vector(traj.goal, len(axes), "trajectory.goal", "one per task axis")
        return Line(start, goal, traj.move_time)
    plane_axes = traj.plane or tuple(axes[:2])
    if len(plane_axes) < 2 or plane_axes[0] == plane_axes[1]:
        raise ConfigError("trajectory.plane: a circle needs two distinct task axes")
    missing = [a for a in plane_axes if a not in axes]
    if missing:
        raise ConfigError(f"trajectory.plane: axis {missing[0]} is not among robot.task_axes")
    plane = (axes.index(plane_axes[0]), axes.index(plane_axes[1]))
    if isinstance(traj, PaperCircleConfig):
        return paper_circle(start, plane)
    return Circle(start, traj.radius, traj.omega, traj.phase, plane)
