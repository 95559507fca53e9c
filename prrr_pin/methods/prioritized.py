"""Tracking first, energy second: a lexicographic pair of QPs, with no weight to tune."""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.linalg import blas
from scipy.optimize import lsq_linear, minimize

from ..problem import Status, StepProblem, StepResult
from . import MethodBase
from .bounded_qp import EqualityQP
from .proxsuite_qp import ProxsuiteQP, dense_qp, finite

_clock = time.perf_counter
_gemm = blas.dgemm
_gemv = blas.dgemv
#: [m/s or rad/s] a residual |J qd - v| below this counts as the task met
RESIDUAL_TOL = 1e-9


class Prioritized(MethodBase):
    """Lexicographic: the task as closely as the box allows, then the least energy.

        stage 1:  w = J qd1,  qd1 in argmin |J qd - v|^2  s.t.  lower <= qd <= upper
        stage 2:  min 1/2 qd^T W qd + c^T qd  s.t.  J qd = w,  lower <= qd <= upper

    w is unique (the least-squares objective is strictly convex in J qd), and so is the answer
    (W > 0). Where J qd = v has a solution in the box, w = v and the answer is
    :class:`~prrr_pin.methods.bounded_qp.BoundedQP`'s; the step is tried that way first and
    reports ``SOLVED``. Where not, the step reports ``LIMITED``: the smallest tracking residual
    the box allows. Stage 1 is a proxsuite QP (H = J^T J, positive semi-definite), with
    scipy's bounded least squares (BVLS, exact) where proxsuite stops short; stage 2 is a
    problem known to have a solution (qd1), solved by proxsuite and, where it stops short, by
    scipy's SLSQP from qd1 (:func:`least_energy`); qd1 itself where both do.
    """

    name = "prioritized"

    def __init__(self, nv: int, m: int):
        super().__init__(nv, m)
        self._energy = EqualityQP(nv, m)
        self._closest = ProxsuiteQP(dense_qp(nv, 0), skips_when_slack=False)
        # stage 2 on a proxsuite problem of its own, without the duality-gap test and with
        # more iterations: its solutions lie on a face of the box (w is on the boundary of what
        # the box can give), where the gap test held 503 of the shipped config's 2052 such steps
        # at the iteration cap; without it 60 stopped at 100 iterations, 7 at 1000
        self._energy_closest = EqualityQP(nv, m)
        self._energy_closest.qp.settings.check_duality_gap = False
        self._energy_closest.qp.settings.max_iter = 1000

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        energy, closest, second, out = (self._energy, self._closest, self._energy_closest,
                                        self.result)
        for qp in (energy, closest, second):
            qp.solver_time, qp.iterations = 0.0, 0
        W, c, J, v = problem.W, problem.c, problem.J, problem.v
        lower, upper = problem.lower, problem.upper
        qdot, status = energy.solve(W, c, J, v, lower, upper), Status.SOLVED
        if qdot is None and finite(W, c):  # a NaN objective has no least energy
            found = self._closest_velocity(J, v, lower, upper)
            if found is not None:
                w = J @ found
                met = math.sqrt(float((w - v) @ (w - v))) <= RESIDUAL_TOL
                least = second.solve(W, c, J, w, lower, upper, feasible=True)
                if least is None:
                    start = _clock()
                    least = least_energy(W, c, J, w, lower, upper, found)
                    second.solver_time += _clock() - start
                qdot = found if least is None else least
                status = Status.SOLVED if met else Status.LIMITED
        out.solver_time = energy.solver_time + closest.solver_time + second.solver_time
        out.iterations = energy.iterations + closest.iterations + second.iterations
        if qdot is None:
            return self._failed()
        out.qdot, out.status, out.alpha = qdot, status, 1.0
        return out

    def _closest_velocity(
        self, J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> np.ndarray | None:
        """A qd of the box nearest to J qd = v (stage 1), inside the box; None where the terms
        are not finite or the box is empty."""
        if not finite(J, v) or np.any(lower > upper):
            return None
        H = _gemm(1.0, J, J, trans_a=True)  # J^T J
        g = _gemv(-1.0, J, v, trans=True)  # -J^T v
        if self._closest.qp_solve(H, g, None, None, lower, upper):
            return np.clip(self._closest.x, lower, upper)
        start = _clock()
        result = lsq_linear(J, v, bounds=(lower, upper), method="bvls")
        self._closest.solver_time += _clock() - start
        if result.status < 1 or not np.all(np.isfinite(result.x)):
            return None
        return np.clip(result.x, lower, upper)


def least_energy(
    W: np.ndarray, c: np.ndarray, J: np.ndarray, w: np.ndarray, lower: np.ndarray,
    upper: np.ndarray, start: np.ndarray,
) -> np.ndarray | None:
    """Stage 2 by scipy's SLSQP (an active-set SQP, exact on a convex QP) from the feasible
    ``start``; None where it does not converge."""
    result = minimize(
        lambda x: 0.5 * x @ W @ x + c @ x, start, jac=lambda x: W @ x + c, method="SLSQP",
        bounds=list(zip(lower, upper, strict=True)),
        constraints=[{"type": "eq", "fun": lambda x: J @ x - w, "jac": lambda x: J}],
        options={"ftol": 1e-14, "maxiter": 200},
    )
    if not result.success or not np.all(np.isfinite(result.x)):
        return None
    return np.clip(result.x, lower, upper)
