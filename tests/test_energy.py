"""The energy account against oracles that share no code with it: kinetic and potential energy,
the objective and Lagrange's inverse dynamics built from yourdfpy's kinematics (tests/oracles.py),
the paper's Jacobian, numpy's pseudo-inverse, and the work-energy theorem."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from conftest import PRRR_URDF, ROOT, paper_jacobian
from oracles import (
    G0,
    center_of_mass,
    gravity,
    inverse_dynamics,
    load_robot,
    mass_matrix,
    potential_energy,
)

from prrr_pin.app.results import contact_metrics
from prrr_pin.config import load_config, parse_config
from prrr_pin.experiment import Experiment, build
from prrr_pin.step import energy
from prrr_pin.step.energy import account, energy_metrics
from prrr_pin.step.problem import Status
from prrr_pin.step.recording import EnergyRecord, Recording

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))
#: the oracle robot of each shipped config
ROBOT_OF = {"ur5_circle": "ur5", "panda_circle": "panda"}


@cache
def run_of(stem: str, duration: float | None = None, urdf: Path | None = None
           ) -> tuple[Experiment, Recording]:
    """A shipped config run in process (shortened to ``duration`` [s], on another ``urdf``)."""
    config, _ = load_config(ROOT / "configs" / f"{stem}.yaml")
    if duration is not None:
        trajectory = config.trajectory.model_copy(update={"duration": duration})
        config = config.model_copy(update={"trajectory": trajectory})
    if urdf is not None:
        config = config.model_copy(update={"robot": config.robot.model_copy(update={"urdf": urdf})})
    exp = build(config)
    return exp, exp.run()


def terms(exp: Experiment) -> tuple[Any, float]:
    """The kinetic term's options of an experiment and its potential term's weight (0 without
    one)."""
    kinetic, = (term for term in exp.config.objective if term.type == "kinetic")
    return kinetic, sum(term.wp for term in exp.config.objective if term.type == "potential")


def sampled(n: int) -> list[int]:
    return [0, 1, n // 2, n - 1]


@pytest.mark.parametrize("stem", ["case1_pseudoinverse", "case2_energy", "ur5_circle",
                                  "panda_circle"])
def test_kinetic_energy_objective_and_potential_match_the_oracle(stem: str) -> None:
    exp, rec = run_of(stem, 0.2)
    robot, record = load_robot(ROBOT_OF.get(stem, "prrr")), rec.energy
    kinetic, wp = terms(exp)
    assert record is not None
    for k in sampled(rec.n_steps):
        q, qdot = rec.q[k], rec.qdot[k]
        D = mass_matrix(robot, q)
        W = D if kinetic.metric == "mass" else np.eye(robot.model.nv)
        T = 0.5 * qdot @ D @ qdot
        assert record.kinetic_energy[k] == pytest.approx(T, rel=1e-6, abs=1e-9)
        objective = 0.5 * kinetic.wk * qdot @ W @ qdot + wp * gravity(robot, q) @ qdot
        assert record.objective[k] == pytest.approx(objective, rel=1e-6, abs=1e-9)
    for k in [*sampled(rec.n_steps), rec.n_steps]:
        assert record.potential_energy[k] == pytest.approx(potential_energy(robot, rec.q[k]),
                                                         rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("stem", ["case2_energy", "ur5_circle", "panda_circle"])
def test_torques_match_lagranges_equations(stem: str) -> None:
    """tau_k at v_k = (qd_k-1 + qd_k)/2, a_k = (qd_k - qd_k-1)/dt, qd_-1 = 0, against
    D a + (dD/dt) v - 1/2 d(v^T D v)/dq + g from the oracle's D(q) and U(q)."""
    exp, rec = run_of(stem, 0.2)
    robot, dt, record = load_robot(ROBOT_OF.get(stem, "prrr")), exp.config.trajectory.dt, rec.energy
    assert record is not None
    for k in sampled(rec.n_steps):
        before = rec.qdot[k - 1] if k > 0 else np.zeros(robot.model.nv)
        v, a = 0.5 * (before + rec.qdot[k]), (rec.qdot[k] - before) / dt
        tau = inverse_dynamics(robot, rec.q[k], v, a)
        # the oracle differentiates the kinematics twice (steps H = 1e-6, then 1e-4): its own
        # rounding noise is about 1e-6 of the largest torque (two calls at one state differed
        # by 1.5e-6 of it, yourdfpy's cached poses)
        scale = 1e-5 * max(np.abs(tau).max(), 1.0)
        np.testing.assert_allclose(record.torque[k], tau, rtol=0, atol=scale)
        assert record.power[k] == pytest.approx(tau @ v, rel=1e-5, abs=scale)


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_work_energy_theorem_holds_on_every_shipped_config(config: Path) -> None:
    """sum P dt = T at the end + U(end) - U(start), to the discretisation: within 0.1 % of the
    work that flowed either way (measured here: 4e-4 at most, on case2_energy)."""
    exp, rec = run_of(config.stem)
    dt, record = exp.config.trajectory.dt, rec.energy
    assert record is not None and not rec.interrupted
    m = energy_metrics(rec, dt, exp.robot.joint_names, exp.robot.effort_limit)
    gross = float(np.abs(record.power).sum() * dt)
    assert gross > 1.0  # the run moved the arm
    assert abs(m["work"] - (m["kinetic_final"] + m["potential_change"])) <= 1e-3 * gross
    # the metrics are the arrays' sums and extremes
    assert m["work"] == pytest.approx(record.power.sum() * dt)
    assert m["kinetic_integral"] == pytest.approx(record.kinetic_energy.sum() * dt)
    assert m["kinetic_final"] == record.kinetic_energy[-1]
    assert m["potential_change"] == record.potential_energy[-1] - record.potential_energy[0]
    assert m["work"] <= m["positive_work"]
    assert m["start_velocity_jump"] == np.abs(rec.qdot[0]).max()
    assert list(m["torque_peak"].values()) == list(np.abs(record.torque).max(axis=0))
    # what positive work and the Joule losses sum, step by step, joint by joint
    before = np.vstack([np.zeros((1, rec.qdot.shape[1])), rec.qdot[:-1]])
    drawn = np.maximum(record.torque * 0.5 * (before + rec.qdot), 0.0)
    limited = np.isfinite(exp.robot.effort_limit)
    losses = (record.torque[:, limited] / exp.robot.effort_limit[limited]) ** 2
    assert m["positive_work"] == pytest.approx(drawn.sum() * dt, rel=1e-12)
    assert m["joule_losses"] == (pytest.approx(losses.sum() * dt, rel=1e-12) if limited.any()
                                 else None)
    actuated = energy_metrics(rec, dt, exp.robot.joint_names, exp.robot.effort_limit,
                              exp.robot.actuated)
    assert actuated["positive_work"] == pytest.approx(
        drawn[:, exp.robot.actuated].sum() * dt, rel=1e-12)


