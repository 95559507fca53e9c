"""The step loop: recorded arrays are consistent, feedback makes the error decay as exp(-K t),
bounds hold at every step, Ctrl-C keeps the steps done."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import Q_START, ROOT
from scipy.spatial.transform import Rotation

from prrr_pin import loop
from prrr_pin.config import load_config
from prrr_pin.experiment import build
from prrr_pin.limits import VelocityBox
from prrr_pin.loop import simulate
from prrr_pin.methods import Analytic, DriftQP, Energy, Status
from prrr_pin.model import RobotModel
from prrr_pin.trajectories import Line, Orientation, paper_circle

DT = 1e-3
FREE = np.full(4, np.inf)


def run(prrr, method, n_steps, q0=Q_START, K=0.0, limit=FREE, traj=None, **kw):
    traj = traj or paper_circle(prrr.frame_position(Q_START))
    box = VelocityBox(-limit, limit, DT, prrr.position_limits)
    return simulate(prrr, method, traj, q0, DT, n_steps, box, K, **kw)


def test_recorded_arrays_are_consistent(prrr: RobotModel) -> None:
    rec = run(prrr, Analytic(4, 2, Energy(1.0, 0.5, "mass")), 200)
    assert rec.t.shape == (201,) and rec.q.shape == (201, 4) and rec.qdot.shape == (200, 4)
    assert rec.x.shape == rec.x_des.shape == rec.xdot_des.shape == (201, 2)
    assert rec.status.shape == (200,) and rec.step_time.shape == (200, 5)
    np.testing.assert_allclose(rec.t[1] - rec.t[0], DT)
    np.testing.assert_allclose(rec.q[1:], rec.q[:-1] + DT * rec.qdot, atol=1e-15)
    for k in (0, 57, 200):
        np.testing.assert_allclose(rec.x[k], prrr.frame_position(rec.q[k]), atol=1e-15)
    assert np.all(rec.status == Status.SOLVED)
    assert np.all(rec.step_time >= 0) and np.all(rec.step_time[:, 2] > 0)  # solver time
    assert not rec.interrupted


def test_open_loop_pseudo_inverse_follows_the_paper_circle(prrr: RobotModel) -> None:
    n = round(2 * np.pi / DT)
    rec = run(prrr, Analytic(4, 2, Energy(1.0, 0.0, "identity")), n)
    error = np.linalg.norm(rec.x - rec.x_des, axis=1)
    assert error.max() < 5e-3  # Euler drift only, first order in dt
    np.testing.assert_allclose(rec.x[-1], rec.x[0], atol=5e-3)  # closed the circle


@pytest.mark.parametrize("K", [5.0, 20.0])
def test_feedback_error_decays_as_exp_minus_gain_times_t(prrr: RobotModel, K: float) -> None:
    """Task term dominating, no bound active: e' = -K e, so |e(t)| = |e0| exp(-K t)."""
    q0 = Q_START + np.array([0.0, 0.02, -0.03, 0.01])  # start off the path
    hold = Line(prrr.frame_position(Q_START), prrr.frame_position(Q_START), duration=1.0)
    energy = Energy(1.0, 0.0, "mass")  # no gravity term to pull against the task
    rec = run(prrr, DriftQP(4, 2, energy, 1e5), 300, q0=q0, K=K, traj=hold)
    assert np.all(rec.status == Status.SOLVED)
    error = np.linalg.norm(rec.x - rec.x_des, axis=1)
    assert error[0] > 0.01
    assert np.all(np.diff(error) < 0)
    rate = -np.diff(np.log(error)) / DT  # the decay rate, step by step
    np.testing.assert_allclose(rate, K, rtol=0.02)  # Euler's (1 - K dt)^k is within 1 %


def test_drift_qp_keeps_every_step_inside_the_box(prrr: RobotModel) -> None:
    limit = np.array([0.5, 1.0, 1.0, 1.0])
    rec = run(prrr, DriftQP(4, 2, Energy(1.0, 0.5, "mass"), 300.0), 1500, K=10.0, limit=limit)
    assert np.all(rec.qdot >= rec.qdot_min - 1e-9) and np.all(rec.qdot <= rec.qdot_max + 1e-9)
    assert np.all(np.abs(rec.qdot) <= limit + 1e-9)
    assert np.isclose(np.abs(rec.qdot).max(axis=0), limit, atol=1e-6).any()  # bounds do bite


