"""The three methods against independent oracles: the KKT system, numpy's pseudo-inverse,
cvxopt (the paper's solver), and scipy's linear programming for the scaling policy."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import cvxopt
import numpy as np
import pytest
from conftest import Q_START, ROOT, random_prrr_q
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, minimize

from prrr_pin.config import load_config, parse_config
from prrr_pin.experiment import Experiment, build
from prrr_pin.robot import Robot as RobotModel
from prrr_pin.step.methods import exact
from prrr_pin.step.methods.analytic import Analytic
from prrr_pin.step.methods.bounded_qp import BoundedQP
from prrr_pin.step.methods.drift_qp import DriftQP
from prrr_pin.step.methods.exact import box_least_squares
from prrr_pin.step.methods.prioritized import Prioritized
from prrr_pin.step.objective.kinetic import Kinetic
from prrr_pin.step.problem import Status, StepProblem
from prrr_pin.step.state import KinematicState

cvxopt.solvers.options["show_progress"] = False
cvxopt.solvers.options["abstol"] = 1e-11
cvxopt.solvers.options["reltol"] = 1e-11
cvxopt.solvers.options["feastol"] = 1e-11
WIDE = np.full(4, 1e3)


@dataclass(frozen=True)
class Energy:
    """The paper's weights: W = wk D or wk I, c = wp g (eq. 1)."""

    wk: float = 1.0
    wp: float = 0.0
    metric: str = "mass"


MASS = Energy(wk=1.0, wp=0.5, metric="mass")


@dataclass
class Terms:
    """What a step's problem is made from: the task rows J, D(q), g(q)."""

    J: np.ndarray
    D: np.ndarray
    g: np.ndarray


def terms_at(robot: RobotModel, q: np.ndarray) -> Terms:
    """The PRRR's terms at q: D, g, and the x, z rows of the end effector's Jacobian."""
    state = KinematicState(robot).update(q)
    J6 = state.frame(robot.frame_id("ee"))[1]
    return Terms(J6[[0, 2]].copy(), state.D.copy(), state.g.copy())


def random_terms(rng: np.random.Generator, n: int = 4, m: int = 2) -> Terms:
    R = rng.standard_normal((n, n))
    return Terms(J=rng.standard_normal((m, n)), D=R @ R.T + 0.5 * np.eye(n),
                 g=rng.standard_normal(n))


def metric(energy: Energy, terms: Terms) -> tuple[np.ndarray, np.ndarray]:
    n = terms.D.shape[0]
    W = energy.wk * (terms.D if energy.metric == "mass" else np.eye(n))
    return W, energy.wp * terms.g


def problem(terms: Terms, v, lower, upper, energy: Energy = MASS, wt: float = 300.0,
            n_in: int = 0) -> StepProblem:
    """The step problem of these terms (and ``n_in`` inequality rows), filled here in numpy."""
    m, n = terms.J.shape
    out = StepProblem(n, m, n_in)
    out.W, out.c = metric(energy, terms)
    out.J, out.v, out.lower, out.upper = terms.J, v, lower, upper
    out.set_weights(np.full(m, wt))
    return out


def solve(method, terms: Terms, v, lower, upper, energy: Energy = MASS, wt: float = 300.0):
    """(qdot, status, the result) of one step."""
    result = method.solve(problem(terms, v, lower, upper, energy, wt))
    return result.qdot.copy(), result.status, result


def kkt_solution(W, c, J, v) -> np.ndarray:
    """ERRATA eq. 7, solved directly: [[W, J^T], [J, 0]] [qd, lambda] = [-c, v]."""
    n, m = W.shape[0], J.shape[0]
    K = np.block([[W, J.T], [J, np.zeros((m, m))]])
    return np.linalg.solve(K, np.r_[-c, v])[:n]


def cvxopt_box_qp(P, q, lower, upper, *equality) -> dict:
    """min 1/2 x^T P x + q^T x in the box (and A x = b when ``equality`` is (A, b)), as the
    paper solved it (eq. 25-32): G = [I; -I], h = [qd_max; -qd_min]. cvxopt's answer dict."""
    n = P.shape[0]
    G = np.vstack([np.eye(n), -np.eye(n)])
    h = np.r_[upper, -lower]
    return cvxopt.solvers.qp(*(cvxopt.matrix(a) for a in (P, q, G, h, *equality)))


def cvxopt_qp(W, c, J, v, lower, upper) -> np.ndarray:
    """The bounded problem's optimum by cvxopt; by scipy's SLSQP where cvxopt stalls
    ("unknown": seed 79621 of the random box problems, 0.03 above the optimum)."""
    sol = cvxopt_box_qp(W, c, lower, upper, J, v)
    if sol["status"] == "optimal":
        return np.array(sol["x"]).ravel()
    fit = minimize(
        lambda x: 0.5 * x @ W @ x + c @ x, np.clip(0.0, lower, upper), jac=lambda x: W @ x + c,
        method="SLSQP", bounds=list(zip(lower, upper, strict=True)),
        constraints=[{"type": "eq", "fun": lambda x: J @ x - v, "jac": lambda x: J}],
        options={"ftol": 1e-15, "maxiter": 500},
    )
    assert fit.success
    return fit.x


def drift_problem(terms: Terms, v, wt: float) -> tuple[np.ndarray, np.ndarray]:
    """The drift QP's H = W + wt J^T J and f = c - wt J^T v (ERRATA eq. 33-38), energy MASS."""
    W, c = metric(MASS, terms)
    return W + wt * terms.J.T @ terms.J, c - wt * terms.J.T @ v


