"""A part of each kind (task, objective term, limit, trajectory, method, robot source), written
here as a contributor would write it (docs/architecture.md): its own code and options, plus one
call to register it; nothing else in the package changes, no module is reloaded. The schema
then takes their keys, and a config that uses them runs."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin
import pytest
import yaml

from prrr_pin import registry
from prrr_pin.app import plots
from prrr_pin.app.results import read_run
from prrr_pin.app.shipped import prrr_urdf
from prrr_pin.config import parse_config
from prrr_pin.errors import ConfigError, ModelError, PrrrPinError
from prrr_pin.experiment import build
from prrr_pin.robot import Robot
from prrr_pin.schema import NonNegativeFloat, PositiveFloat, Text
from prrr_pin.step.context import BuildContext
from prrr_pin.step.limits import Limit, LimitOptions
from prrr_pin.step.methods import MethodOptions
from prrr_pin.step.objective import ObjectiveTerm, TermOptions
from prrr_pin.step.problem import Status, StepProblem, StepResult
from prrr_pin.step.state import KinematicState
from prrr_pin.step.tasks import Task, TaskOptions
from prrr_pin.step.trajectories import TrajectoryOptions


# -- a task: hold one joint at a position ---------------------------------------------------
class JointPosition(Task):
    """e = q_j - value, J_e = the unit row of joint j, ff = 0."""

    n_rows = 1

    def __init__(self, index: int, value: float, nv: int, gain, weight):
        super().__init__(gain, weight)
        self.index, self.value = index, value
        self._row = np.zeros((1, nv))
        self._row[0, index] = 1.0

    @property
    def what(self) -> str:
        return f"joint {self.index}"

    def reference(self, t: np.ndarray) -> None:
        return None  # the target does not move

    def compute(self, state: KinematicState, reference: None, i: int):
        return np.array([state.q[self.index] - self.value]), self._row, np.zeros(1)


class JointPositionOptions(TaskOptions):
    type: Literal["joint_position"]
    joint: Text
    value: float | None = None  #: default: where q0 has it

    @property
    def n_rows(self) -> int:
        return 1

    def build(self, context: BuildContext, key: str, gain, weight) -> Task:
        names = context.robot.joint_names
        if self.joint not in names:
            raise ConfigError(f"{key}.joint: no joint '{self.joint}' (joints: {names})")
        index = names.index(self.joint)
        value = context.q0[index] if self.value is None else self.value
        return JointPosition(index, value, context.robot.nv, gain, weight)


# -- an objective term: damping, W part d I ---------------------------------------------------
class Damping(ObjectiveTerm):
    def __init__(self, d: float):
        self.d = d

    def quadratic(self, state: KinematicState) -> tuple[float, np.ndarray]:
        return self.d, np.eye(state.D.shape[0])

    def value(self, steps):
        return 0.5 * self.d * np.einsum("ki,ki->k", steps.qdot, steps.qdot)


class DampingOptions(TermOptions):
    type: Literal["damping"]
    d: NonNegativeFloat

    def build(self, context: BuildContext, key: str) -> ObjectiveTerm:
        return Damping(self.d)


# -- a limit: a share of the URDF's speed limits ----------------------------------------------
class SpeedShare(Limit):
    def __init__(self, limit: np.ndarray):
        self.lo, self.hi = -limit, limit

    def bounds(self, q, qdot_previous, dt):
        return self.lo, self.hi


class SpeedShareOptions(LimitOptions):
    type: Literal["speed_share"]
    share: PositiveFloat

    def build(self, context: BuildContext, key: str) -> Limit:
        return SpeedShare(self.share * context.robot.velocity_limit)


# -- a trajectory: hold the start ------------------------------------------------------------
class Hold:
    def __init__(self, start: np.ndarray):
        self.start = start

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.tile(self.start, (t.size, 1)), np.zeros((t.size, self.start.size))


class HoldOptions(TrajectoryOptions):
    type: Literal["hold"]

    def build(self, start: np.ndarray, axes: list[str]) -> Hold:
        return Hold(start)


# -- a method: the pseudo-inverse, blind to the objective and the box ---------------------------
class PseudoInverse:
    """Called from the compiled step with the step's problem, read in place."""

    def __init__(self) -> None:
        self.result = StepResult()

    def solve(self, problem: StepProblem) -> StepResult:
        out = self.result
        out.qdot, out.status = np.linalg.pinv(problem.J) @ problem.v, Status.SOLVED
        return out