def test_the_mass_metric_spends_the_least_kinetic_energy() -> None:
    """case2_no_potential (mass metric, wp = 0) against numpy's pseudo-inverse of the paper's
    J at the same q for the same v: never more kinetic energy (the oracle's D), often less."""
    exp, rec = run_of("case2_no_potential")
    assert exp.config.ik.K == 0.0  # open loop: v is the desired velocity
    robot, record = load_robot("prrr"), rec.energy
    assert record is not None
    saved = []
    for k in range(0, rec.n_steps, 500):
        q, qdot, v = rec.q[k], rec.qdot[k], rec.xdot_des[k]
        J = paper_jacobian(q)
        assert rec.status[k] == Status.SOLVED
        np.testing.assert_allclose(J @ qdot, v, atol=1e-9)
        D = mass_matrix(robot, q)
        pinv = np.linalg.pinv(J) @ v
        T_pinv = 0.5 * pinv @ D @ pinv
        assert record.kinetic_energy[k] <= T_pinv * (1 + 1e-6)
        saved.append(1.0 - record.kinetic_energy[k] / T_pinv)
    assert max(saved) > 0.2  # the metric made a difference


def test_the_identity_metric_spends_the_least_squared_joint_speed() -> None:
    """The converse on case1_pseudoinverse (identity metric): its objective 1/2 |qd|^2 is never
    above the mass-metric solution's, whose kinetic energy is never above its own."""
    exp, rec = run_of("case1_pseudoinverse")
    assert exp.config.ik.K == 0.0 and terms(exp)[1] == 0.0
    robot, record = load_robot("prrr"), rec.energy
    assert record is not None
    for k in range(0, rec.n_steps, 500):
        q, v = rec.q[k], rec.xdot_des[k]
        J = paper_jacobian(q)
        assert rec.status[k] == Status.SOLVED
        D = mass_matrix(robot, q)
        Dinv_Jt = np.linalg.solve(D, J.T)
        by_mass = Dinv_Jt @ np.linalg.solve(J @ Dinv_Jt, v)
        assert record.objective[k] <= 0.5 * by_mass @ by_mass * (1 + 1e-9)
        assert record.kinetic_energy[k] >= 0.5 * by_mass @ D @ by_mass * (1 - 1e-6)