# -- analytic -------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("energy", [MASS, Energy(2.0, 0.0, "mass"), Energy(1.0, 0.3, "identity")])
def test_analytic_solves_the_kkt_system(prrr: RobotModel, seed: int, energy: Energy) -> None:
    rng = np.random.default_rng(seed)
    terms = terms_at(prrr, random_prrr_q(rng))
    v = rng.standard_normal(2)
    qdot, status = solve(Analytic(4, 2), terms, v, -WIDE, WIDE, energy)[:2]
    assert status == Status.SOLVED
    W, c = metric(energy, terms)
    np.testing.assert_allclose(qdot, kkt_solution(W, c, terms.J, v), atol=1e-10)
    np.testing.assert_allclose(terms.J @ qdot, v, atol=1e-10)


def test_analytic_matches_the_papers_closed_form(prrr: RobotModel) -> None:
    """ERRATA eq. 8-10 term by term: G = W^-1 J^T B, qd = G v - (I - G J) W^-1 c."""
    terms = terms_at(prrr, Q_START)
    v = np.array([-1.0, 0.0])
    W, c = metric(MASS, terms)
    Winv = np.linalg.inv(W)
    B = np.linalg.inv(terms.J @ Winv @ terms.J.T)
    G = Winv @ terms.J.T @ B
    expected = G @ v - (np.eye(4) - G @ terms.J) @ Winv @ c
    qdot, _ = solve(Analytic(4, 2), terms, v, -WIDE, WIDE, MASS)[:2]
    np.testing.assert_allclose(qdot, expected, atol=1e-12)


