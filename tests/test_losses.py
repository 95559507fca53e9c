"""The motors' Joule losses as an objective term (prrr_pin.step.objective.losses) against
Pinocchio's RNEA, finite differences of its value, and what a run with it spends."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import PRRR_URDF, ROOT

from prrr_pin.config import parse_config
from prrr_pin.errors import ConfigError
from prrr_pin.experiment import build
from prrr_pin.native import core
from prrr_pin.robot import Robot
from prrr_pin.step.objective.losses import Losses
from prrr_pin.step.state import KinematicState

DT = 0.004


def losses_by_rnea(model: pin.Model, r: np.ndarray, wl: float, q: np.ndarray,
                   before: np.ndarray, qdot: np.ndarray, dt: float) -> float:
    """wl sum_i r_i tau_i^2, tau = rnea(q, qd_prev, (qd - qd_prev) / dt)."""
    tau = pin.rnea(model, model.createData(), q, before, (qdot - before) / dt)
    return wl * float(r @ tau**2)


@pytest.mark.parametrize("seed", range(4))
def test_its_parts_are_the_quadratic_of_the_step_torques_losses(prrr: Robot, seed: int) -> None:
    """1/2 qd^T W qd + c^T qd differs from the losses by the same constant at every qd, and
    its gradient W qd + c is the losses' by central differences."""
    rng = np.random.default_rng(seed)
    r, wl = rng.uniform(0.5, 2.0, prrr.nv) / prrr.effort_limit**2, 3.0
    term = Losses(prrr, r, wl)
    q = prrr.configuration(rng.uniform(-1.0, 1.0, prrr.nv))
    before = rng.normal(size=prrr.nv)
    state = KinematicState(prrr).update(q).set_step(before, DT)
    s, A = term.quadratic(state)
    rate, b = term.linear(state)
    W, c = s * A, rate * b

    def value(qd: np.ndarray) -> float:
        return losses_by_rnea(prrr.model, r, wl, q, before, qd, DT)

    offsets = []
    for _ in range(5):
        qd = rng.normal(size=prrr.nv)
        offsets.append(value(qd) - (0.5 * qd @ W @ qd + c @ qd))
        h = 1e-6
        gradient = [(value(qd + h * e) - value(qd - h * e)) / (2 * h) for e in np.eye(prrr.nv)]
        assert W @ qd + c == pytest.approx(gradient, rel=1e-6, abs=1e-6 * np.abs(gradient).max())
    assert np.ptp(offsets) < 1e-9 * max(abs(o) for o in offsets)


def test_its_recorded_value_is_the_steps_losses(prrr: Robot) -> None:
    rng = np.random.default_rng(3)
    n = 6
    q = np.array([prrr.configuration(rng.uniform(-1, 1, prrr.nv)) for _ in range(n)])
    qdot = rng.normal(size=(n, prrr.nv))
    before = np.vstack([np.zeros(prrr.nv), qdot[:-1]])
    r = 1.0 / prrr.effort_limit**2
    expected = [losses_by_rnea(prrr.model, r, 2.0, q[k], before[k], qdot[k], DT)
                for k in range(n)]
    got = np.empty(n)
    core.objective_along(prrr.core_model, [Losses(prrr, r, 2.0)], q, qdot, np.zeros(prrr.nv), DT,
                         got)
    assert got == pytest.approx(expected, rel=1e-10)


def drift_corrected(duration: float, *terms: dict) -> dict:
    data = yaml.safe_load((ROOT / "configs" / "drift_corrected.yaml").read_text())
    data["robot"]["urdf"] = str(PRRR_URDF)
    data["objective"] += list(terms)
    data["trajectory"]["duration"] = duration
    return data


def test_a_run_with_it_has_lower_joule_losses() -> None:
    """The paper's circle, drift-corrected, with and without the term (its first second)."""
    from prrr_pin.app.outputs import summarize

    spent = []
    for terms in ([], [{"type": "losses", "wl": 1.0}]):
        exp = build(parse_config(drift_corrected(1.0, *terms), "losses"))
        rec = exp.run()
        spent.append(summarize(exp, rec, 0.0)["metrics"]["energy"]["joule_losses"])
    assert spent[1] < 0.9 * spent[0]
    # the account's objective: wk/2 qd^T D qd + wp g^T qd + the losses of the step's torque
    model, data = exp.robot.model, exp.robot.model.createData()
    r = 1.0 / exp.robot.effort_limit**2
    for k in (0, 1, 500, rec.n_steps - 1):
        q, qd = rec.q[k], rec.qdot[k]
        before = rec.qdot[k - 1] if k else np.zeros(4)
        expected = (0.5 * qd @ pin.crba(model, data, q) @ qd
                    + 0.5 * pin.computeGeneralizedGravity(model, data, q) @ qd
                    + losses_by_rnea(model, r, 1.0, q, before, qd, 0.001))
        assert rec.energy.objective[k] == pytest.approx(expected, rel=1e-9), k


def test_its_keys_are_checked_in_one_line(tmp_path) -> None:
    bad = drift_corrected(0.01, {"type": "losses", "r": [1.0, 2.0]})
    with pytest.raises(ConfigError, match=r"objective\[2\]\.r: \[1.0, 2.0\]: one weight >= 0 "
                                          r"per joint \(q0, q1, q2, q3\)"):
        build(parse_config(bad, "losses"))
    urdf = tmp_path / "prrr.urdf"
    urdf.write_text(PRRR_URDF.read_text().replace('effort="60"', 'effort="0"'))
    free = drift_corrected(0.01, {"type": "losses"})
    free["robot"]["urdf"] = str(urdf)
    with pytest.raises(ConfigError, match=r"objective\[2\]\.r: joint 'q2' has no effort limit"):
        build(parse_config(free, "losses"))
