"""The least-energy motion of a path (prrr_pin.optimum) against oracles of its own: Pinocchio's
RNEA on the recorded motion, a rollout of ABA written here and its cost, perturbed controls,
and scipy's least squares on the same problem transcribed by hand."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import PRRR_URDF, Q_START
from scipy.optimize import least_squares

from prrr_pin.config import parse_config
from prrr_pin.errors import ConfigError, PrrrPinError
from prrr_pin.experiment import Experiment, build
from prrr_pin.optimum import DEFAULTS, check_crocoddyl, check_posable, solve_optimum

if subprocess.run([sys.executable, "-c", "import crocoddyl"], capture_output=True).returncode:
    pytest.skip("crocoddyl is optional: pip install -e '.[optimal]'", allow_module_level=True)


def circle(duration: float, dt: float = 0.001, **more) -> Experiment:
    """The paper's circle on the PRRR, for ``duration`` seconds."""
    data = {"robot": {"urdf": str(PRRR_URDF), "frame": "ee", "task_axes": ["x", "z"],
                      "q0": Q_START.tolist()},
            "ik": {"method": "drift_qp", "K": 10.0},
            "trajectory": {"type": "paper_circle", "dt": dt, "duration": duration}} | more
    return build(parse_config(data, "circle"))


@pytest.fixture(scope="module")
def short():
    """The first 0.3 s of the paper's circle, and its optimum."""
    exp = circle(0.3)
    optimum = solve_optimum(exp)
    exp.accounted(optimum.recording)
    return exp, optimum


def rollout(model: pin.Model, q0: np.ndarray, us: np.ndarray, dt: float
            ) -> tuple[np.ndarray, np.ndarray]:
    """q and v at every sample under torques ``us``, by ABA and semi-implicit Euler."""
    data = model.createData()
    q, v = [q0.copy()], [np.zeros(model.nv)]
    for u in us:
        a = pin.aba(model, data, q[-1], v[-1], u)
        v.append(v[-1] + a * dt)
        q.append(pin.integrate(model, q[-1], v[-1] * dt))
    return np.array(q), np.array(v)


def residuals(exp: Experiment, us: np.ndarray) -> np.ndarray:
    """The optimum's cost of torques ``us`` written out as 1/2 |r|^2: per step
    sqrt(dt) (tau / effort, sqrt(w_t) e, sqrt(w_l) B), and at the end (sqrt(w_t) e_N,
    sqrt(w_l) B_N), B the excess over the position and velocity limits."""
    model, dt = exp.robot.model, exp.config.trajectory.dt
    q, v = rollout(model, exp.q0, us, dt)
    data = model.createData()
    x_d = exp.tasks[0].reference(np.arange(len(q)) * dt)[0]
    frame = exp.tasks[0].frame_id
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    speed = model.velocityLimit
    rows = []
    for k in range(len(q)):
        pin.framesForwardKinematics(model, data, q[k])
        e = data.oMf[frame].translation[[0, 2]] - x_d[k]
        over = np.concatenate([np.maximum(q[k] - high, 0) + np.minimum(q[k] - low, 0),
                               np.maximum(v[k] - speed, 0) + np.minimum(v[k] + speed, 0)])
        node = [np.sqrt(DEFAULTS.tracking_weight) * e, np.sqrt(DEFAULTS.limit_weight) * over]
        if k < len(us):
            rows += [np.sqrt(dt) * part for part in [us[k] / model.effortLimit, *node]]
        else:
            rows += node
    return np.concatenate(rows)


def cost(exp: Experiment, us: np.ndarray) -> float:
    r = residuals(exp, us)
    return 0.5 * float(r @ r)