def test_the_null_space_term_moves_the_arm_down_the_potential(prrr: RobotModel) -> None:
    """ERRATA's sign: with v = 0 the joint velocity lowers U (g . qd < 0)."""
    terms = terms_at(prrr, Q_START)
    qdot, _ = solve(Analytic(4, 2), terms, np.zeros(2), -WIDE, WIDE, MASS)[:2]
    assert terms.g @ qdot < 0.0
    np.testing.assert_allclose(terms.J @ qdot, 0.0, atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_identity_metric_without_potential_is_the_pseudo_inverse(prrr: RobotModel, seed) -> None:
    rng = np.random.default_rng(seed)
    terms = terms_at(prrr, random_prrr_q(rng))
    v = rng.uniform(-2, 2, 2)
    qdot, status = solve(Analytic(4, 2), terms, v, -WIDE, WIDE, Energy(1.0, 0.0, "identity"))[:2]
    if status == Status.SOLVED:
        np.testing.assert_allclose(qdot, np.linalg.pinv(terms.J) @ v, atol=1e-9)


@pytest.mark.parametrize("q", [[0.0, np.pi / 2, 0.0, 0.0], [0.3, -np.pi / 2, 0.0, 0.0]])
def test_analytic_at_a_singular_configuration_is_damped_and_finite(prrr, q) -> None:
    """Arm straight up or down: the revolute joints cannot move the tip vertically."""
    terms = terms_at(prrr, np.array(q))
    for energy in (MASS, Energy(1.0, 0.0, "identity")):
        v = np.array([0.0, -1.0])
        qdot, status = solve(Analytic(4, 2), terms, v, -WIDE, WIDE, energy)[:2]
        assert status == Status.DAMPED
        assert np.all(np.isfinite(qdot))


def test_analytic_reports_a_metric_that_is_not_positive_definite() -> None:
    terms = random_terms(np.random.default_rng(0))
    terms.D = -terms.D
    qdot, status = solve(Analytic(4, 2), terms, np.ones(2), -WIDE, WIDE, MASS)[:2]
    assert status == Status.FAILED
    np.testing.assert_array_equal(qdot, 0.0)


@pytest.mark.parametrize("term", ["D", "J", "g"])
@pytest.mark.parametrize("make", [Analytic, BoundedQP, DriftQP, Prioritized])
def test_a_non_finite_term_fails_the_step_with_zero_velocity(make, term: str) -> None:
    terms = random_terms(np.random.default_rng(0))
    getattr(terms, term).flat[1] = np.nan
    qdot, status = solve(make(4, 2), terms, np.full(2, 0.1), -WIDE, WIDE)[:2]
    assert status == Status.FAILED
    np.testing.assert_array_equal(qdot, 0.0)


# -- bounded QP ------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
def test_qp_equals_analytic_where_no_bound_is_active(prrr: RobotModel, seed: int) -> None:
    rng = np.random.default_rng(seed)
    terms = terms_at(prrr, random_prrr_q(rng))
    v = rng.uniform(-1, 1, 2)
    expected, _ = solve(Analytic(4, 2), terms, v, -WIDE, WIDE, MASS)[:2]
    qdot, status = solve(BoundedQP(4, 2), terms, v, -WIDE, WIDE, MASS)[:2]
    assert status == Status.SOLVED
    np.testing.assert_allclose(qdot, expected, atol=1e-7)


def feasible_box_problem(seed: int):
    """A random QP with an active box, made feasible by construction."""
    rng = np.random.default_rng(seed)
    terms = random_terms(rng)
    upper = rng.uniform(0.2, 1.0, 4)
    lower = -rng.uniform(0.2, 1.0, 4)
    inside = rng.uniform(lower, upper)
    v = terms.J @ inside
    terms.g = terms.g * 5.0  # a strong linear term pushes the optimum onto the box
    return terms, v, lower, upper


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
@example(seed=17883252)  # proxsuite called this feasible problem infeasible
@example(seed=79621)  # cvxopt stalled on this one
def test_qp_agrees_with_cvxopt_and_meets_kkt_with_active_bounds(seed) -> None:
    terms, v, lower, upper = feasible_box_problem(seed)
    qdot, status = solve(BoundedQP(4, 2), terms, v, lower, upper, MASS)[:2]
    assert status == Status.SOLVED
    W, c = metric(MASS, terms)
    np.testing.assert_allclose(qdot, cvxopt_qp(W, c, terms.J, v, lower, upper), atol=1e-6)
    # KKT, multipliers recovered from qd alone: W qd + c + J^T y + z = 0, z on active bounds
    np.testing.assert_allclose(terms.J @ qdot, v, atol=1e-8)
    assert np.all(qdot >= lower - 1e-8) and np.all(qdot <= upper + 1e-8)
    at_upper = qdot >= upper - 1e-7
    at_lower = qdot <= lower + 1e-7
    active = at_upper | at_lower
    basis = np.hstack([terms.J.T, np.eye(4)[:, active]])
    mult, *_ = np.linalg.lstsq(basis, -(W @ qdot + c), rcond=None)
    np.testing.assert_allclose(basis @ mult, -(W @ qdot + c), atol=1e-6)
    z = np.zeros(4)
    z[active] = mult[2:]
    assert np.all(z[at_upper] >= -1e-6) and np.all(z[at_lower] <= 1e-6)  # complementarity, sign


def test_qp_scales_an_infeasible_command_along_its_direction(prrr: RobotModel) -> None:
    terms = terms_at(prrr, Q_START)
    limit = np.array([0.5, 1.0, 1.0, 1.0])
    v = np.array([-1.0, 0.0])  # the paper's command at t = 0: more than the box allows
    method = BoundedQP(4, 2)
    qdot, status, result = solve(method, terms, v, -limit, limit)
    assert status == Status.SCALED
    # largest feasible alpha, by scipy's LP: max alpha s.t. J qd = alpha v, box
    lp = linprog(
        np.r_[np.zeros(4), -1.0], A_eq=np.hstack([terms.J, -v[:, None]]), b_eq=np.zeros(2),
        bounds=[(-a, a) for a in limit] + [(0.0, 1.0)],
    )
    alpha = lp.x[-1]
    assert 0.5 < alpha < 1.0
    assert result.alpha == pytest.approx(alpha, abs=1e-5)
    np.testing.assert_allclose(terms.J @ qdot, result.alpha * v, atol=1e-7)
    assert np.all(np.abs(qdot) <= limit + 1e-9)
    # the next, feasible, step is solved again as posed
    qdot, status, result = solve(method, terms, 0.5 * v, -limit, limit)
    assert result.alpha == 1.0
    assert status == Status.SOLVED
    np.testing.assert_allclose(terms.J @ qdot, 0.5 * v, atol=1e-8)


def test_qp_without_a_feasible_box_fails_with_zero_velocity(prrr: RobotModel) -> None:
    terms = terms_at(prrr, Q_START)
    lower = np.array([0.1, 0.1, 0.1, 0.1])  # zero is outside the box: even alpha = 0 fails
    v = np.array([-1.0, 0.0])
    qdot, status = solve(BoundedQP(4, 2), terms, v, lower, lower + 0.01)[:2]
    assert status == Status.FAILED
    np.testing.assert_array_equal(qdot, 0.0)


def shortened(stem: str, duration: float, **ik: object) -> Experiment:
    config, _ = load_config(ROOT / "configs" / f"{stem}.yaml")
    return build(config.model_copy(update={
        "ik": config.ik.model_copy(update=ik),
        "trajectory": config.trajectory.model_copy(update={"duration": duration}),
    }))


def test_qp_scales_where_proxsuite_stalls_and_never_fails_a_feasible_step() -> None:
    """Tiago (example-robot-data), qp on a 5 cm circle: arm_1 sits at its lower limit, so the
    box excludes zero by 1e-10 and proxsuite's scaling QP runs to its cap (1395 of 1500 steps
    FAILED before); the exact route scales every such step to the largest alpha scipy's
    linprog finds for the recorded box."""
    config = parse_config({
        "robot": {"example_robot_data": "tiago_no_hand", "frame": "arm_tool_link",
                  "task_axes": ["x", "y", "z"]},
        "ik": {"method": "qp"},
        "trajectory": {"type": "circle", "radius": 0.05, "plane": ["x", "y"], "dt": 0.002,
                       "duration": 0.4},
    }, "tiago")
    exp = build(config)
    rec = exp.simulate()
    scaled = np.flatnonzero(rec.status == Status.SCALED)
    assert np.all(rec.status != Status.FAILED) and len(scaled) > 80
    for k in scaled[::10]:
        J, v = task_jacobian(exp, rec.q[k]), rec.xdot_des[k]
        lower, upper = rec.qdot_min[k], rec.qdot_max[k]
        lp = linprog(np.r_[np.zeros(len(lower)), -1.0], A_eq=np.column_stack([J, -v]),
                     b_eq=np.zeros(3), bounds=[*zip(lower, upper, strict=True), (0.0, 1.0)])
        assert lp.status == 0
        applied = J @ rec.qdot[k]
        alpha = applied @ v / (v @ v)
        np.testing.assert_allclose(applied, alpha * v, atol=1e-8)  # along the command
        assert lp.x[-1] * (1 - 1e-2) <= alpha <= lp.x[-1] + 1e-7
        assert np.all(rec.qdot[k] >= lower - 1e-9) and np.all(rec.qdot[k] <= upper + 1e-9)
    # past the first scaled step (proxsuite's own scaling QP), the alpha is linprog's
    k = scaled[-1]
    J, v = task_jacobian(exp, rec.q[k]), rec.xdot_des[k]
    lp = linprog(np.r_[np.zeros(12), -1.0], A_eq=np.column_stack([J, -v]), b_eq=np.zeros(3),
                 bounds=[*zip(rec.qdot_min[k], rec.qdot_max[k], strict=True), (0.0, 1.0)])
    assert (J @ rec.qdot[k]) @ v / (v @ v) == pytest.approx(lp.x[-1], abs=1e-7)


def task_jacobian(exp: Experiment, q: np.ndarray) -> np.ndarray:
    """J_e of the experiment's first task at q."""
    task = exp.tasks[0]
    state = KinematicState(exp.robot).update(q)
    return task.compute(state, task.reference(np.zeros(1)), 0)[1]


def run_of_steps(prrr: RobotModel, seed: int, n: int = 48):
    """Changing problems whose boxes are now slack, now tight: (terms, v, lower, upper)."""
    rng = np.random.default_rng(seed)
    for k in range(n):
        limit = np.array([0.5, 1.0, 1.0, 1.0]) * (10.0 if (k // 8) % 2 else 0.2)
        yield terms_at(prrr, random_prrr_q(rng)), rng.uniform(-0.4, 0.4, 2), -limit, limit


@pytest.mark.parametrize("energy", [MASS, Energy(1.0, 0.0, "identity")])
def test_qp_over_a_run_of_steps_matches_cvxopt(prrr: RobotModel, energy: Energy) -> None:
    """Warm starts, and steps that skip proxsuite (no bound active) between them, give the
    same answers as fresh solves."""
    method = BoundedQP(4, 2)
    skipped = []
    for terms, v, lower, upper in run_of_steps(prrr, 3):
        qdot, status, result = solve(method, terms, v, lower, upper, energy)
        skipped.append(method.inside_box)
        W, c = metric(energy, terms)
        if status == Status.SOLVED:
            np.testing.assert_allclose(qdot, cvxopt_qp(W, c, terms.J, v, lower, upper), atol=1e-6)
        else:
            assert status == Status.SCALED and not method.inside_box
            np.testing.assert_allclose(terms.J @ qdot, result.alpha * v, atol=1e-7)
    assert 5 < sum(skipped) < len(skipped) - 5  # both paths, many times each


# -- drift-corrected QP ------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), wt=st.sampled_from([1.0, 100.0, 1e4]))
def test_drift_qp_minimises_energy_plus_task_error(seed, wt) -> None:
    terms, v, lower, upper = feasible_box_problem(seed)
    v = v * 3.0
    qdot, status = solve(DriftQP(4, 2), terms, v, lower, upper, MASS, wt)[:2]
    assert status == Status.SOLVED
    H, f = drift_problem(terms, v, wt)
    sol = cvxopt_box_qp(H, f, lower, upper)
    if sol["status"] == "optimal":
        expected = np.array(sol["x"]).ravel()
    else:  # cvxopt stalls on some stiff (wt = 1e4) problems: scipy's L-BFGS-B as the oracle
        fit = minimize(
            lambda x: 0.5 * x @ H @ x + f @ x, np.clip(0.0, lower, upper), jac=lambda x: H @ x + f,
            bounds=list(zip(lower, upper, strict=True)), method="L-BFGS-B",
            options={"ftol": 1e-15, "gtol": 1e-12},
        )
        expected = fit.x
    np.testing.assert_allclose(qdot, expected, atol=1e-6)


def test_drift_qp_over_a_run_of_steps_matches_cvxopt(prrr: RobotModel) -> None:
    """Each step of a run with a tight box against cvxopt: the face guess settles every one
    of these steps without proxsuite (no solver iterations), its face (the bounds the answer
    lies on) changing from step to step."""
    method, wt = DriftQP(4, 2), 300.0
    faces = []
    for terms, v, lower, upper in run_of_steps(prrr, 5):
        sol = cvxopt_box_qp(*drift_problem(terms, v, wt), lower, upper)
        assert sol["status"] == "optimal"
        qdot, status, result = solve(method, terms, v, lower, upper, MASS, wt)
        assert status == Status.SOLVED and result.iterations == 0
        np.testing.assert_allclose(qdot, np.array(sol["x"]).ravel(), atol=1e-6)
        faces.append((*(qdot <= lower + 1e-9), *(qdot >= upper - 1e-9)))
    assert sum(a != b for a, b in itertools.pairwise(faces)) > 10


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_box_qp_is_solved_to_cvxopts_optimum(seed: int) -> None:
    """drift_qp on a box QP of its own (W = H, c = g, a task row of zeros) against cvxopt:
    the face guess, from no bound held, moves face by face to the optimum, or proxsuite
    decides where it does not settle; the answer is the optimum either way."""
    rng = np.random.default_rng(seed)
    R = rng.standard_normal((5, 5))
    H, g = R @ R.T + 0.1 * np.eye(5), 3.0 * rng.standard_normal(5)
    lower, upper = -rng.uniform(0.1, 1.0, 5), rng.uniform(0.1, 1.0, 5)
    best = np.array(cvxopt_box_qp(H, g, lower, upper)["x"]).ravel()
    step = StepProblem(5, 1)
    step.W, step.c, step.lower, step.upper = H, g, lower, upper
    result = DriftQP(5, 1).solve(step)
    assert result.status == Status.SOLVED
    np.testing.assert_allclose(result.qdot, best, atol=1e-6)


def test_drift_qp_with_a_heavy_task_weight_tracks_v(prrr: RobotModel) -> None:
    terms = terms_at(prrr, Q_START)
    v = np.array([0.2, -0.3])
    qdot, _ = solve(DriftQP(4, 2), terms, v, -WIDE, WIDE, MASS, 1e6)[:2]
    np.testing.assert_allclose(terms.J @ qdot, v, atol=1e-4)


def test_box_least_squares_is_the_drift_qps_optimum() -> None:
    """The exact route of the drift QP against cvxopt, with one joint's box a single point."""
    for seed in range(10):
        terms, v, lower, upper = feasible_box_problem(seed)
        lower[2] = upper[2] = 0.5 * (lower[2] + upper[2])
        W, c = metric(MASS, terms)
        qdot = box_least_squares(W, c, terms.J, 3.0 * v, np.full(2, 100.0), lower, upper)
        sol = cvxopt_box_qp(*drift_problem(terms, 3.0 * v, 100.0), lower, upper)
        assert sol["status"] == "optimal"
        np.testing.assert_allclose(qdot, np.array(sol["x"]).ravel(), atol=1e-6)


def test_drift_qp_with_a_stiff_task_weight_never_fails() -> None:
    """wt = 1e12 on the paper's circle (1632 of 2000 steps FAILED before): every step solved,
    each answer optimal by its projected gradient (zero on free joints, pointing out of the
    box on the bounded ones, relative to the gradient's scale)."""
    exp = shortened("drift_corrected", 0.5, wt=1e12)
    rec = exp.simulate()
    assert np.all(rec.status == Status.SOLVED)
    for k in range(0, rec.n_steps, 50):
        terms = terms_at(exp.robot, rec.q[k])
        v = rec.xdot_des[k] + 10.0 * (rec.x_des[k] - rec.x[k])
        H, f = drift_problem(terms, v, 1e12)
        qdot, lower, upper = rec.qdot[k], rec.qdot_min[k], rec.qdot_max[k]
        grad = H @ qdot + f
        tol = 1e-7 * (np.abs(H) @ np.abs(qdot) + np.abs(f))
        at_lower, at_upper = qdot <= lower + 1e-9, qdot >= upper - 1e-9
        free = ~(at_lower | at_upper)
        assert np.all(np.abs(grad[free]) <= tol[free])
        assert np.all(grad[at_lower] >= -tol[at_lower]) and np.all(grad[at_upper] <= tol[at_upper])
    assert np.abs(rec.x - rec.x_des).max() < 2e-3


# -- prioritized ---------------------------------------------------------------------------
def closest_by_cvxopt(J, v, lower, upper) -> np.ndarray:
    """Stage 1's task velocity, independently: min 1/2 |J qd - v|^2 in the box (cvxopt)."""
    sol = cvxopt_box_qp(J.T @ J, -J.T @ v, lower, upper)
    assert sol["status"] in ("optimal", "unknown")
    return J @ np.array(sol["x"]).ravel()


def lexicographic_by_faces(W, c, J, v, lower, upper) -> np.ndarray:
    """Both stages of the prioritized method by trying every face of the box (each joint free,
    at its lower or at its upper bound; 3^n faces), sharing no code with it. Stage 1: on each
    face the free joints' least squares (lstsq), kept where they lie in the box; w = J qd of
    the least residual (unique: the residual is strictly convex in J qd). Every qd in the box
    with J qd = w then lies on the bounds that the residual's gradient G = J^T (w - v) pushes
    into (G > 0 at a lower bound, < 0 at an upper: leaving one raises the residual). Stage 2:
    on each face that holds those, the KKT system [[W_ff, J_f^T], [J_f, 0]] of min energy
    s.t. J qd = w (lstsq: J_f may lack rank), kept where its answer lies in the box and meets
    J qd = w to 1e-12; the least energy of those. (Without holding them, a face that misses w
    by 1e-12 can pass for feasible with an answer 1e-9 off: w lies on the boundary of what
    the box can give.)"""
    n, m = W.shape[0], J.shape[0]
    faces = [np.array(sides) for sides in itertools.product((0, 1, 2), repeat=n)]
    best = np.inf
    for sides in faces:
        free, qdot = sides == 0, np.where(sides == 1, lower, upper).astype(float)
        if free.any():
            qdot[free] = np.linalg.lstsq(J[:, free], v - J[:, ~free] @ qdot[~free],
                                         rcond=None)[0]
        if np.all(qdot >= lower) and np.all(qdot <= upper):
            residual = np.linalg.norm(J @ qdot - v)
            if residual < best:
                best, w = residual, J @ qdot
    G = J.T @ (w - v)
    pushed = np.where(G > 1e-8, 1, np.where(G < -1e-8, 2, 0))
    least, answer = np.inf, None
    for sides in faces:
        if np.any((pushed > 0) & (sides != pushed)):
            continue
        free, qdot = sides == 0, np.where(sides == 1, lower, upper).astype(float)
        f = np.flatnonzero(free)
        if f.size:
            K = np.block([[W[np.ix_(f, f)], J[:, f].T], [J[:, f], np.zeros((m, m))]])
            rhs = np.r_[-(c[f] + W[np.ix_(f, ~free)] @ qdot[~free]), w - J[:, ~free] @ qdot[~free]]
            qdot[f] = np.linalg.lstsq(K, rhs, rcond=None)[0][: f.size]
        if (np.abs(J @ qdot - w).max() <= 1e-12 and np.all(qdot >= lower)
                and np.all(qdot <= upper) and energy(W, c, qdot) < least):
            least, answer = energy(W, c, qdot), qdot
    return answer


def energy(W, c, qdot) -> float:
    return float(0.5 * qdot @ W @ qdot + c @ qdot)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_prioritized_is_the_qp_where_the_task_is_feasible(seed) -> None:
    terms, v, lower, upper = feasible_box_problem(seed)
    qdot, status = solve(Prioritized(4, 2), terms, v, lower, upper)[:2]
    assert status == Status.SOLVED
    W, c = metric(MASS, terms)
    np.testing.assert_allclose(qdot, cvxopt_qp(W, c, terms.J, v, lower, upper), atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), reach=st.sampled_from([2.0, 5.0, 50.0]))
def test_prioritized_tracks_as_closely_as_the_box_allows_then_saves_energy(seed, reach) -> None:
    """An infeasible command: the residual is the box's least (cvxopt on |J qd - v|^2), and
    among the joint velocities with that task velocity the energy is the least (cvxopt)."""
    terms, v, lower, upper = feasible_box_problem(seed)
    v = reach * v + 1.0  # past what the box can give
    qdot, status = solve(Prioritized(4, 2), terms, v, lower, upper)[:2]
    w = closest_by_cvxopt(terms.J, v, lower, upper)
    assert np.all(qdot >= lower - 1e-9) and np.all(qdot <= upper + 1e-9)
    residual = np.linalg.norm(terms.J @ qdot - v)
    if np.linalg.norm(w - v) < 1e-7:  # feasible after all
        assert status == Status.SOLVED
        return
    assert status == Status.LIMITED
    assert residual == pytest.approx(np.linalg.norm(w - v), abs=1e-6)
    np.testing.assert_allclose(terms.J @ qdot, w, atol=1e-5)
    W, c = metric(MASS, terms)
    sol = cvxopt_box_qp(W, c, lower, upper, terms.J, J_w := terms.J @ qdot)
    if sol["status"] == "optimal":  # on a face with no interior cvxopt may report "unknown"
        best = np.array(sol["x"]).ravel()
        assert np.linalg.norm(terms.J @ best - J_w) < 1e-7
        assert energy(W, c, qdot) <= energy(W, c, best) + 1e-6
    # exact on its face: the two stages solved on every face of the box
    np.testing.assert_allclose(qdot, lexicographic_by_faces(W, c, terms.J, v, lower, upper),
                               atol=1e-9)


def test_prioritized_on_the_shipped_config_matches_the_independent_lexicographic_pair() -> None:
    """configs/prioritized.yaml, first 2.5 s: at sampled steps where the box cannot give v,
    stage 1 by cvxopt and stage 2 by cvxopt give the recorded joint velocity."""
    exp = shortened("prioritized", 2.5)
    rec = exp.simulate()
    limited = np.flatnonzero(rec.status == Status.LIMITED)
    assert limited.size > 100 and np.all(rec.status != Status.FAILED)
    task, state = exp.tasks[0], KinematicState(exp.robot)
    checked = 0
    for k in limited[::40]:
        state.update(rec.q[k])
        e, J, ff = task.compute(state, task.reference(rec.t[k : k + 1]), 0)
        v, lower, upper = ff - task.gain * e, rec.qdot_min[k], rec.qdot_max[k]
        w = closest_by_cvxopt(J, v, lower, upper)
        assert np.linalg.norm(J @ rec.qdot[k] - v) == pytest.approx(np.linalg.norm(w - v),
                                                                   abs=1e-6)
        W, c = state.D, 0.5 * state.g
        sol = cvxopt_box_qp(W, c, lower, upper, J, J @ rec.qdot[k])
        if sol["status"] == "optimal":
            np.testing.assert_allclose(rec.qdot[k], np.array(sol["x"]).ravel(), atol=1e-5)
            checked += 1
        np.testing.assert_allclose(
            rec.qdot[k], lexicographic_by_faces(W, c, J, v, lower, upper), atol=1e-9)
    assert checked >= 5


@pytest.mark.parametrize("make", [Analytic, BoundedQP, DriftQP, Prioritized])
def test_a_step_of_the_wrong_size_is_refused_by_name(prrr: RobotModel, make) -> None:
    """A problem's arrays keep their shapes (an array of another is refused by the key it was
    given for), and a method refuses a problem of other sizes than its own."""
    terms, box = terms_at(prrr, Q_START), np.ones(4)
    method = make(4, 2)
    for v, lower, upper, key in ((np.ones(3), -box, box, r"v: shape \(3\), the problem's is "
                                  r"\(2\)"), (np.ones(2), -box[:3], box, "lower"),
                                 (np.ones(2), -box, np.ones((4, 2)), "upper")):
        with pytest.raises(ValueError, match=f"StepProblem.{key}"):
            solve(method, terms, v, lower, upper)
    wide = Terms(np.hstack([terms.J, terms.J]), np.eye(8), np.zeros(8))  # 8 joints, not 4
    with pytest.raises(ValueError, match=r"built for 4 joints, 2 task rows and 0 inequality "
                       r"rows; the problem has W \(8, 8\)"):
        solve(method, wide, np.ones(2), -np.ones(8), np.ones(8))
    assert solve(method, terms, np.full(2, 0.01), -box, box)[1] == Status.SOLVED


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Kinetic(wk=0.0), "wk"),
        (lambda: Kinetic(metric="euclid"), "metric"),
        (lambda: StepProblem(4, 2).set_weights(np.array([300.0, 0.0])), "task weights"),
        (lambda: BoundedQP(4, 2).solve(StepProblem(4, 2, n_in=1)), r"C \(1, 4\)"),
        (lambda: Analytic(4, 2, n_in=1), "analytic knows no limits"),
    ],
)
def test_bad_parameters_are_refused(make, match) -> None:
    with pytest.raises(ValueError, match=match):
        make()