class PseudoInverseOptions(MethodOptions):
    method: Literal["pseudo_inverse"]

    honours_limits = False

    def build(self, nv: int, m: int, n_in: int) -> PseudoInverse:
        return PseudoInverse()


# -- a robot source: Pinocchio's sample models, built in Python --------------------------------
class PinocchioSample:
    key = "pinocchio_sample"
    value_type = Text
    description = "One of Pinocchio's sample models, by name."

    def load(self, value: str, locked_joints: Mapping[str, float]) -> tuple[Robot, np.ndarray]:
        if value != "manipulator":
            raise ModelError(f"pinocchio_sample: no sample '{value}' (samples: manipulator)")
        robot = Robot(pin.buildSampleModelManipulator(), f"pinocchio sample '{value}'")
        return robot, robot.neutral()

    def claims(self, target: str) -> bool:
        return target == "manipulator"

    def resolved(self, value: str, folder: Path) -> str:
        return value


@pytest.fixture
def registered() -> Iterator[None]:
    """The six parts registered, one call each; the registry as it was afterwards."""
    saved = [list(parts) for parts, _ in registry.KINDS.values()]
    registry.register("tasks", JointPositionOptions)
    registry.register("objective_terms", DampingOptions)
    registry.register("limits", SpeedShareOptions)
    registry.register("trajectories", HoldOptions)
    registry.register("sources", PinocchioSample())
    registry.register("methods", PseudoInverseOptions)
    yield
    for (parts, _), before in zip(registry.KINDS.values(), saved, strict=True):
        parts[:] = before


#: an experiment of the new task, term, limit, trajectory and robot source, beside built-in parts
NEW_PARTS = {
    "robot": {"pinocchio_sample": "manipulator"},
    "tasks": [{"type": "frame_position", "frame": "effector_body", "axes": ["x", "y", "z"]},
              {"type": "joint_position", "joint": "wrist2_joint", "weight": 10.0}],
    "ik": {"method": "drift_qp", "K": 5.0},
    "objective": [{"type": "kinetic"}, {"type": "damping", "d": 0.1}],
    "limits": [{"type": "velocity"}, {"type": "speed_share", "share": 0.2}],
    "trajectory": {"type": "hold", "dt": 0.01, "duration": 0.5},
}


def test_a_config_uses_a_new_task_term_limit_trajectory_and_robot_source(registered) -> None:
    config = parse_config(NEW_PARTS, "parts")
    exp = build(config, "parts")
    assert exp.robot.nv == 6 and exp.robot.source == "pinocchio sample 'manipulator'"
    # the new task, term and limit are called from the compiled step
    rec = exp.run()
    # each task's error is a block of the recording, and the figure plots each: the new task
    # in a panel of its own (its view gives no unit), the frame task's in metres
    assert [(view.name, rows) for view, rows in rec.tasks] == [
        ("the position of frame 'effector_body'", slice(0, 3)), ("joint 5", slice(3, 4))]
    figure = plots.tracking_error([("parts", rec)])
    assert [ax.get_ylabel() for ax in figure.axes] == ["|e| [m]", "|e|"]
    np.testing.assert_array_equal(figure.axes[1].lines[0].get_ydata().max(),
                                  max(np.abs(rec.task_error[:, 3]).max(), 1e-12))
    assert np.all(rec.status == Status.SOLVED)
    np.testing.assert_array_equal(rec.x_des, rec.x_des[:1].repeat(rec.t.size, axis=0))
    np.testing.assert_allclose(rec.task_error, 0.0, atol=1e-9)  # held still: nothing to do
    assert np.all(np.abs(rec.qdot_max) <= 0.2 * exp.robot.velocity_limit)
    # the objective's value: kinetic + damping, each by its own formula
    T, qdot = rec.energy.kinetic_energy, rec.qdot
    expected = T + 0.5 * 0.1 * np.einsum("ki,ki->k", qdot, qdot)
    np.testing.assert_allclose(rec.energy.objective, expected, atol=1e-12)


def test_a_build_reusing_another_builds_the_parts_written_in_python_anew(registered) -> None:
    """The core copies its own parts into each run, and a build reusing another's takes them;
    a part written in Python is called as it is from the loop, and is built anew."""
    config = parse_config(NEW_PARTS, "parts")
    earlier = build(config, "parts")
    later = build(config, "parts", reusing=earlier)
    pairs = zip((*later.tasks, *later.objective.terms, *later.limits.limits),
                (*earlier.tasks, *earlier.objective.terms, *earlier.limits.limits), strict=True)
    assert [a is b for a, b in pairs] == [True, False, True, False, True, False]
    assert later.method is earlier.method


