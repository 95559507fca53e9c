"""The paper's bounded QP (eq. 28-32, ERRATA), and the scaling of a command the box cannot
give whole."""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import linprog

from ..problem import Status, StepProblem, StepResult
from . import MethodBase
from .analytic import Analytic
from .proxsuite_qp import ProxsuiteQP, dense_qp, finite, within

_clock = time.perf_counter


class BoundedQP(MethodBase, ProxsuiteQP):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper  (eq. 28-32, ERRATA).

    When no joint velocity inside the box gives J qd = v (the solver reports it), the command
    is scaled along its own direction: the step takes the largest alpha in [0, 1] for which
    J qd = alpha v has a solution in the box, and among those solutions the one of least
    energy (:class:`_LargestScale`). The task direction is kept and the arm slows down; the
    step reports ``SCALED`` with that alpha. Where proxsuite stops short on that problem, a
    linear program settles it exactly (:meth:`_exact_scaling`), so a step reports ``FAILED``
    only when no alpha has a solution in the box. The optimum without the box is
    :class:`~prrr_pin.methods.analytic.Analytic`'s (undamped); inside the box it is the answer.
    """

    name = "qp"

    def __init__(self, nv: int, m: int):
        MethodBase.__init__(self, nv, m)
        ProxsuiteQP.__init__(self, dense_qp(nv, m))
        self._scaling = _LargestScale(nv, m)
        #: whether the scaling QP stopped short since the last step solved as posed: the
        #: scaled steps in between go to the exact route directly
        self._scaling_stalls = False
        self._unbounded = Analytic(nv, m)

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        out = self.result
        out.alpha = 1.0
        self.solver_time = 0.0
        self.iterations = 0
        W, c, J, v, lower, upper = (problem.W, problem.c, problem.J, problem.v, problem.lower,
                                    problem.upper)
        if self.try_unbounded:
            free = self._unbounded.solve(problem)
            self.solver_time = free.solver_time
            if self.bypassed(free.status == Status.SOLVED, free.qdot, lower, upper):
                return self._answer(free.qdot, Status.SOLVED)
        if self.qp_solve(W, c, J, v, lower, upper):
            self._scaling_stalls = False
            return self._answer(self.x.copy(), Status.SOLVED)
        scaled = None
        if not self._scaling_stalls:
            self._scaling.solver_time = self._scaling.iterations = 0
            scaled = self._scaling.solve(W, c, J, v, lower, upper)
            self.solver_time += self._scaling.solver_time
            self.iterations += self._scaling.iterations
            self._scaling_stalls = scaled is None
        if scaled is None:
            scaled = self._exact_scaling(W, c, J, v, lower, upper)
        if scaled is None:
            out.solver_time, out.iterations = self.solver_time, self.iterations
            return self._failed()
        qdot, alpha = scaled
        if alpha >= 1.0 - 1e-9:  # proxsuite's infeasibility test fired on a feasible problem:
            return self._answer(qdot, Status.SOLVED)  # at alpha = 1, that problem's optimum
        out.alpha = alpha
        return self._answer(qdot, Status.SCALED)

    def _answer(self, qdot: np.ndarray, status: Status) -> StepResult:
        out = self.result
        out.qdot, out.status = qdot, status
        out.solver_time, out.iterations = self.solver_time, self.iterations
        return out

    def _exact_scaling(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray,
        lower: np.ndarray, upper: np.ndarray,
    ) -> tuple[np.ndarray, float] | None:
        """The scaling problem when :class:`_LargestScale`'s solve stops short (its
        near-linear objective can take proxsuite past its iteration cap): the largest alpha by
        a linear program (HiGHS, exact: None only when no alpha in [0, 1] has a solution in
        the box), then the least energy at that alpha by proxsuite, from a cold start; the
        linear program's own joint velocity where that solve fails too."""
        if not finite(W, c, J, v):
            return None
        start = _clock()
        found = largest_scale(J, v, lower, upper)
        self.solver_time += _clock() - start
        if found is None:
            return None
        qdot, alpha = found
        if self.qp_solve(W, c, J, alpha * v, lower, upper):
            return self.x.copy(), alpha
        return qdot, alpha


def largest_scale(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, float] | None:
    """max alpha  s.t.  J qd = alpha v,  lower <= qd <= upper,  0 <= alpha <= 1, as a linear
    program (HiGHS): (qd, alpha) at the optimum, None when the problem has no solution."""
    n, m = J.shape[1], J.shape[0]
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    bounds = np.column_stack([np.append(lower, 0.0), np.append(upper, 1.0)])
    result = linprog(cost, A_eq=np.column_stack([J, -v]), b_eq=np.zeros(m), bounds=bounds,
                     method="highs")
    if result.status != 0 or not np.all(np.isfinite(result.x)):
        return None
    return np.clip(result.x[:-1], lower, upper), float(result.x[-1])


class _LargestScale(ProxsuiteQP):
    """max alpha - eps (1/2 qd^T W qd + c^T qd)  s.t.  J qd = alpha v,  box,  0 <= alpha <= 1.

    A QP in z = (qd, alpha): alpha as large as the box allows, the energy (weighted by
    ``eps``) choosing among the joint velocities that reach it. The energy term must not be
    too small: at eps = 1e-6 the solver hopped between equally good box corners from one step
    to the next (joint-velocity total variation 1995 on the paper's bounded circle), at 1e-3 it
    did not (21) and tracking changed by 1e-4 m. qd = 0, alpha = 0 is feasible whenever the box
    holds zero, so this problem always has a solution then.
    """

    def __init__(self, nv: int, m: int, eps: float = 1e-3):
        super().__init__(dense_qp(nv + 1, m), skips_when_slack=False)
        self.eps = eps
        self._H = np.zeros((nv + 1, nv + 1))
        self._g = np.zeros(nv + 1)
        self._g[-1] = -1.0
        self._A = np.zeros((m, nv + 1))
        self._b = np.zeros(m)
        self._lower = np.zeros(nv + 1)
        self._upper = np.ones(nv + 1)

    def solve(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray,
        lower: np.ndarray, upper: np.ndarray,
    ) -> tuple[np.ndarray, float] | None:
        """(qd, alpha), or None when the solver fails."""
        np.multiply(W, self.eps, out=self._H[:-1, :-1])
        np.multiply(c, self.eps, out=self._g[:-1])
        self._A[:, :-1] = J
        self._A[:, -1] = -v
        self._lower[:-1] = lower
        self._upper[:-1] = upper
        # feasible by construction when the box holds zero: proxsuite's infeasibility test is
        # then switched off, it fired on feasible steps (measured: 42 of 6283 on the paper's
        # circle at its default 1e-4, 2 of 40 in tests/test_methods.py at 1e-12)
        self.qp.settings.eps_primal_inf = 0.0 if within(0.0, lower, upper) else 1e-12
        if not self.qp_solve(self._H, self._g, self._A, self._b, self._lower, self._upper):
            return None
        z = self.x
        return z[:-1].copy(), float(z[-1])
