"""The preview method (prrr_pin.step.methods.preview) against the drift-corrected step it
generalises and against its horizon's QP, condensed here by hand from the stages' parts and
solved by cvxopt."""

from __future__ import annotations

import cvxopt
import numpy as np
import pytest
import yaml
from conftest import PRRR_URDF, ROOT

from prrr_pin.config import parse_config
from prrr_pin.experiment import Experiment, build
from prrr_pin.step import loop
from prrr_pin.step.state import KinematicState

cvxopt.solvers.options["show_progress"] = False
cvxopt.solvers.options["abstol"] = 1e-12
cvxopt.solvers.options["reltol"] = 1e-12


def circle(duration: float, limits: list | None = None, **ik) -> Experiment:
    data = yaml.safe_load((ROOT / "configs" / "drift_corrected.yaml").read_text())
    data["robot"]["urdf"] = str(PRRR_URDF)
    data["ik"].update(ik)
    data["trajectory"]["duration"] = duration
    if limits is not None:
        data["limits"] = limits
    return build(parse_config(data, "preview"))


def test_one_stage_is_the_drift_corrected_step() -> None:
    drift = circle(1.0).simulate()
    preview = circle(1.0, method="preview", stages=1).simulate()
    assert np.array_equal(preview.q, drift.q)
    assert np.array_equal(preview.status, drift.status)


def stage(exp: Experiment, q: np.ndarray, previous: np.ndarray, sample: int, reference):
    """Stage parts as the docs give them: task rows J, v = ff - K e, W and c of the objective
    terms, and the URDF's velocity box."""
    state = KinematicState(exp.robot).update(q).set_step(previous, exp.config.trajectory.dt)
    e, J, ff = exp.tasks[0].compute(state, reference, sample)
    kinetic, potential = exp.objective.terms
    s, A = kinetic.quadratic(state)
    r, b = potential.linear(state)
    return J, ff - exp.tasks[0].gain * e, s * A, r * b


def horizon_qp(exp: Experiment, q0: np.ndarray, previous: np.ndarray, k: int,
               plan: np.ndarray, stages: int, stride: int, reference) -> np.ndarray:
    """The horizon's answer z: stage j at the state the plan predicts after j stages of S
    samples, its rows J_j qd_j + K J_j S dt sum_i<j qd_i = v_j + K J_j S dt sum_i<j plan_i,
    in the velocity box."""
    nv, dt = exp.robot.nv, exp.config.trajectory.dt
    length = [stride] * stages
    offset = [j * stride for j in range(stages)]
    K, w = exp.tasks[0].gain, exp.tasks[0].weight
    qs, rows, targets, Ws, cs = [q0], [], [], [], []
    for j in range(stages):
        if j:
            qs.append(exp.robot.integrate(qs[-1], plan[j - 1], length[j - 1] * dt))
        before = previous if j == 0 else plan[j - 1]
        J, v, W, c = stage(exp, qs[j], before, k + offset[j], reference)
        row = np.zeros((J.shape[0], stages * nv))
        row[:, j * nv:(j + 1) * nv] = J
        for i in range(j):
            row[:, i * nv:(i + 1) * nv] = K[:, None] * J * dt * length[i]
            v = v + K * (J @ plan[i]) * dt * length[i]
        rows.append(row)
        targets.append(v)
        Ws.append(W)
        cs.append(c)
    Jt, vt = np.vstack(rows), np.concatenate(targets)
    from scipy.linalg import block_diag

    H = block_diag(*Ws) + w * Jt.T @ Jt
    g = np.concatenate(cs) - w * Jt.T @ vt
    speed = np.tile(exp.robot.velocity_limit, stages)
    G = np.vstack([np.eye(stages * nv), -np.eye(stages * nv)])
    h = np.concatenate([speed, speed])
    found = cvxopt.solvers.qp(cvxopt.matrix(H), cvxopt.matrix(g), cvxopt.matrix(G),
                              cvxopt.matrix(h))
    assert found["status"] == "optimal"
    return np.array(found["x"]).reshape(stages, nv)


@pytest.mark.parametrize(("stages", "stride"), [(3, 1), (3, 4)])
def test_each_step_solves_the_horizons_qp(stages: int, stride: int) -> None:
    """Three steps of the compiled loop against the QP of the horizon built here, the plan
    carried from step to step as the method's docs say."""
    exp = circle(0.05, [{"type": "velocity"}], method="preview", stages=stages, stride=stride)
    dt, nv = exp.config.trajectory.dt, exp.robot.nv
    t = np.arange(80) * dt
    task = exp.tasks[0]
    reference = task.reference(t)
    core = loop.pipeline(exp.robot, exp.tasks, exp.objective, exp.limits, exp.method)
    core.set_reference(0, *[np.ascontiguousarray(a) for a in reference])
    q, previous, plan = exp.q0.copy(), np.zeros(nv), np.zeros((stages, nv))
    for k in range(3):
        z = horizon_qp(exp, q, previous, k, plan, stages, stride, reference)
        result = core.step(q, previous, dt, k)
        assert result.qdot == pytest.approx(z[0], abs=1e-7), k
        # the next plan: each stage 1/S of the way to the next, the last held
        plan = np.vstack([z[:-1] + (z[1:] - z[:-1]) / stride, z[-1:]])
        previous = result.qdot.copy()
        q = exp.robot.integrate(q, previous, dt)


def test_its_keys_are_checked_in_one_line() -> None:
    from prrr_pin.errors import ConfigError

    with pytest.raises(ConfigError, match=r"ik\.stages"):
        circle(0.01, method="preview", stages=0)
    floor = [{"type": "velocity"}, {"type": "collision", "obstacles": [
        {"type": "halfspace", "normal": [0.0, 0.0, 1.0], "offset": -1.4}]}]
    with pytest.raises(ConfigError, match=r"limits\[1\]: preview takes no collision limit: "
                                          r"its rows keep each pair's last witnesses"):
        circle(0.01, floor, method="preview")