def with_rows(seed: int):
    """A feasible random box problem with two general inequality rows l <= C qd <= u that
    cut through the box (both sides finite on one row, one side on the other)."""
    terms, v, lower, upper = feasible_box_problem(seed)
    rng = np.random.default_rng(seed + 1)
    C = rng.standard_normal((2, 4))
    inside = np.linalg.lstsq(terms.J, v, rcond=None)[0]  # J inside = v, maybe off the box
    middle = C @ np.clip(inside, lower, upper)
    low = np.array([middle[0] - 0.05, -np.inf])
    high = np.array([middle[0] + 0.05, middle[1] + 0.01])
    return terms, v, lower, upper, (C, low, high)


def cvxopt_with_rows(P, q, lower, upper, rows, *equality) -> dict:
    C, low, high = rows
    n = P.shape[0]
    below, above = np.isfinite(low), np.isfinite(high)
    G = np.vstack([np.eye(n), -np.eye(n), -C[below], C[above]])
    h = np.r_[upper, -lower, -low[below], high[above]]
    return cvxopt.solvers.qp(*(cvxopt.matrix(a) for a in (P, q, G, h, *equality)))


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("make", [BoundedQP, DriftQP, Prioritized])
def test_general_inequality_rows_are_met_and_the_answer_is_cvxopts(make, seed: int) -> None:
    """The three QP methods with rows as the torque limits give them, against cvxopt: the
    bounded problem where J qd = v is feasible with the rows, the drift QP always."""
    terms, v, lower, upper, rows = with_rows(seed)
    method = make(4, 2, n_in=2)
    step = problem(terms, v, lower, upper, n_in=2)
    step.C, step.l, step.u = rows
    result = method.solve(step)
    C, low, high = rows
    W, c = metric(MASS, terms)
    if make is DriftQP:
        sol = cvxopt_with_rows(*drift_problem(terms, v, 300.0), lower, upper, rows)
    else:
        sol = cvxopt_with_rows(W, c, lower, upper, rows, terms.J, v)
    if sol["status"] != "optimal":  # J qd = v infeasible with these rows
        assert make is not DriftQP and result.status in (Status.SCALED, Status.LIMITED)
    else:
        assert result.status == Status.SOLVED
        np.testing.assert_allclose(result.qdot, np.array(sol["x"]).ravel(), atol=1e-6)
    assert np.all(C @ result.qdot >= low - 1e-8) and np.all(C @ result.qdot <= high + 1e-8)
    assert np.all(result.qdot >= lower - 1e-9) and np.all(result.qdot <= upper + 1e-9)


