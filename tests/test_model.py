"""The model layer against oracles that share no code with it: the paper's closed forms,
finite differences, and yourdfpy's kinematics and inertial data."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PRRR_URDF, Q_START, paper_fk, paper_jacobian, random_prrr_q
from oracles import Robot, gravity, load_robot, mass_matrix
from scipy.spatial.transform import Rotation

from prrr_pin.model import ModelError, RobotModel

RNG_SEEDS = range(8)


@pytest.fixture(scope="module", params=["prrr", "ur5", "panda"])
def robot(request) -> Robot:
    return load_robot(request.param)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_kinematics_match_the_paper_closed_form(prrr: RobotModel, seed: int) -> None:
    q = random_prrr_q(np.random.default_rng(seed))
    terms = prrr.compute_terms(q)
    np.testing.assert_allclose(terms.x, paper_fk(q), atol=1e-12)
    np.testing.assert_allclose(terms.J, paper_jacobian(q), atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_position_jacobian_matches_finite_differences(robot: Robot, seed: int) -> None:
    model = robot.model
    q = robot.random_q(np.random.default_rng(seed))
    J = model.compute_terms(q).J[:3].copy()
    h = 1e-6
    fd = np.column_stack([
        (model.frame_position(q + h * e) - model.frame_position(q - h * e)) / (2 * h)
        for e in np.eye(model.nv)
    ])
    np.testing.assert_allclose(J, fd, atol=1e-8)


@pytest.mark.parametrize("seed", range(4))
def test_forward_kinematics_matches_yourdfpy(robot: Robot, seed: int) -> None:
    q = robot.random_q(np.random.default_rng(seed))
    robot.urdf.update_cfg(robot.cfg(q))
    pose = robot.urdf.get_transform(robot.model.frame, robot.urdf.base_link)
    np.testing.assert_allclose(robot.model.frame_pose(q), pose, atol=1e-12)
    np.testing.assert_allclose(robot.model.frame_position(q), pose[:3, 3], atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_mass_matrix_matches_the_links_jacobians(robot: Robot, seed: int) -> None:
    model = robot.model
    q = robot.random_q(np.random.default_rng(seed))
    D = model.compute_terms(q).D.copy()
    np.testing.assert_allclose(D, mass_matrix(robot, q), atol=1e-6)
    np.testing.assert_array_equal(D, D.T)
    assert np.linalg.eigvalsh(D)[0] > 0


@pytest.mark.parametrize("seed", range(3))
def test_gravity_is_the_gradient_of_potential_energy(robot: Robot, seed: int) -> None:
    q = robot.random_q(np.random.default_rng(seed))
    np.testing.assert_allclose(robot.model.compute_terms(q).g, gravity(robot, q), atol=1e-6)


def test_prrr_carriage_feels_no_gravity(prrr: RobotModel) -> None:
    assert prrr.compute_terms(Q_START).g[0] == pytest.approx(0.0, abs=1e-12)  # slides level


@pytest.mark.parametrize("seed", range(4))
def test_pose_task_jacobian_is_the_derivative_of_the_orientation_error(seed: int) -> None:
    """e(q) = log(R_des^T R(q)) with R from yourdfpy and the log from scipy: its finite
    differences against the rows orientation_task builds (Jlog3 times the local Jacobian)."""
    robot = load_robot("panda")
    rng = np.random.default_rng(seed)
    q = robot.random_q(rng)
    R_des = Rotation.random(random_state=seed).as_matrix()
    near = Rotation.from_rotvec(rng.normal(size=3) * 0.5).as_matrix()
    for target in (R_des, robot.model.frame_pose(q)[:3, :3] @ near):  # far from and near R
        terms = robot.model.compute_terms(q)
        e, feed_forward = robot.model.orientation_task(terms, target, np.zeros(3))

        def error(qq: np.ndarray, target=target) -> np.ndarray:
            robot.urdf.update_cfg(robot.cfg(qq))
            R = robot.urdf.get_transform(robot.model.frame, robot.urdf.base_link)[:3, :3]
            return Rotation.from_matrix(target.T @ R).as_rotvec()

        h = 1e-6
        fd = np.column_stack([
            (error(q + h * d) - error(q - h * d)) / (2 * h) for d in np.eye(robot.model.nv)
        ])
        np.testing.assert_allclose(e, error(q), atol=1e-10)
        np.testing.assert_allclose(terms.J[-3:], fd, atol=1e-6)
        np.testing.assert_array_equal(feed_forward, 0.0)


def test_orientation_feed_forward_cancels_a_turning_target() -> None:
    """With qdot = 0 and the target turning at w_des (its own axes), de/dt = -feed-forward:
    checked against finite differences in time of e = log(R_des(t)^T R)."""
    robot = load_robot("panda")
    q = robot.random_q(np.random.default_rng(7))
    terms = robot.model.compute_terms(q)
    R0, w = Rotation.random(random_state=3).as_matrix(), np.array([0.3, -0.2, 0.5])
    _, feed_forward = robot.model.orientation_task(terms, R0, w)
    h = 1e-6

    def error(t: float) -> np.ndarray:
        R_des = R0 @ Rotation.from_rotvec(w * t).as_matrix()
        return Rotation.from_matrix(R_des.T @ terms.R).as_rotvec()

    np.testing.assert_allclose((error(h) - error(-h)) / (2 * h), -feed_forward, atol=1e-7)


def test_locked_fingers_are_out_of_the_model_and_held_at_their_value() -> None:
    robot = load_robot("panda")
    assert robot.model.nq == robot.model.nv == 7
    assert not [n for n in robot.model.joint_names if "finger" in n]
    finger = RobotModel.from_example_robot_data(
        "panda", "panda_leftfinger", ["x", "y", "z"], locked_joints=robot.locked
        | {"panda_finger_joint2": 0.02},
    )[0]
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = robot.random_q(rng)
        robot.urdf.update_cfg(robot.cfg(q))  # yourdfpy: finger joint at 0.02 m
        expected = robot.urdf.get_transform("panda_leftfinger", robot.urdf.base_link)
        np.testing.assert_allclose(finger.frame_pose(q), expected, atol=1e-12)
    assert any("finger" in g.name for g in robot.model.visual_model().geometryObjects)


def test_terms_do_not_alias_between_calls(prrr: RobotModel) -> None:
    first = prrr.compute_terms(Q_START)
    kept = [first.x, first.J, first.D, first.g]
    copies = [a.copy() for a in kept]
    prrr.compute_terms(Q_START + 0.3)
    prrr.frame_position(Q_START - 0.2)
    for a, b in zip(kept, copies, strict=True):
        np.testing.assert_array_equal(a, b)


def test_urdf_limits_are_read(prrr: RobotModel) -> None:
    np.testing.assert_array_equal(prrr.velocity_limit, [0.5, 1.0, 1.0, 1.0])
    lim = prrr.position_limits
    np.testing.assert_array_equal(lim.q_index, [0, 1, 2, 3])
    np.testing.assert_array_equal(lim.lower, [-3.0, -3.1, -2.6, -2.6])
    np.testing.assert_array_equal(lim.upper, [3.0, 3.1, 2.6, 2.6])
    assert prrr.within_limits(Q_START)
    assert not prrr.within_limits(np.array([0.0, 0.0, 2.7, 0.0]))
    assert prrr.joint_names == ["q0", "q1", "q2", "q3"]


def test_integrate_adds_velocity_times_dt(prrr: RobotModel) -> None:
    qdot = np.array([0.1, -0.2, 0.3, -0.4])
    np.testing.assert_allclose(prrr.integrate(Q_START, qdot, 0.01), Q_START + 0.01 * qdot)


def test_task_axes_select_rows(prrr: RobotModel) -> None:
    full = RobotModel.from_urdf(PRRR_URDF, "ee", ["x", "y", "z"]).compute_terms(Q_START)
    swapped = RobotModel.from_urdf(PRRR_URDF, "ee", ["z", "x"]).compute_terms(Q_START)
    np.testing.assert_array_equal(swapped.J, full.J[[2, 0]])
    np.testing.assert_array_equal(swapped.x, full.x[[2, 0]])


def test_unknown_frame_lists_the_frames() -> None:
    with pytest.raises(ModelError, match=r"no frame 'tip'.*ee"):
        RobotModel.from_urdf(PRRR_URDF, "tip", ["x", "z"])


def test_missing_urdf_names_the_file(tmp_path) -> None:
    with pytest.raises(ModelError, match=r"nope\.urdf"):
        RobotModel.from_urdf(tmp_path / "nope.urdf", "ee", ["x"])


def test_broken_urdf_names_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(ModelError, match=r"bad\.urdf"):
        RobotModel.from_urdf(bad, "a", ["x"])


@pytest.mark.parametrize("axes", [["w"], [], ["x", "x"]])
def test_bad_task_axes(axes: list[str]) -> None:
    with pytest.raises(ModelError, match="task_axes"):
        RobotModel.from_urdf(PRRR_URDF, "ee", axes)
