"""The poses along a run and each point task's paths: the core's forward kinematics against
Pinocchio's from Python, and the paths against the paper's closed-form kinematics and the
task's own reference."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import ELBOW_HELD, ROOT, paper_fk
from oracles import center_of_mass, load_robot

from prrr_pin.config import load_config, parse_config
from prrr_pin.experiment import build
from prrr_pin.step.paths import poses_along, task_paths


def python_poses(robot, q, frame_id):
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
def test_the_poses_are_pinocchios_from_python(stem: str) -> None:
    """The forward kinematics along a run, in the core, against the same Pinocchio calls from
    Python (the Panda with its fingers locked)."""
    exp = build(load_config(ROOT / "configs" / f"{stem}.yaml")[0])
    q = exp.simulate().q[::7]
    *fast, com = poses_along(exp.robot)(q, exp.marker_frame)
    slow = python_poses(exp.robot, q, exp.marker_frame)
    model, data = exp.robot.model, exp.robot.model.createData()
    np.testing.assert_allclose(com, [pin.centerOfMass(model, data, qk) for qk in q], atol=1e-12)
    for got, want in zip(fast, slow, strict=True):
        assert got.shape == want.shape and np.abs(got - want).max() <= 1e-12


def test_each_point_task_has_its_paths() -> None:
    """The hand on the circle and the elbow (link2) held at its start height: the hand's actual
    path is the paper's forward kinematics of q (ERRATA eq. 14), its desired one the circle's
    own reference; the elbow's desired path holds its start height, and the pose task of
    orientation, not a point, has none."""
    hand, elbow = ELBOW_HELD["tasks"]
    turn = {"type": "frame_orientation", "frame": "ee", "weight": 1.0}
    exp = build(parse_config(ELBOW_HELD | {"tasks": [hand, turn, elbow]}, "test"))
    rec = exp.run()
    steps = np.arange(0, rec.t.size, 25)
    hand, elbow = task_paths(rec, poses_along(exp.robot), steps)
    assert (hand.index, elbow.index) == (0, 2)
    np.testing.assert_allclose(hand.actual[:, [0, 2]], [paper_fk(q) for q in rec.q[steps]],
                               atol=1e-12)
    x_des = exp.tasks[0].reference(rec.t[steps])[0]
    np.testing.assert_allclose(hand.desired[:, [0, 2]], x_des, atol=1e-12)
    np.testing.assert_array_equal(hand.desired[:, 1], hand.actual[:, 1])  # y is left free
    start = exp.robot.frame_pose(exp.q0, exp.robot.frame_id("link2"))[2, 3]
    np.testing.assert_allclose(elbow.desired[:, 2], start, atol=1e-12)


def test_the_centre_of_mass_task_has_its_path() -> None:
    """The squat's centre of mass: its actual path yourdfpy's centre of mass of q, its desired
    one the task's reference (a vertical sine)."""
    exp = build(load_config(ROOT / "configs" / "solo12_squat.yaml")[0])
    rec = exp.run()
    steps = np.arange(0, rec.t.size, 250)
    (com,) = task_paths(rec, poses_along(exp.robot), steps)
    robot = load_robot("solo12")
    np.testing.assert_allclose(com.actual, [center_of_mass(robot, q) for q in rec.q[steps]],
                               atol=1e-9)
    np.testing.assert_allclose(com.desired, exp.tasks[0].reference(rec.t[steps])[0],
                               atol=1e-12)
    assert np.ptp(com.desired[:, 2]) == pytest.approx(0.05, abs=1e-3)