@pytest.mark.parametrize("seed", range(12))
def test_a_step_like_the_last_is_solved_on_its_active_set_and_is_cvxopts(seed: int) -> None:
    """The drift QP along slowly changing problems with rows: after a solved step the next
    is first solved with the last answer's active rows and bounds held (proxsuite runs only
    where that answer fails its checks), and every answer is cvxopt's."""
    terms, v, lower, upper, rows = with_rows(seed)
    method, (C, low, high) = DriftQP(4, 2, n_in=2), rows
    skipped = held = 0  # steps with a row or a bound active; those proxsuite did not solve
    for k in range(20):
        moved = v + 0.002 * k * np.array([1.0, -0.5])
        step = problem(terms, moved, lower, upper, n_in=2)
        step.C, step.l, step.u = rows
        result = method.solve(step)
        sol = cvxopt_with_rows(*drift_problem(terms, moved, 300.0), lower, upper, rows)
        assert result.status == Status.SOLVED and sol["status"] == "optimal"
        np.testing.assert_allclose(result.qdot, np.array(sol["x"]).ravel(), atol=1e-6)
        x = result.qdot
        active = (np.abs(np.r_[C @ x - low, C @ x - high, x - lower, x - upper]) < 1e-7).any()
        held += bool(active)
        skipped += bool(active and result.iterations == 0)
    # proxsuite on the first step and where the active set changed (ten of the twelve seeds
    # hold a row or a bound on every step, two none)
    assert skipped >= held - 3


