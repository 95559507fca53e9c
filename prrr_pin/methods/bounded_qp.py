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
_PRIMAL_INFEASIBLE = dense_qp(1, 0).settings.eps_primal_inf  # proxsuite's default test


class EqualityQP(ProxsuiteQP):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper, on proxsuite, with
    the closed form of :class:`~prrr_pin.methods.analytic.Analytic` (undamped) as the answer
    wherever it lies inside the box (:class:`ProxsuiteQP`)."""

    def __init__(self, nv: int, m: int):
        super().__init__(dense_qp(nv, m))
        self._unbounded = Analytic(nv, m)

    def solve(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray, lower: np.ndarray,
        upper: np.ndarray, feasible: bool = False,
    ) -> np.ndarray | None:
        """The optimum (a new array), or None where proxsuite finds none; its time and
        iterations are added to ``solver_time`` and ``iterations``. ``feasible``: the caller
        knows the problem has a solution, so proxsuite's infeasibility test is off for this
        solve (on a problem whose solutions form a single face of the box it fired)."""
        if self.try_unbounded:
            qdot, status, spent = self._unbounded.closed_form(W, c, J, v)
            self.solver_time += spent
            if self.bypassed(status == Status.SOLVED, qdot, lower, upper):
                return qdot
        settings = self.qp.settings
        if feasible:
            settings.eps_primal_inf = 0.0
        try:
            solved = self.qp_solve(W, c, J, v, lower, upper)
        finally:
            settings.eps_primal_inf = _PRIMAL_INFEASIBLE
        return self.x.copy() if solved else None


class BoundedQP(MethodBase):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper  (eq. 28-32, ERRATA).

    When no joint velocity inside the box gives J qd = v (the solver reports it), the command
    is scaled along its own direction: the step takes alpha in [0, 1] and qd from one QP that
    weighs the two, max alpha - eps E(qd) s.t. J qd = alpha v in the box, E the objective
    (:class:`_LargestScale`, eps = 1e-3). The task direction is kept and the arm slows down;
    the step reports ``SCALED`` with that alpha. Its shortfall from the largest feasible
    alpha* is bounded step by step: alpha* - alpha <= eps (E*(alpha*) - E(qd)), E*(alpha*) the
    least energy at alpha* (README, "The methods", for why not lexicographic). Where proxsuite
    stops short on that problem, a linear program settles it exactly
    (:meth:`_exact_scaling`), so a step reports ``FAILED`` only when no alpha has a solution
    in the box.
    """

    name = "qp"

    def __init__(self, nv: int, m: int):
        super().__init__(nv, m)
        self._qp = EqualityQP(nv, m)
        self._scaling = _LargestScale(nv, m)
        #: whether the scaling QP stopped short since the last step solved as posed: the
        #: scaled steps in between go to the exact route directly
        self._scaling_stalls = False

    @property
    def inside_box(self) -> bool:
        """Whether the last step's optimum without the box lay inside it (proxsuite skipped)."""
        return self._qp.inside_box

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        qp, scaling, out = self._qp, self._scaling, self.result
        qp.solver_time = qp.iterations = scaling.solver_time = scaling.iterations = 0
        W, c, J, v = problem.W, problem.c, problem.J, problem.v
        lower, upper = problem.lower, problem.upper
        qdot, alpha = qp.solve(W, c, J, v, lower, upper), 1.0
        if qdot is not None:
            self._scaling_stalls = False
        else:
            scaled = None
            if not self._scaling_stalls:
                scaled = scaling.solve(W, c, J, v, lower, upper)
                self._scaling_stalls = scaled is None
            if scaled is None:
                scaled = self._exact_scaling(W, c, J, v, lower, upper)
            if scaled is not None:
                qdot, alpha = scaled
        out.solver_time = qp.solver_time + scaling.solver_time
        out.iterations = qp.iterations + scaling.iterations
        if qdot is None:
            return self._failed()
        # alpha = 1: proxsuite's infeasibility test fired on a feasible problem, whose own
        # optimum this is
        whole = alpha >= 1.0 - 1e-9
        out.qdot, out.alpha = qdot, 1.0 if whole else alpha
        out.status = Status.SOLVED if whole else Status.SCALED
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
        self._qp.solver_time += _clock() - start
        if found is None:
            return None
        qdot, alpha = found
        least = self._qp.solve(W, c, J, alpha * v, lower, upper)
        return (qdot if least is None else least), alpha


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
        """(qd, alpha), or None when the solver fails; its time and iterations are added to
        ``solver_time`` and ``iterations``."""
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