def test_ctrl_c_keeps_the_steps_done(prrr: RobotModel) -> None:
    def stop_at_300(k: int) -> None:
        if k >= 300:
            raise KeyboardInterrupt

    rec = run(prrr, Analytic(4, 2, Energy()), 1000, on_progress=stop_at_300)
    assert rec.interrupted
    n = rec.n_steps
    assert 300 <= n < 1000
    assert rec.q.shape == (n + 1, 4) and rec.t.shape == (n + 1,) and rec.status.shape == (n,)
    np.testing.assert_allclose(rec.x[n], prrr.frame_position(rec.q[n]))


@pytest.fixture(scope="module")
def panda_turn():
    """Panda, fingers locked: hold the hand's centre and turn it 0.4 rad in 1 s; a function
    of the number of steps that runs it (fresh method and box each time)."""
    locked = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
    model, q0 = RobotModel.from_example_robot_data(
        "panda", "panda_hand_tcp", ["x", "y", "z"], orientation=True, locked_joints=locked
    )
    start = model.frame_pose(q0)
    goal = start[:3, :3] @ Rotation.from_rotvec([0.0, 0.0, 0.4]).as_matrix()
    hold = Line(start[:3, 3], start[:3, 3], duration=1.0)
    limit = model.velocity_limit

    def turn(n_steps: int):
        box = VelocityBox(-limit, limit, 0.002, model.position_limits)
        method = DriftQP(7, 6, Energy(1.0, 0.0, "mass"), task_weight=300.0)
        return simulate(model, method, hold, q0, 0.002, n_steps, box, 10.0,
                        orientation=Orientation(start[:3, :3], goal, 1.0))

    return model, start, goal, turn


def test_pose_task_reaches_a_goal_orientation_while_holding_position(panda_turn) -> None:
    """The error decays and the goal is reached (scipy's rotations, not Pinocchio's)."""
    model, start, goal, turn = panda_turn
    rec = turn(750)
    assert rec.orientation_error.shape == (751, 3)
    assert np.all(rec.status == Status.SOLVED)
    final = model.frame_pose(rec.q[-1])
    angle = np.linalg.norm(Rotation.from_matrix(goal.T @ final[:3, :3]).as_rotvec())
    assert angle < 1e-3 and np.linalg.norm(rec.orientation_error[-1]) == pytest.approx(angle)
    assert np.linalg.norm(final[:3, 3] - start[:3, 3]) < 1e-3
    turned = np.linalg.norm(Rotation.from_matrix(start[:3, :3].T @ final[:3, :3]).as_rotvec())
    assert turned == pytest.approx(0.4, abs=1e-3)


def test_a_reference_sampled_in_chunks_gives_the_same_run(panda_turn, monkeypatch) -> None:
    *_, turn = panda_turn
    whole = turn(40)  # one chunk
    monkeypatch.setattr(loop, "CHUNK", 7)  # 6 chunks, the last one short
    chunked = turn(40)
    for name in ("x_des", "xdot_des", "q", "qdot", "orientation_error"):
        np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name), err_msg=name)


def test_pose_task_needs_an_orientation_and_a_position_task_refuses_one(prrr) -> None:
    with pytest.raises(ValueError, match="pose task"):
        run(prrr, Analytic(4, 2, Energy(1.0, 0.0, "identity")), 10,
            orientation=Orientation(np.eye(3), np.eye(3)))


@pytest.mark.parametrize("config", ["drift_corrected", "panda_circle"])
def test_the_memory_a_run_needs_is_that_of_its_arrays(config: str) -> None:
    exp = build(load_config(ROOT / "configs" / f"{config}.yaml")[0])
    exp = build(exp.config.model_copy(update={
        "trajectory": exp.config.trajectory.model_copy(update={"duration": 0.1})}))
    rec = exp.run()
    arrays = [a for a in (*vars(rec).values(), *vars(rec.energy).values())
              if isinstance(a, np.ndarray)]
    model = exp.model
    needed = loop.Recording.bytes_needed(rec.n_steps, model.nq, model.nv, model.n_task,
                                         len(model.task_axes))
    assert needed == sum(a.nbytes for a in arrays)