@pytest.mark.parametrize("seed", range(6))
def test_a_held_row_given_twice_goes_to_proxsuite_and_is_cvxopts(seed: int) -> None:
    """An equality row (l = u, a contact's) given twice, the second scaled by 3: the last
    active set's solve finds the held rows dependent and leaves every step to proxsuite,
    whose answer is cvxopt's with the row once, as an equality."""
    terms, v, lower, upper, (C, _, _) = with_rows(seed)
    row = C[:1]
    held = float(row[0] @ (0.5 * (lower + upper)))  # met inside the box: feasible
    method = DriftQP(4, 2, n_in=2)
    for k in range(6):
        moved = v + 0.002 * k * np.array([1.0, -0.5])
        step = problem(terms, moved, lower, upper, n_in=2)
        bound = held * np.array([1.0, 3.0])
        step.C, step.l, step.u = np.vstack([row, 3.0 * row]), bound, bound
        result = method.solve(step)
        once = (row, np.array([-np.inf]), np.array([np.inf]))  # no inequality row
        sol = cvxopt_with_rows(*drift_problem(terms, moved, 300.0), lower, upper, once, row,
                               np.array([held]))
        assert result.status == Status.SOLVED and sol["status"] == "optimal"
        assert result.iterations > 0
        np.testing.assert_allclose(result.qdot, np.array(sol["x"]).ravel(), atol=1e-6)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("make", [BoundedQP, DriftQP, Prioritized])
