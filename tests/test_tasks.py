"""Tasks: every registered task's Jacobian and feed-forward against finite differences of its
own error, and the built-in ones' errors against oracles that share no code with them (the
paper's closed forms, yourdfpy's kinematics, scipy's rotations)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, paper_fk, paper_jacobian, random_prrr_q
from oracles import Robot, center_of_mass, load_robot
from scipy.spatial.transform import Rotation

from prrr_pin.config import parse_config
from prrr_pin.errors import ConfigError
from prrr_pin.experiment import build
from prrr_pin.registry import TASKS
from prrr_pin.step.context import BuildContext
from prrr_pin.step.state import KinematicState
from prrr_pin.step.tasks import Task
from prrr_pin.step.tasks.frame_position import FramePositionOptions
from prrr_pin.step.trajectories.circle import CircleOptions, paper_circle

#: each registered task's own keys for the harness; a new task adds its line here
EXAMPLES = {"frame_position": {"axes": ["x", "y", "z"]}, "frame_orientation": {},
            "center_of_mass": {"axes": ["x", "y", "z"]}}
#: a reference that moves in position and orientation at the times checked
TRAJECTORY = CircleOptions(type="circle", radius=0.1, omega=2.0, goal_rpy=(0.4, -0.3, 0.6),
                           rotate_time=1.0)
H = 1e-6


def build_task(robot: Robot, tag: str, q0: np.ndarray) -> Task:
    options = next(t for t in TASKS if t.model_fields["type"].annotation.__args__ == (tag,))
    frame = {"frame": robot.frame} if "frame" in options.model_fields else {}
    config = options(type=tag, **frame, **EXAMPLES[tag])
    context = BuildContext(robot.model, q0, KinematicState(robot.model).update(q0), TRAJECTORY)
    return config.build(context, "tasks[0]", np.zeros(config.n_rows), 1.0)


def rows(task: Task, robot: Robot, q: np.ndarray, t: float):
    return task.compute(KinematicState(robot.model).update(q), task.reference(np.array([t])), 0)


def test_every_registered_task_has_an_example() -> None:
    tags = {tag for t in TASKS for tag in t.model_fields["type"].annotation.__args__}
    assert tags == set(EXAMPLES)


@pytest.mark.parametrize("name", ["prrr", "ur5", "panda", "solo12"])
@pytest.mark.parametrize("tag", list(EXAMPLES))
def test_jacobian_and_feed_forward_are_the_derivatives_of_the_error(name: str, tag: str) -> None:
    """J_e = de/dq at fixed t, and ff = -de/dt at fixed q (so J_e qd = ff - K e gives
    de/dt = -K e), by central differences, at random configurations and times."""
    robot = load_robot(name)
    rng = np.random.default_rng(len(name) + len(tag))
    for _ in range(3):
        q0, q = robot.random_q(rng), robot.random_q(rng)
        task = build_task(robot, tag, q0)
        t = rng.uniform(0.1, 0.9)
        e, J_e, ff = (a.copy() for a in rows(task, robot, q, t))
        model = robot.model
        dq = np.column_stack([
            (rows(task, robot, model.integrate(q, d, H), t)[0]
             - rows(task, robot, model.integrate(q, d, -H), t)[0]) / (2 * H)
            for d in np.eye(model.nv)
        ])
        dt = (rows(task, robot, q, t + H)[0] - rows(task, robot, q, t - H)[0]) / (2 * H)
        assert e.shape == (task.n_rows,) and J_e.shape == (task.n_rows, model.nv)
        np.testing.assert_allclose(J_e, dq, atol=1e-6)
        np.testing.assert_allclose(ff, -dt, atol=1e-6)


@pytest.mark.parametrize("tag", list(EXAMPLES))
def test_computing_a_tasks_rows_twice_gives_the_same_rows(tag: str) -> None:
    robot = load_robot("panda")
    rng = np.random.default_rng(1)
    task = build_task(robot, tag, robot.random_q(rng))
    state = KinematicState(robot.model).update(robot.random_q(rng))
    reference = task.reference(np.array([0.3]))
    first = [a.copy() for a in task.compute(state, reference, 0)]
    second = task.compute(state, reference, 0)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("seed", range(6))
def test_frame_position_matches_the_paper_closed_form(seed: int) -> None:
    """e = x - x_d and J_e against ERRATA eq. 14-15 (the URDF's z is the paper's y)."""
    robot = load_robot("prrr")
    q = random_prrr_q(np.random.default_rng(seed))
    options = FramePositionOptions(type="frame_position", frame="ee", axes=["x", "z"])
    state = KinematicState(robot.model).update(q)
    context = BuildContext(robot.model, q, state, TRAJECTORY)
    task = options.build(context, "robot", np.zeros(2), 1.0)
    e, J_e, _ = task.compute(state, task.reference(np.zeros(1)), 0)
    np.testing.assert_allclose(e, 0.0, atol=1e-12)  # the path starts at the frame
    np.testing.assert_allclose(task.position(state), paper_fk(q), atol=1e-12)
    np.testing.assert_allclose(J_e, paper_jacobian(q), atol=1e-12)


def test_frame_orientation_error_matches_yourdfpy_and_scipy() -> None:
    """e = log(R_d^T R) with R from yourdfpy and the log from scipy, far from and near R_d."""
    robot = load_robot("panda")
    rng = np.random.default_rng(4)
    for _ in range(3):
        q0, q = robot.random_q(rng), robot.random_q(rng)
        task = build_task(robot, "frame_orientation", q0)
        for t in (0.0, 0.5, 2.0):
            e = rows(task, robot, q, t)[0]
            R_des = task.reference(np.array([t]))[0][0]
            robot.urdf.update_cfg(robot.cfg(q))
            R = robot.urdf.get_transform(robot.frame, robot.urdf.base_link)[:3, :3]
            np.testing.assert_allclose(e, Rotation.from_matrix(R_des.T @ R).as_rotvec(),
                                       atol=1e-10)
        np.testing.assert_allclose(rows(task, robot, q0, 0.0)[0], 0.0, atol=1e-12)


def test_axes_select_rows_in_the_order_given() -> None:
    robot = load_robot("prrr")
    q = random_prrr_q(np.random.default_rng(0))
    state = KinematicState(robot.model).update(q)
    context = BuildContext(robot.model, q, state, TRAJECTORY)

    def jacobian(axes: list[str]) -> np.ndarray:
        options = FramePositionOptions(type="frame_position", axes=axes)
        task = options.build(context, "robot", np.zeros(len(axes)), 1.0)
        return task.compute(state, task.reference(np.zeros(1)), 0)[1]

    np.testing.assert_array_equal(jacobian(["z", "x"]), jacobian(["x", "y", "z"])[[2, 0]])


@pytest.mark.parametrize("name", ["prrr", "panda", "solo12"])
def test_the_centre_of_mass_and_its_jacobian_match_yourdfpy(name: str) -> None:
    """c(q) against the mass-weighted mean of yourdfpy's link poses, J_c against its central
    differences along each velocity row (a free-flyer base's in its own frame)."""
    robot = load_robot(name)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = robot.random_q(rng)
        state = KinematicState(robot.model).update(q)
        np.testing.assert_allclose(state.com(), center_of_mass(robot, q), atol=1e-9)
        numeric = np.column_stack([
            (center_of_mass(robot, robot.moved(q, H * d)) -
             center_of_mass(robot, robot.moved(q, -H * d))) / (2 * H)
            for d in np.eye(robot.model.nv)
        ])
        np.testing.assert_allclose(state.com_jacobian(), numeric, atol=1e-6)


def test_the_centre_of_mass_follows_its_trajectory_from_where_it_starts() -> None:
    robot = load_robot("solo12")
    q0 = robot.random_q(np.random.default_rng(3))
    task = build_task(robot, "center_of_mass", q0)
    e = rows(task, robot, q0, 0.0)[0]
    np.testing.assert_allclose(e, 0.0, atol=1e-12)  # the reference starts at c(q0)
    assert task.what == "the centre of mass" and task.view().axes == (0, 1, 2)


def test_a_task_follows_a_trajectory_of_its_own_timed_by_the_run() -> None:
    """The elbow (link2) on a sine of its own while the hand follows the run's circle: each
    task's reference is its own trajectory's, the run's dt and duration time both, the config
    is written without the task's timing and reads back the same; a timing of its own is
    refused in one line."""
    data = {
        "robot": {"urdf": str(ROOT / "urdf" / "prrr.urdf"), "q0": [0.0, 0.5, -1.0, 0.8]},
        "tasks": [{"type": "frame_position", "frame": "ee", "axes": ["x", "z"]},
                  {"type": "frame_position", "frame": "link2", "axes": ["z"],
                   "trajectory": {"type": "sine", "amplitude": [0.05], "period": 1.0}}],
        "ik": {"method": "drift_qp", "K": 10.0},
        "trajectory": {"type": "paper_circle", "dt": 0.002, "duration": 1.5},
    }
    exp = build(parse_config(data, "own"))
    hand, elbow = exp.tasks
    t = np.array([0.0, 0.25, 0.5])
    start = exp.robot.frame_pose(exp.q0, elbow.frame_id)[2, 3]
    np.testing.assert_allclose(elbow.reference(t)[0][:, 0], start + np.array([0.0, 0.025, 0.05]),
                               atol=1e-15)
    circle = paper_circle(exp.robot.frame_pose(exp.q0, hand.frame_id)[[0, 2], 3])
    np.testing.assert_allclose(hand.reference(t)[0], circle.sample(t)[0], atol=1e-15)
    written = exp.config.model_dump(mode="json")
    assert "dt" not in written["tasks"][1]["trajectory"]
    assert build(parse_config(written, "again")).config == exp.config
    data["tasks"][1]["trajectory"]["goal_rpy"] = [0.0, 0.0, 1.0]
    with pytest.raises(ConfigError, match=r"tasks\[1\]\.trajectory\.goal_rpy: only for a "
                       "frame_orientation task"):
        build(parse_config(data, "own"))
    data["tasks"][1]["trajectory"]["duration"] = 3.0
    with pytest.raises(ConfigError, match=r"tasks\[1\]\.trajectory\.duration: the run's timing "
                       r"is the trajectory section's \(duration 1\.5\)"):
        build(parse_config(data, "own"))