def test_the_new_parts_run_through_the_command_with_figures_and_replay(registered,
                                                                       tmp_path) -> None:
    """prrr-pin compare, in this process (where the parts are registered): one experiment
    with the new task, term, limit and trajectory on drift_qp, one with the new method; each
    run's files, figures and replay written, the new parts in its summary."""
    from prrr_pin.app.cli import main

    base = {"robot": {"urdf": str(prrr_urdf()), "q0": [0.0, 0.5, -1.0, 0.8]},
            "tasks": [{"type": "frame_position", "frame": "ee", "axes": ["x", "z"]},
                      {"type": "joint_position", "joint": "q3", "weight": 10.0}],
            "trajectory": {"type": "hold", "dt": 0.01, "duration": 0.5}}
    (tmp_path / "parts.yaml").write_text(yaml.safe_dump(base | {
        "ik": {"method": "drift_qp", "K": 5.0},
        "objective": [{"type": "kinetic"}, {"type": "damping", "d": 0.1}],
        "limits": [{"type": "velocity"}, {"type": "speed_share", "share": 0.5}]}))
    (tmp_path / "method.yaml").write_text(yaml.safe_dump(base | {
        "ik": {"method": "pseudo_inverse", "K": 5.0}}))
    out = tmp_path / "out"
    assert main(["compare", str(tmp_path / "parts.yaml"), str(tmp_path / "method.yaml"),
                 "--out", str(out), "--quiet"]) == 0
    for name in ("parts", "method"):
        rec = read_run(out / name)[0]
        assert [view.name for view, _ in rec.tasks] == ["the position of frame 'ee'",
                                                        "joint 3"]
        assert {"path.png", "tracking_error.png"} <= {p.name for p in (out / name / "plots")
                                                      .iterdir()}
        assert (out / name / "replay.html").stat().st_size > 10_000
        assert (rec.status == Status.SOLVED).all()
    config = read_run(out / "parts")[1]["config"]
    assert config["objective"][1] == {"type": "damping", "d": 0.1}
    assert config["limits"][1] == {"type": "speed_share", "share": 0.5}
    assert (out / "replay.html").is_file() and (out / "plots" / "path.png").is_file()


def test_a_new_method_runs_on_the_same_problem(registered) -> None:
    """The pseudo-inverse through the loop: J qd = v at every step, the box ignored."""
    config = parse_config({
        "robot": {"pinocchio_sample": "manipulator", "q0": [0.0, 0.6, -0.4, 0.3, 0.8, 0.0]},
        "tasks": [{"type": "frame_position", "frame": "effector_body", "axes": ["x", "z"]}],
        "ik": {"method": "pseudo_inverse", "K": 10.0},
        "trajectory": {"type": "circle", "radius": 0.05, "dt": 0.01, "duration": 0.3},
    }, "parts")
    exp = build(config, "parts")
    rec = exp.simulate()
    assert isinstance(exp.method, PseudoInverse) and np.all(rec.status == Status.SOLVED)
    assert np.abs(rec.x - rec.x_des).max() < 1e-4  # Euler drift, corrected by K e (1e-5)


def test_a_new_parts_keys_are_checked_like_the_built_in_ones(registered) -> None:
    def attempt(**changes) -> str:
        data = {"robot": {"pinocchio_sample": "manipulator"},
                "tasks": [{"type": "frame_position", "frame": "effector_body"}],
                "ik": {"method": "qp"}, "trajectory": {"type": "hold"}} | changes
        with pytest.raises(ConfigError) as caught:
            build(parse_config(data, "parts"), "parts")
        return str(caught.value)

    assert "objective[0].d: Input should be greater than or equal to 0" in attempt(
        objective=[{"type": "damping", "d": -1.0}])
    assert "limits[1].shar: unknown key (did you mean 'share'?)" in attempt(
        limits=[{"type": "velocity"}, {"type": "speed_share", "shar": 0.5}])
    assert "limits[0]: pseudo_inverse knows no limits" in attempt(
        ik={"method": "pseudo_inverse"}, limits=[{"type": "speed_share", "share": 0.5}])
    assert "tasks[0].joint: no joint 'elbow'" in attempt(
        tasks=[{"type": "joint_position", "joint": "elbow"}])
    assert "no sample 'humanoid'" in attempt(robot={"pinocchio_sample": "humanoid"})
    assert "give exactly one of urdf and example_robot_data and pinocchio_sample" in attempt(
        robot={"pinocchio_sample": "manipulator", "urdf": "a.urdf"})