def test_rows_without_a_bound_leave_the_answer_as_it_is(make, seed: int) -> None:
    """Rows with l = -inf and u = inf (a far pair's) stay out of proxsuite: each step's answer
    is the one of the problem without them, whichever rows are free from step to step."""
    terms, v, lower, upper, (C, low, high) = with_rows(seed)
    rng = np.random.default_rng(seed)
    wide, narrow = make(4, 2, n_in=4), make(4, 2, n_in=2)
    for free in ([False, False], [True, False], [False, True], [True, True], [False, False]):
        bounded = ~np.array(free)
        step = problem(terms, v, lower, upper, n_in=4)
        step.C = np.vstack([C, rng.standard_normal((2, 4))])
        step.l = np.r_[np.where(bounded, low, -np.inf), -np.inf, -np.inf]
        step.u = np.r_[np.where(bounded, high, np.inf), np.inf, np.inf]
        alone = problem(terms, v, lower, upper, n_in=2)
        alone.C, alone.l, alone.u = step.C[:2], step.l[:2], step.u[:2]
        ours, theirs = wide.solve(step), narrow.solve(alone)
        assert ours.status == theirs.status
        np.testing.assert_allclose(ours.qdot, theirs.qdot, atol=1e-9)


def scaled_steps(scaling: str):
    """bounded_qp with the given scaling policy: per SCALED step (J, v, box, qdot, alpha,
    W, c), from the recorded arrays."""
    exp = shortened("bounded_qp", 2 * np.pi, scaling=scaling)
    rec = exp.simulate()
    assert np.all(rec.status != Status.FAILED)
    task, state = exp.tasks[0], KinematicState(exp.robot)
    for k in np.flatnonzero(rec.status == Status.SCALED):
        state.update(rec.q[k])
        e, J, ff = task.compute(state, task.reference(rec.t[k : k + 1]), 0)
        yield (J, ff - task.gain * e, rec.qdot_min[k], rec.qdot_max[k], rec.qdot[k],
               rec.alpha[k], state.D, 0.5 * state.g)