def test_effort_ratio_against_the_urdf_limits_and_none_without_them(tmp_path: Path) -> None:
    exp, rec = run_of("case2_energy", 0.2)
    m = energy_metrics(rec, 1e-3, exp.robot.joint_names, exp.robot.effort_limit)
    assert rec.energy is not None
    peak = np.abs(rec.energy.torque).max(axis=0)
    assert m["effort_ratio_peak"] == pytest.approx((peak / [200.0, 100.0, 60.0, 30.0]).max())
    unlimited = tmp_path / "prrr.urdf"
    text = PRRR_URDF.read_text()
    for effort in ("200", "100", "60", "30"):
        text = text.replace(f'effort="{effort}"', 'effort="0"')
    unlimited.write_text(text)
    exp, rec = run_of("case2_energy", 0.2, unlimited)
    assert np.all(np.isinf(exp.robot.effort_limit))
    m = energy_metrics(rec, 1e-3, exp.robot.joint_names, exp.robot.effort_limit)
    assert m["effort_ratio_peak"] is None and m["torque_peak"]["q1"] == pytest.approx(peak[1])


def test_the_account_is_the_same_chunk_by_chunk(monkeypatch) -> None:
    exp, rec = run_of("drift_corrected", 0.05)
    dt = exp.config.trajectory.dt
    whole = account(exp.robot, rec, exp.objective, dt)
    monkeypatch.setattr(energy, "CHUNK", 7)  # 50 steps: 8 chunks, the last one short
    chunked = account(exp.robot, rec, exp.objective, dt)
    for name in EnergyRecord.PER_SAMPLE + EnergyRecord.PER_STEP:
        np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name))


def test_an_empty_run_has_an_empty_account() -> None:
    exp, rec = run_of("case1_pseudoinverse", 0.2)
    empty = rec.truncated(0)
    empty.energy = account(exp.robot, empty, exp.objective, 1e-3)
    assert empty.energy.torque.shape == (0, 4) and empty.energy.potential_energy.shape == (1,)
    m = energy_metrics(empty, 1e-3, exp.robot.joint_names, exp.robot.effort_limit)
    assert m["work"] == m["kinetic_peak"] == m["potential_change"] == 0.0