def test_the_recorded_motion_obeys_the_dynamics_and_the_limits(short) -> None:
    exp, optimum = short
    rec, tau, model = optimum.recording, optimum.torque, exp.robot.model
    dt = exp.config.trajectory.dt
    assert optimum.convergence.converged
    assert np.abs(rec.q[1:] - rec.q[:-1] - rec.qdot * dt).max() < 1e-14  # qd_k on [t_k, t_k+1]
    before = np.vstack([np.zeros(model.nv), rec.qdot[:-1]])
    data = model.createData()
    for k in range(rec.n_steps):  # tau_k = rnea(q_k, v_k, a_k), v_k = qd_k-1
        expected = pin.rnea(model, data, rec.q[k], before[k], (rec.qdot[k] - before[k]) / dt)
        assert tau[k] == pytest.approx(expected, rel=1e-8, abs=1e-8), k
    # the energy account's torques: the same motion, Coriolis at the step's mean velocity
    assert np.abs(rec.energy.torque - tau).max() < 0.01 * model.effortLimit.max()
    assert (np.abs(tau) <= model.effortLimit + 1e-9).all()
    over = np.abs(rec.qdot) - model.velocityLimit
    assert max(over.max(), 0.0) == pytest.approx(optimum.convergence.violation["velocity"])
    assert over.max() < 1e-3  # the barrier's give
    assert np.abs(rec.task_error).max() < 0.01  # the paper's circle within 1 cm


def test_its_cost_written_out_is_the_solvers_and_perturbations_raise_it(short) -> None:
    exp, optimum = short
    best = cost(exp, optimum.torque)
    assert best == pytest.approx(optimum.convergence.cost, rel=1e-9)
    rng = np.random.default_rng(7)
    n = optimum.torque.shape[0]
    s = np.linspace(0.0, 1.0, n)[:, None]
    effort = exp.robot.model.effortLimit
    for _ in range(8):  # smooth: a few low harmonics per joint
        wave = sum(rng.normal(size=4) * np.sin((j + 1) * np.pi * s + rng.uniform(0, np.pi))
                   for j in range(3))
        for size in (1e-3, 1e-2):
            moved = np.clip(optimum.torque + size * effort * wave, -effort, effort)
            assert cost(exp, moved) > best


def test_a_least_squares_solver_on_the_same_problem_finds_the_same_cost() -> None:
    """10 steps of 10 ms transcribed by hand: the torques as variables, the rollout and the
    residuals above, the effort limits as bounds, solved by scipy's trust-region reflective
    least squares from gravity compensation at q0, as crocoddyl starts."""
    exp = circle(0.1, dt=0.01)
    optimum = solve_optimum(exp)
    n, nv = optimum.torque.shape
    model = exp.robot.model
    effort = np.tile(model.effortLimit, n)  # variables tau / effort, of order 1
    hold = pin.rnea(model, model.createData(), exp.q0, np.zeros(nv), np.zeros(nv))
    found = least_squares(lambda z: residuals(exp, (z * effort).reshape(n, nv)),
                          np.tile(hold, n) / effort, bounds=(-1.0, 1.0), method="trf",
                          xtol=1e-12, ftol=1e-12, gtol=1e-12)
    assert found.status > 0  # converged, to one of its tolerances
    assert 0.5 * found.fun @ found.fun == pytest.approx(optimum.convergence.cost, rel=1e-3)


def test_what_it_cannot_pose_is_refused_in_one_line(short, tmp_path) -> None:
    exp, _ = short
    with pytest.raises(ConfigError, match=r"^--energy heat: one of joule, torque$"):
        check_posable(exp, replace(DEFAULTS, energy="heat"))
    with pytest.raises(ConfigError, match=r"^tracking_weight: 0.0 must be > 0$"):
        check_posable(exp, replace(DEFAULTS, tracking_weight=0.0))
    urdf = tmp_path / "prrr.urdf"  # the last joint without an effort limit
    urdf.write_text(PRRR_URDF.read_text().replace('effort="30"', 'effort="0"'))
    free = circle(0.01, robot={"urdf": str(urdf), "frame": "ee", "task_axes": ["x", "z"],
                               "q0": Q_START.tolist()})
    with pytest.raises(ConfigError, match=r"^--energy joule: joint 'q3' has no effort limit"):
        check_posable(free, DEFAULTS)
    check_posable(free, replace(DEFAULTS, energy="torque"))


