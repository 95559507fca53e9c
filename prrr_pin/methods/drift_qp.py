"""The paper's drift-corrected form (eq. 33-38, ERRATA): the tasks as weighted least-squares
terms, so the box never makes the problem infeasible."""

from __future__ import annotations

import time

import numpy as np

from ..problem import Status, StepProblem, StepResult
from . import MethodBase, linalg, optimize
from .proxsuite_qp import (
    ProxsuiteQP,
    active_set_qp,
    box_qp_on_face,
    dense_qp,
    finite,
    rows_of,
)

_clock = time.perf_counter


class DriftQP(MethodBase, ProxsuiteQP):
    """The tasks as least-squares terms, each row r weighted by w_r (its task's weight):

        min 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd   s.t.  box

    i.e. the objective plus sum_r w_r/2 (J_r qd - v_r)^2. The weight [wt] sets how hard tracking
    is pushed against the objective terms: too small and gravity wins (the arm sags off the
    path), too large and the problem is stiff near singular configurations (the joint
    velocities chatter) and costs solver iterations. README: measured trade-off on the paper's
    circle. H is positive definite: each step starts from the bounds active in the last
    answer and moves face by face to the optimum's, one Cholesky solve a face
    (:func:`~prrr_pin.methods.proxsuite_qp.box_qp_on_face`, -H^-1 g with none held);
    proxsuite solves the step only where that does not settle (on the paper's circle, no
    step in 6283). In the box alone
    the problem always has a solution: where proxsuite stops short on it (a stiff H, wt of
    1e12), :func:`box_least_squares` finds it; with general inequality rows (torque limits),
    which may leave no solution, scipy's SLSQP
    (:func:`~prrr_pin.methods.proxsuite_qp.active_set_qp`) is that route.
    """

    name = "drift_qp"

    def __init__(self, nv: int, m: int, n_in: int = 0):
        MethodBase.__init__(self, nv, m, n_in)
        ProxsuiteQP.__init__(self, dense_qp(nv, 0, n_in), guesses_active_set=True)
        self._weighted_J = np.zeros((m, nv))
        self._weighted_v = np.zeros(m)

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        J, v, wt, out = problem.J, problem.v, problem.weight, self.result
        lower, upper, rows = problem.lower, problem.upper, rows_of(problem)
        if wt is not None:  # one weight for every row
            # BLAS: dgemm(alpha, a, b, beta, c) = alpha op(a) b + beta c, dgemv alike
            H = linalg.blas.dgemm(wt, J, J, 1.0, problem.W, trans_a=True)  # W + wt J^T J
            g = linalg.blas.dgemv(-wt, J, v, 1.0, problem.c, trans=True)  # c - wt J^T v
        else:
            np.multiply(problem.weights[:, None], J, out=self._weighted_J)
            np.multiply(problem.weights, v, out=self._weighted_v)
            blas = linalg.blas
            H = blas.dgemm(1.0, self._weighted_J, J, 1.0, problem.W, trans_a=True)
            g = blas.dgemv(-1.0, J, self._weighted_v, 1.0, problem.c, trans=True)
        self.solver_time = 0.0
        self.iterations = 0
        if self.try_unbounded:  # from the last answer's active bounds (none: -H^-1 g)
            start = _clock()
            qdot = box_qp_on_face(H, g, lower, upper, self.at_lower, self.at_upper)
            self.solver_time = _clock() - start
            if self.bypassed(qdot is not None, qdot, lower, upper, rows):
                return self._answer(qdot)
        if self.qp_solve(H, g, None, None, lower, upper, rows):
            return self._answer(self.x.copy())
        start = _clock()  # proxsuite stopped short (a stiff H): the exact route decides
        if rows is None:
            qdot = box_least_squares(problem.W, problem.c, J, v, problem.weights, lower, upper)
        else:
            qdot = active_set_qp(H, g, lower, upper, self.x, rows=rows) if finite(H, g) else None
        self.solver_time += _clock() - start
        if qdot is None:
            out.solver_time, out.iterations = self.solver_time, self.iterations
            return self._failed()
        return self._answer(qdot)

    def _answer(self, qdot: np.ndarray) -> StepResult:
        out = self.result
        out.qdot, out.status, out.alpha = qdot, Status.SOLVED, 1.0
        out.solver_time, out.iterations = self.solver_time, self.iterations
        return out


def box_least_squares(
    W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray, weights: np.ndarray,
    lower: np.ndarray, upper: np.ndarray,
) -> np.ndarray | None:
    """The drift QP solved exactly as bounded least squares (scipy's BVLS, an active-set
    method): 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd = ``1/2 |A qd - b|^2 +
    const`` with A = [L^T; sqrt(w) J], b = [-L^-1 c; sqrt(w) v], W = L L^T, which squares no
    stiff matrix; ``weights`` w (m,) per row. Joints whose box is a point are held there. None
    where W is not positive definite or the terms are not finite."""
    if not finite(W, c, J, v, weights):
        return None
    try:
        L = linalg.cholesky(W, lower=True)
    except (np.linalg.LinAlgError, ValueError):
        return None
    root = np.sqrt(weights)
    A = np.vstack([L.T, root[:, None] * J])
    b = np.concatenate([-linalg.solve_triangular(L, c, lower=True), root * v])
    qdot = lower.copy()
    free = upper > lower
    if not free.any():
        return qdot
    b -= A[:, ~free] @ lower[~free]
    result = optimize.lsq_linear(A[:, free], b, bounds=(lower[free], upper[free]), method="bvls")
    if result.status < 1 or not np.all(np.isfinite(result.x)):
        return None
    qdot[free] = np.clip(result.x, lower[free], upper[free])
    return qdot