def test_without_the_entries_the_schema_knows_none_of_them() -> None:
    with pytest.raises(ConfigError, match=r"trajectory\.type: Input tag 'hold'"):
        parse_config({"robot": {"urdf": "a.urdf"}, "ik": {"method": "qp"},
                      "trajectory": {"type": "hold"}}, "parts")


def test_a_tag_is_registered_once(registered) -> None:
    with pytest.raises(PrrrPinError, match="register: limits already has a part 'speed_share'"):
        registry.register("limits", SpeedShareOptions)
    with pytest.raises(PrrrPinError, match="register: no kind of part 'limit' "):
        registry.register("limit", SpeedShareOptions)


# -- a part from another package, declared as an entry point ---------------------------------
FLOOR_PLUGIN = '''
"""A limit of another package: the end effector kept above a floor."""
import numpy as np

from typing import Literal

from prrr_pin.step.limits import Inequality, LimitOptions


class Floor(Inequality):
    n_rows = 1

    def __init__(self, frame_id, height, gain=0.5):
        self.frame_id, self.height, self.gain = frame_id, height, gain

    def rows(self, state, qdot_previous, dt):
        pose, J6 = state.frame(self.frame_id)
        low = -self.gain * (pose.translation[2] - self.height) / dt
        return J6[2:3], np.array([low]), np.array([np.inf])


class FloorOptions(LimitOptions):
    type: Literal["floor"]
    below_start: float
    """How far below its start the end effector's floor lies [m]."""

    def build(self, context, key):
        ee = context.robot.frame_id("ee")
        start = context.start.frame(ee)[0].translation[2]
        return Floor(ee, start - self.below_start)
'''


def plugin(folder: Path, entry: str) -> dict[str, str]:
    """An installed package ``floorpart`` in ``folder`` declaring ``entry`` in group
    prrr_pin.step.limits; the environment that finds it."""
    (folder / "floorpart.py").write_text(FLOOR_PLUGIN)
    info = folder / "floorpart-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: floorpart\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[prrr_pin.limits]\nfloor = {entry}\n")
    return {**os.environ, "PYTHONPATH": str(folder)}


def prrr_pin_command(*args: str, env: dict[str, str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "prrr_pin.app.cli", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=300)


def test_a_part_of_another_package_is_one_entry_point(tmp_path) -> None:
    """Declared, the floor's key is in the schema and validate knows it, no module reloaded;
    a run with it (figures and replay included) calls it from the compiled step, and the
    end effector stays above the floor where the circle dips 0.5 m below it."""
    env = plugin(tmp_path, "floorpart:FloorOptions")
    schema = prrr_pin_command("schema", env=env, cwd=tmp_path)
    assert schema.returncode == 0 and "below_start" in schema.stdout
    floor = ["--set", "limits=[{type: velocity}, {type: position}, {type: floor, below_start: "
             "1.5}]"]
    checked = prrr_pin_command("validate", "prrr:drift_corrected", *floor, env=env, cwd=tmp_path)
    assert checked.returncode == 0, checked.stderr
    done = prrr_pin_command("run", "prrr:drift_corrected", *floor, "--out", "floor", "--quiet",
                            env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rec, summary = read_run(tmp_path / "floor")
    assert summary["config"]["limits"][2] == {"type": "floor", "below_start": 1.5}
    assert (tmp_path / "floor" / "replay.html").is_file()
    assert list((tmp_path / "floor" / "plots").glob("*.png"))
    robot = Robot.from_urdf(prrr_urdf())
    ee = robot.frame_id("ee")
    heights = np.array([robot.frame_pose(q, ee)[2, 3] for q in rec.q])
    assert heights.min() >= heights[0] - 1.5 - 1e-9  # on the floor, never through it
    assert heights.min() < heights[0] - 1.5 + 1e-3  # and it bound: the circle goes deeper
    assert (rec.status == Status.SOLVED).all()


def test_an_entry_point_that_cannot_load_is_one_line(tmp_path) -> None:
    env = plugin(tmp_path, "floorpart:NoSuchOptions")
    checked = prrr_pin_command("validate", "prrr:drift_corrected", env=env, cwd=tmp_path)
    assert checked.returncode == 2
    assert checked.stderr == (
        "prrr-pin: error: the part floor = floorpart:NoSuchOptions (entry point group "
        "prrr_pin.limits) cannot be loaded: AttributeError: module 'floorpart' has no "
        "attribute 'NoSuchOptions'\n")