def test_a_posture_term_keeps_the_panda_near_its_start_and_reports_its_value() -> None:
    """panda_circle with the posture term: the arm ends nearer q0 than without, tracks within
    the shipped run's error, and the objective's value holds the term's weight/2 |qd - gain
    (q0 - q)|^2 (q0 - q: the Panda's joints are all revolute with limits) besides the
    kinetic and potential terms (the latter from the oracle's g)."""
    plain = build(load_config(ROOT / "configs" / "panda_circle.yaml")[0])
    data = plain.config.model_dump(mode="json")
    data["objective"].append({"type": "posture", "weight": 0.2, "gain": 2.0})
    held = build(parse_config(data, "posture"))
    without, rec = plain.run(), held.run()
    distance = [np.linalg.norm(r.q[-1] - plain.q0) for r in (without, rec)]
    assert distance[1] < 0.2 * distance[0]
    error = [np.linalg.norm(r.x - r.x_des, axis=1).max() for r in (without, rec)]
    assert error[1] <= error[0]
    q, qdot, record, (kinetic, wp) = rec.q[:-1], rec.qdot, rec.energy, terms(held)
    off = qdot - 2.0 * (held.q0 - q)
    posture = 0.5 * 0.2 * np.einsum("ki,ki->k", off, off)
    robot = load_robot("panda")
    for k in (0, 700, 2000):
        expected = (kinetic.wk * record.kinetic_energy[k] + wp * gravity(robot, q[k]) @ qdot[k]
                    + posture[k])
        assert record.objective[k] == pytest.approx(expected, rel=1e-5, abs=1e-6)


def python_dynamics(robot, q, qdot, velocity, acceleration):
    """T, U, g, tau and P = tau^T v along recorded steps by Pinocchio's calls from Python, one
    step at a time, and U at the sample after the last step."""
    model, data = robot.model, robot.model.createData()
    n = len(qdot)
    T, U, g, tau = np.empty(n), np.empty(n + 1), np.empty((n, model.nv)), np.empty((n, model.nv))
    for k in range(n):
        T[k] = pin.computeKineticEnergy(model, data, q[k], qdot[k])
        U[k] = pin.computePotentialEnergy(model, data)
        g[k] = pin.computeGeneralizedGravity(model, data, q[k])
        tau[k] = pin.rnea(model, data, q[k], velocity[k], acceleration[k])
    pin.forwardKinematics(model, data, q[n])
    U[n] = pin.computePotentialEnergy(model, data)
    return T, U, g, tau, np.array([t @ v for t, v in zip(tau, velocity, strict=True)])


@pytest.mark.parametrize("stem", ["drift_corrected", "panda_circle"])
def test_the_motion_dynamics_are_pinocchios_from_python(stem: str) -> None:
    """The energy account's loops over the steps, in the core, against the same Pinocchio
    calls from Python (the Panda with its fingers locked): T, U and g along the samples, and
    tau and P of the steps, qd_-1 = 0, given in two parts (the second after the first's last
    velocity)."""
    exp = build(load_config(ROOT / "configs" / f"{stem}.yaml")[0])
    rec = exp.simulate()
    dt, n, nv = exp.config.trajectory.dt, rec.n_steps, exp.robot.nv
    v = 0.5 * (np.vstack([np.zeros(nv), rec.qdot[:-1]]) + rec.qdot)
    a = np.diff(np.vstack([np.zeros(nv), rec.qdot]), axis=0) / dt
    dynamics = energy.motion_dynamics(exp.robot)
    T, U, g = np.empty(n), np.empty(n + 1), np.empty((n, nv))
    dynamics.states_along(rec.q, rec.qdot, T, U, g)
    tau, power, forces = np.empty((n, nv)), np.empty(n), np.empty((n, 0))
    half = n // 2
    dynamics.account(rec.q[:half], rec.qdot[:half], np.zeros(nv), dt, tau[:half], power[:half],
                     forces[:half])
    dynamics.account(rec.q[half:-1], rec.qdot[half:], rec.qdot[half - 1], dt, tau[half:],
                     power[half:], forces[half:])
    slow = python_dynamics(exp.robot, rec.q, rec.qdot, v, a)
    for got, want in zip((T, U, g, tau, power), slow, strict=True):
        assert np.abs(got - want).max() <= 1e-12 * max(1.0, np.abs(want).max())