def largest_alpha(J, v, lower, upper) -> float:
    lp = linprog(np.r_[np.zeros(J.shape[1]), -1.0], A_eq=np.column_stack([J, -v]),
                 b_eq=np.zeros(J.shape[0]), bounds=[*zip(lower, upper, strict=True), (0, 1)])
    assert lp.status == 0
    return float(lp.x[-1])


def test_exact_scaling_applies_the_largest_feasible_alpha_at_every_scaled_step() -> None:
    count = 0
    for J, v, lower, upper, qdot, alpha, *_ in scaled_steps("exact"):
        assert alpha == pytest.approx(largest_alpha(J, v, lower, upper), abs=1e-7)
        np.testing.assert_allclose(J @ qdot, alpha * v, atol=1e-8)
        count += 1
    assert count > 1000


def test_smooth_scalings_shortfall_is_within_its_bound_at_every_scaled_step() -> None:
    """alpha* - alpha <= eps (E*(alpha*) - E(qd)), eps = 1e-3: alpha* by scipy's linprog,
    E*(alpha*) the least energy at alpha* by cvxopt (a hair inside, where the face has no
    interior); measured, the shortfall stays below 0.9 %."""
    count, worst = 0, 0.0
    for J, v, lower, upper, qdot, alpha, W, c in scaled_steps("smooth"):
        best = largest_alpha(J, v, lower, upper)
        sol = cvxopt_box_qp(W, c, lower, upper, J, best * (1 - 1e-9) * v)
        if sol["status"] != "optimal":
            continue
        least = energy(W, c, np.array(sol["x"]).ravel())
        assert best - alpha <= 1e-3 * (least - energy(W, c, qdot)) + 1e-6
        worst = max(worst, best - alpha)
        count += 1
    assert count > 1000 and 0.0 < worst < 0.009


@pytest.mark.parametrize("offset, taken", [(0.0, True), (1e-3, False)])
def test_slsqp_stopping_at_its_precision_is_taken_where_its_point_meets_the_rows(
        monkeypatch, offset: float, taken: bool) -> None:
    """SLSQP's exit mode 8 (no descent left at its precision) keeps its point where that point
    meets the box and the rows, and only there. Against a second solver: cvxopt's optimum of
    min 1/2 |x - (1, 1)|^2 s.t. x0 + x1 <= 1 in the box [-2, 2]^2."""
    H, g = np.eye(2), -np.ones(2)
    rows = (np.array([[1.0, 1.0]]), np.array([-np.inf]), np.array([1.0]))
    lower, upper = -2 * np.ones(2), 2 * np.ones(2)
    optimum = np.array(cvxopt.solvers.qp(
        cvxopt.matrix(H), cvxopt.matrix(g), cvxopt.matrix(np.vstack([rows[0], np.eye(2),
                                                                     -np.eye(2)])),
        cvxopt.matrix(np.array([1.0, 2, 2, 2, 2])), options={"show_progress": False})["x"]).ravel()
    real = exact.optimize.minimize

    def stops_at_precision(*args, **kwargs):
        result = real(*args, **kwargs)
        result.success, result.status, result.x = False, 8, result.x + offset
        return result

    monkeypatch.setattr(exact.optimize, "minimize", stops_at_precision)
    found = exact.active_set_qp(H, g, lower, upper, np.zeros(2), None, rows)
    if taken:
        np.testing.assert_allclose(found, optimum, atol=1e-6)
    else:
        assert found is None  # 2e-3 over the row: refused