def test_a_crocoddyl_that_crashes_beside_this_pin_is_refused_in_one_line(tmp_path,
                                                                         monkeypatch) -> None:
    """A crocoddyl built against another pin segfaults as a dynamics model is made: here a
    stand-in that does the same."""
    fake = tmp_path / "crocoddyl"
    fake.mkdir()
    (fake / "__init__.py").write_text(
        "import os, signal\n"
        "__version__ = '0.0'\n"
        "class StateMultibody:\n    def __init__(self, model): pass\n"
        "class ActuationModelFull:\n    nu = 0\n    def __init__(self, state): pass\n"
        "class CostModelSum:\n    def __init__(self, state, nu): pass\n"
        "class DifferentialActionModelFreeFwdDynamics:\n"
        "    def __init__(self, *args): os.kill(os.getpid(), signal.SIGSEGV)\n")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path), *sys.path]))
    with pytest.raises(PrrrPinError, match=r"^optimal: crocoddyl \S+ crashed \(SIGSEGV\) making "
                       r"a dynamics model beside pin \S+: .*\(crocoddyl 3.2.1, pin 4.0.0\)$"):
        check_crocoddyl()


def test_a_solve_that_would_not_fit_in_memory_is_refused_before_it_starts(tmp_path,
                                                                          capsys) -> None:
    """10^6 nodes: about 90 GB."""
    from prrr_pin.app.cli import main

    lines = Path("/proc/meminfo").read_text().splitlines()
    available = next(int(line.split()[1]) * 1024 for line in lines
                     if line.startswith("MemAvailable:"))
    if available > 100e9:
        pytest.skip("this machine could hold a million nodes")
    out = tmp_path / "optimum"
    command = ["optimal", "prrr:drift_corrected", "--set", "trajectory.duration=1000.0",
               "--out", str(out)]
    assert main(command) == 2
    err = capsys.readouterr().err
    assert err.startswith("prrr-pin: error: trajectory.duration: 1000000 steps need ")
    assert "of memory" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_ctrl_c_during_the_solve_writes_nothing(tmp_path) -> None:
    out = tmp_path / "optimum"
    process = subprocess.Popen(
        [sys.executable, "-m", "prrr_pin.app.cli", "optimal", "prrr:drift_corrected", "--set",
         "trajectory.duration=3.0", "--out", str(out), "--no-replay"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6.0)  # the check and the problem's nodes made: in the solve
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "Traceback" not in err and "not written" in err
    assert not out.exists()


def test_the_optimal_command_writes_a_run_folder_that_compare_takes(tmp_path) -> None:
    config = tmp_path / "circle.yaml"
    config.write_text(json.dumps({
        "robot": {"urdf": str(PRRR_URDF), "frame": "ee", "task_axes": ["x", "z"],
                  "q0": Q_START.tolist()},
        "ik": {"method": "drift_qp", "K": 10.0, "wt": 300.0},
        "objective": [{"type": "kinetic", "metric": "mass", "wk": 1.0},
                      {"type": "potential", "wp": 0.5}],
        "trajectory": {"type": "paper_circle", "dt": 0.002, "duration": 0.4}}))
    run = [sys.executable, "-m", "prrr_pin.app.cli"]
    done = subprocess.run([*run, "optimal", str(config), "--out", str(tmp_path / "optimum"),
                           "--no-replay"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "Box-FDDP converged in" in done.stdout
    summary = json.loads((tmp_path / "optimum" / "summary.json").read_text())
    assert summary["optimal"]["converged"] and summary["optimal"]["options"]["energy"] == "joule"
    joule = summary["metrics"]["energy"]["joule_losses"]
    assert joule == pytest.approx(summary["optimal"]["energy"], rel=0.02)  # account vs controls
    assert any("barrier" in note for note in summary["notes"])
    compared = subprocess.run([*run, "compare", str(tmp_path / "optimum"), str(config),
                               "--out", str(tmp_path / "side"), "--no-replay", "--quiet"],
                              capture_output=True, text=True, timeout=600)
    assert compared.returncode == 0, compared.stderr
    table = (tmp_path / "side" / "metrics.md").read_text().splitlines()
    assert "Joule losses / optimum's" in table[0]
    optimum_row = next(line for line in table if line.startswith("| optimum |"))
    assert "| optimum | joule |" in optimum_row
    own = next(line for line in table if line.startswith("| circle |"))
    ratio = float(own.split("|")[table[0].split("|").index(" Joule losses / optimum's ")])
    assert ratio > 1.0  # a greedy step pays more than the least-energy motion
    assert (tmp_path / "side" / "optimum" / "trajectory.npz").is_file()