@cache
def whole_body(stem: str = "solo12_squat", **changes: Any) -> tuple[Experiment, Recording]:
    """A shipped whole-body config, its trajectory section changed by ``changes``, run."""
    data = load_config(ROOT / "configs" / f"{stem}.yaml")[0].model_dump()
    data["trajectory"] |= changes
    exp = build(parse_config(data, stem))
    return exp, exp.run()


@pytest.mark.parametrize(("stem", "robot", "swing"), [("solo12_squat", "solo12", 1.0),
                                                      ("talos_sway", "talos", 10.0)])
def test_the_contact_forces_are_newton_eulers(stem: str, robot: str, swing: float) -> None:
    """The held feet's forces, summed (the force rows of each, 3 a point foot, 6 a flat one),
    against m (c'' + g0 e_z), c'' the central second differences of yourdfpy's centre of mass
    along the recorded q: what the ground must supply (the steps' accelerations and the
    differences of their motion agree to O(dt) where the accelerations jump, at the sway's
    start). With them taken off, the base's rows of tau are zero (no actuator there)."""
    exp, rec = whole_body(stem)
    dt, oracle = exp.config.trajectory.dt, load_robot(robot)
    ks = np.arange(1, rec.n_steps, 97)
    c = [center_of_mass(oracle, rec.q[k + i]) for k in ks for i in (-1, 0, 1)]
    c = np.array(c).reshape(len(ks), 3, 3)
    acceleration = (c[:, 2] - 2 * c[:, 1] + c[:, 0]) / dt**2
    mass = sum(link.inertial.mass for link in oracle.urdf.link_map.values()
               if link.inertial is not None)
    held = rec.contacts
    forces = held.contact_force[ks].reshape(len(ks), len(held.contact_frames), -1)[:, :, :3]
    np.testing.assert_allclose(forces.sum(axis=1),
                               mass * (acceleration + np.array([0.0, 0.0, G0])),
                               atol=1e-5 * mass * G0)  # 1e-5 of the weight
    assert np.ptp(forces.sum(axis=1)[:, 2]) > swing  # the motion's accelerations show
    assert np.abs(rec.energy.torque[:, :6]).max() < 1e-9 * mass


def test_a_squat_that_needs_the_ground_to_pull_is_flagged_per_step() -> None:
    """Down faster than free fall (A/2 (2 pi / T)^2 = 15.8 m/s^2 > g0): the feet's summed
    normal force is below zero on exactly those steps, and the summary counts them."""
    _, rec = whole_body(period=0.25, duration=0.5)
    normal = rec.contacts.normal_force().sum(axis=1)
    pulling = normal < 0.0
    assert 0 < pulling.sum() < rec.n_steps
    summary = contact_metrics(rec.contacts, rec.t)
    assert summary["ground_pull_steps"] == int(pulling.sum())
    assert summary["normal_force_total_min"] == pytest.approx(normal.min())
    _, calm = whole_body()
    assert contact_metrics(calm.contacts, calm.t)["ground_pull_steps"] == 0


@pytest.mark.parametrize("name", ["drift_corrected", "preview_circle", "solo12_squat"])
def test_the_loop_s_energies_are_the_ones_computed_along_the_steps(name) -> None:
    """T, U and g the step loop records from its kinematic state (the preview's put back at
    q_k after it looked ahead) give the account that Pinocchio's kinetic energy, potential
    energy and gravity along the steps give, to rounding."""
    exp = build(load_config(ROOT / "configs" / f"{name}.yaml", {"trajectory.duration": 0.5})[0])
    rec = exp.simulate()
    assert rec.at_steps is not None and rec.at_steps.kinetic.shape == (rec.n_steps,)
    from_loop = account(exp.robot, rec, exp.objective, exp.config.trajectory.dt, exp.contacts)
    assert rec.at_steps is None  # taken
    along = account(exp.robot, rec, exp.objective, exp.config.trajectory.dt, exp.contacts)
    for field in ("kinetic_energy", "potential_energy", "objective", "torque", "power"):
        np.testing.assert_allclose(getattr(from_loop, field), getattr(along, field),
                                   rtol=1e-12, atol=1e-12, err_msg=field)
