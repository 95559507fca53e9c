"""The step loop: recorded arrays are consistent, feedback makes the error decay as exp(-K t),
bounds hold at every step, Ctrl-C keeps the steps done."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import Q_START

from prrr_pin.limits import VelocityBox
from prrr_pin.loop import simulate
from prrr_pin.methods import Analytic, DriftQP, Energy, Status
from prrr_pin.model import RobotModel
from prrr_pin.trajectories import Line, paper_circle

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
    assert rec.status.shape == rec.solve_time.shape == (200,)
    np.testing.assert_allclose(rec.t[1] - rec.t[0], DT)
    np.testing.assert_allclose(rec.q[1:], rec.q[:-1] + DT * rec.qdot, atol=1e-15)
    for k in (0, 57, 200):
        np.testing.assert_allclose(rec.x[k], prrr.frame_position(rec.q[k]), atol=1e-15)
    assert np.all(rec.status == Status.SOLVED) and np.all(rec.solve_time > 0)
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
