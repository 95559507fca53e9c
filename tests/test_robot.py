"""The robot layer against oracles that share no code with it: yourdfpy's kinematics and the
URDF's declared limits."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PRRR_URDF, Q_START, ROOT
from oracles import PANDA_LOCKED, Robot, frame_pose, load_robot
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import prrr_pin.native
from prrr_pin.config import load_config
from prrr_pin.errors import ModelError, PrrrPinError
from prrr_pin.experiment import build
from prrr_pin.robot import Robot as Model
from prrr_pin.sources.example_robot_data import ExampleRobotData
from prrr_pin.step.state import KinematicState


@pytest.mark.parametrize("seed", range(4))
def test_forward_kinematics_matches_yourdfpy(robot: Robot, seed: int) -> None:
    q = robot.random_q(np.random.default_rng(seed))
    pose = frame_pose(robot, q, robot.frame)
    np.testing.assert_allclose(robot.model.frame_pose(q, robot.frame_id), pose, atol=1e-12)


def test_locked_fingers_are_out_of_the_model_and_held_at_their_value() -> None:
    robot = load_robot("panda")
    assert robot.model.nq == robot.model.nv == 7
    assert not [n for n in robot.model.joint_names if "finger" in n]
    finger = ExampleRobotData().load("panda", PANDA_LOCKED)[0]
    finger_id = finger.frame_id("panda_leftfinger")
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = robot.random_q(rng)
        robot.urdf.update_cfg(robot.cfg(q))  # yourdfpy: finger joint at 0.02 m
        expected = robot.urdf.get_transform("panda_leftfinger", robot.urdf.base_link)
        np.testing.assert_allclose(finger.frame_pose(q, finger_id), expected, atol=1e-12)
    assert any("finger" in g.name for g in robot.model.visual_model().geometryObjects)


def test_urdf_limits_are_read(prrr: Model) -> None:
    np.testing.assert_array_equal(prrr.velocity_limit, [0.5, 1.0, 1.0, 1.0])
    lim = prrr.position_limits
    np.testing.assert_array_equal(lim.q_index, [0, 1, 2, 3])
    np.testing.assert_array_equal(lim.lower, [-3.0, -3.1, -2.6, -2.6])
    np.testing.assert_array_equal(lim.upper, [3.0, 3.1, 2.6, 2.6])
    assert prrr.within_limits(Q_START)
    assert not prrr.within_limits(np.array([0.0, 0.0, 2.7, 0.0]))
    assert prrr.joint_names == ["q0", "q1", "q2", "q3"]


def test_integrate_adds_velocity_times_dt(prrr: Model) -> None:
    qdot = np.array([0.1, -0.2, 0.3, -0.4])
    np.testing.assert_allclose(prrr.integrate(Q_START, qdot, 0.01), Q_START + 0.01 * qdot)


def test_unknown_frame_lists_the_frames(prrr: Model) -> None:
    with pytest.raises(ModelError, match=r"no frame 'tip'.*ee"):
        prrr.frame_id("tip")


def test_missing_urdf_names_the_file(tmp_path) -> None:
    with pytest.raises(ModelError, match=r"nope\.urdf"):
        Model.from_urdf(tmp_path / "nope.urdf")


def test_broken_urdf_names_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(ModelError, match=r"bad\.urdf"):
        Model.from_urdf(bad)


def test_a_model_given_from_python_needs_no_file() -> None:
    """A Pinocchio model built in a script is a robot too (no visuals: it has no URDF)."""
    import pinocchio as pin

    built = Model.from_urdf(PRRR_URDF).model.copy()
    robot = Model(built, "my script")
    assert robot.nv == 4 and robot.joint_names == ["q0", "q1", "q2", "q3"]
    with pytest.raises(ModelError, match="my script: no URDF file"):
        robot.visual_model()
    assert pin.neutral(built).shape == (4,)


def test_bad_arguments_raise_prrr_pins_errors(prrr: Model) -> None:
    with pytest.raises(PrrrPinError, match="2 positions, the robot has 4 joints"):
        prrr.configuration([0.0, 1.0])
    with pytest.raises(PrrrPinError, match=r"configurations of shape \(3,\)"):
        prrr.positions(np.zeros(3))


def test_a_free_flyer_base_integrates_on_se3_by_the_exponential_map() -> None:
    """q (+) qd dt against T exp([w]x, v; 0, 0] dt) (scipy's matrix exponential of the twist
    in the base's frame), the joints by addition."""
    robot = load_robot("solo12")
    rng = np.random.default_rng(4)
    for _ in range(3):
        q, qdot, dt = robot.random_q(rng), rng.normal(size=robot.model.nv), 0.3
        moved = robot.model.integrate(q, qdot, dt)
        v, w = qdot[:3], qdot[3:6]
        twist = np.zeros((4, 4))
        twist[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
        twist[:3, 3] = v
        expected = robot.base_pose(q) @ expm(twist * dt)
        np.testing.assert_allclose(robot.base_pose(moved), expected, atol=1e-12)
        np.testing.assert_allclose(moved[7:], q[7:] + qdot[6:] * dt, atol=1e-15)


def test_a_free_flyer_base_is_written_as_its_place_and_roll_pitch_yaw() -> None:
    robot = load_robot("solo12").model
    assert robot.floating_base and robot.actuated == slice(6, 18)
    assert robot.joint_names[:7] == ["base_x", "base_y", "base_z", "base_rx", "base_ry",
                                     "base_rz", "FL_HAA"]
    assert np.isinf(robot.velocity_limit[:6]).all() and np.isinf(robot.effort_limit[:6]).all()
    positions = [0.1, -0.2, 0.3, 0.4, -0.5, 0.6, *np.linspace(-1, 1, 12)]
    q = robot.configuration(positions)
    expected = Rotation.from_euler("xyz", positions[3:6]).as_matrix()  # URDF's rpy
    np.testing.assert_allclose(load_robot("solo12").base_pose(q)[:3, :3], expected, atol=1e-12)
    np.testing.assert_allclose(robot.positions(q), positions, atol=1e-12)
    assert "base: free flyer 'root_joint' moving link 'base_link'" in robot.base()
    with pytest.raises(PrrrPinError, match="the base's six, then one per joint"):
        robot.configuration(positions[6:])


def test_a_urdf_file_takes_a_free_flyer_root_when_asked() -> None:
    fixed, floating = Model.from_urdf(PRRR_URDF), Model.from_urdf(PRRR_URDF, floating_base=True)
    assert not fixed.floating_base and floating.floating_base
    assert (floating.nq, floating.nv) == (fixed.nq + 7, fixed.nv + 6)
    assert floating.joint_names[6:] == fixed.joint_names
    q = floating.configuration([0.5, 0.0, 0.2, 0.0, 0.0, np.pi / 2, *Q_START])
    shifted = fixed.frame_pose(Q_START, fixed.frame_id("ee"))
    shifted = Rotation.from_euler("z", np.pi / 2).as_matrix() @ shifted[:3, 3] + [0.5, 0.0, 0.2]
    np.testing.assert_allclose(floating.frame_pose(q, floating.frame_id("ee"))[:3, 3], shifted,
                               atol=1e-12)


def test_the_core_parses_a_robots_model_once(monkeypatch: pytest.MonkeyPatch) -> None:
    """Two runs of one experiment and two kinematic states: the archive is parsed into the
    core's model once, and each of them works on that model (the run's q is the same)."""
    parsed = []
    made = prrr_pin.native.core.Model

    def counted(archive: str):
        parsed.append(len(archive))
        return made(archive)

    monkeypatch.setattr(prrr_pin.native.core, "Model", counted)
    config = load_config(ROOT / "configs" / "drift_corrected.yaml",
                         {"trajectory.duration": 0.05})[0]
    exp = build(config)
    first, second = exp.run(), exp.run()
    KinematicState(exp.robot).update(exp.q0)
    KinematicState(exp.robot)
    assert len(parsed) == 1 and exp.robot.core_model.nv == exp.robot.nv
    np.testing.assert_array_equal(first.q, second.q)
