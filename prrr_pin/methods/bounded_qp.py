"""The paper's bounded QP (eq. 28-32, ERRATA), and the scaling of a command the box cannot
give whole."""

from __future__ import annotations

import time
from typing import Any, Literal

import numpy as np

from ..errors import InputError
from ..problem import Status, StepProblem, StepResult
from ..schema import Section
from . import MethodBase, optimize
from .analytic import Analytic
from .proxsuite_qp import (
    ProxsuiteQP,
    Rows,
    dense_qp,
    finite,
    least_energy_on_face,
    one_sided,
    rows_of,
    within,
)

_clock = time.perf_counter
_PRIMAL_INFEASIBLE = dense_qp(1, 0).settings.eps_primal_inf  # proxsuite's default test


class EqualityQP(ProxsuiteQP):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper, on proxsuite, with
    the closed form of :class:`~prrr_pin.methods.analytic.Analytic` (undamped) as the answer
    wherever it lies inside the box (:class:`ProxsuiteQP`)."""

    def __init__(self, nv: int, m: int, n_in: int = 0):
        super().__init__(dense_qp(nv, m, n_in))
        self._unbounded = Analytic(nv, m)

    def solve(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray, lower: np.ndarray,
        upper: np.ndarray, rows: Rows | None = None, feasible: bool = False,
    ) -> np.ndarray | None:
        """The optimum (a new array), or None where proxsuite finds none; its time and
        iterations are added to ``solver_time`` and ``iterations``. ``rows``: the general
        inequalities, for a problem built with them. ``feasible``: the caller knows the
        problem has a solution, so proxsuite's infeasibility test is off for this solve (on a
        problem whose solutions form a single face of the box it fired)."""
        if self.try_unbounded:
            qdot, status, spent = self._unbounded.closed_form(W, c, J, v)
            self.solver_time += spent
            if self.bypassed(status == Status.SOLVED, qdot, lower, upper, rows):
                return qdot
        settings = self.qp.settings
        if feasible:
            settings.eps_primal_inf = 0.0
        try:
            solved = self.qp_solve(W, c, J, v, lower, upper, rows)
        finally:
            settings.eps_primal_inf = _PRIMAL_INFEASIBLE
        return self.x.copy() if solved else None


class BoundedQP(MethodBase):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper  (eq. 28-32, ERRATA).

    When no joint velocity inside the box gives J qd = v (the solver reports it), the command
    is scaled along its own direction, and the step reports ``SCALED`` with the alpha applied:
    the task direction is kept and the arm slows down. Two policies (``scaling``):

    - ``"smooth"`` (default): alpha in [0, 1] and qd from one QP that weighs the two,
      max alpha - eps E(qd) s.t. J qd = alpha v in the box, E the objective
      (:class:`_LargestScale`, eps = 1e-3). Its shortfall from the largest feasible alpha* is
      bounded step by step: alpha* - alpha <= eps (E*(alpha*) - E(qd)), E*(alpha*) the least
      energy at alpha* (the LP's optimum is a candidate of the QP).
    - ``"exact"``: lexicographic, alpha* by a linear program (HiGHS), then the least energy at
      alpha* (:meth:`_exact_scaling`). On the paper's bounded circle this switches between
      faces of the box from step to step (README, "The methods", measured), and a linear
      program costs about a millisecond.

    Where proxsuite stops short on the smooth QP, the exact route settles that step, so a
    step reports ``FAILED`` only when no alpha has a solution in the box.
    """

    name = "qp"

    def __init__(self, nv: int, m: int, n_in: int = 0, scaling: str = "smooth"):
        if scaling not in ("smooth", "exact"):
            raise InputError(f"scaling must be 'smooth' or 'exact', got {scaling!r}")
        super().__init__(nv, m, n_in)
        self.scaling = scaling
        self._qp = EqualityQP(nv, m, n_in)
        self._scaling = _LargestScale(nv, m, n_in)
        #: whether the scaling QP stopped short since the last step solved as posed: the
        #: scaled steps in between go to the exact route directly
        self._scaling_stalls = False

    @classmethod
    def from_config(cls, ik: Any, nv: int, m: int, n_in: int = 0) -> BoundedQP:
        return cls(nv, m, n_in, ik.scaling)

    @property
    def inside_box(self) -> bool:
        """Whether the last step's optimum without the box lay inside it (proxsuite skipped)."""
        return self._qp.inside_box

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        qp, scaling, out = self._qp, self._scaling, self.result
        qp.solver_time = qp.iterations = scaling.solver_time = scaling.iterations = 0
        W, c, J, v = problem.W, problem.c, problem.J, problem.v
        lower, upper, rows = problem.lower, problem.upper, rows_of(problem)
        qdot, alpha = qp.solve(W, c, J, v, lower, upper, rows), 1.0
        if qdot is not None:
            self._scaling_stalls = False
        else:
            scaled = None
            if self.scaling == "smooth" and not self._scaling_stalls:
                scaled = scaling.solve(W, c, J, v, lower, upper, rows)
                self._scaling_stalls = scaled is None
            if scaled is None:
                scaled = self._exact_scaling(W, c, J, v, lower, upper, rows)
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
        lower: np.ndarray, upper: np.ndarray, rows: Rows | None = None,
    ) -> tuple[np.ndarray, float] | None:
        """The scaling problem when :class:`_LargestScale`'s solve stops short (its
        near-linear objective can take proxsuite past its iteration cap): the largest alpha by
        a linear program (HiGHS, exact: None only when no alpha in [0, 1] has a solution in
        the box), then the least energy at that alpha by proxsuite, from a cold start; the
        linear program's own joint velocity where that solve fails too."""
        if not finite(W, c, J, v):
            return None
        start = _clock()
        found = largest_scale(J, v, lower, upper, rows)
        self._qp.solver_time += _clock() - start
        if found is None:
            return None
        qdot, alpha = found
        least = self._qp.solve(W, c, J, alpha * v, lower, upper, rows, feasible=True)
        return (qdot if least is None else least), alpha


class BoundedQPOptions(Section):
    scaling: Literal["smooth", "exact"] = "smooth"
    """qp: where the box cannot give v whole, "smooth" (the default) or "exact", the largest
    share of v first (README: "qp's scaling")."""


def largest_scale(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray,
    rows: Rows | None = None,
) -> tuple[np.ndarray, float] | None:
    """max alpha  s.t.  J qd = alpha v,  lower <= qd <= upper,  l <= C qd <= u (``rows``),
    0 <= alpha <= 1, as a linear program (HiGHS): (qd, alpha) at the optimum, None when the
    problem has no solution."""
    n, m = J.shape[1], J.shape[0]
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    bounds = np.column_stack([np.append(lower, 0.0), np.append(upper, 1.0)])
    A_ub = b_ub = None
    if rows is not None:
        G, b_ub = one_sided(rows)
        A_ub = np.column_stack([G, np.zeros(G.shape[0])])  # the rows do not scale with alpha
    result = optimize.linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=np.column_stack([J, -v]),
                     b_eq=np.zeros(m), bounds=bounds, method="highs")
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
    holds zero, so this problem always has a solution then. proxsuite's answer is made exact on
    its face of the box (:func:`~prrr_pin.methods.proxsuite_qp.least_energy_on_face`, W and c
    those of z, J qd = w the rows [J, -v] z = 0; with general inequality rows the solver's
    answer stands).
    """

    def __init__(self, nv: int, m: int, n_in: int = 0, eps: float = 1e-3):
        super().__init__(dense_qp(nv + 1, m, n_in), skips_when_slack=False)
        self.eps = eps
        self._H = np.zeros((nv + 1, nv + 1))
        self._g = np.zeros(nv + 1)
        self._g[-1] = -1.0
        self._A = np.zeros((m, nv + 1))
        self._b = np.zeros(m)
        self._lower = np.zeros(nv + 1)
        self._upper = np.ones(nv + 1)
        self._C = np.zeros((n_in, nv + 1))  # [C, 0]: the rows do not scale with alpha

    def solve(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray,
        lower: np.ndarray, upper: np.ndarray, rows: Rows | None = None,
    ) -> tuple[np.ndarray, float] | None:
        """(qd, alpha), or None when the solver fails; its time and iterations are added to
        ``solver_time`` and ``iterations``."""
        np.multiply(W, self.eps, out=self._H[:-1, :-1])
        np.multiply(c, self.eps, out=self._g[:-1])
        self._A[:, :-1] = J
        self._A[:, -1] = -v
        self._lower[:-1] = lower
        self._upper[:-1] = upper
        scaled_rows = None
        if rows is not None:
            self._C[:, :-1] = rows[0]
            scaled_rows = (self._C, rows[1], rows[2])
        # feasible by construction when the box and the rows hold zero: proxsuite's
        # infeasibility test is then switched off, it fired on feasible steps (measured: 42 of
        # 6283 on the paper's circle at its default 1e-4, 2 of 40 in tests/test_methods.py at
        # 1e-12)
        holds_zero = within(0.0, lower, upper) and (rows is None
                                                    or within(0.0, rows[1], rows[2]))
        self.qp.settings.eps_primal_inf = 0.0 if holds_zero else 1e-12
        if not self.qp_solve(self._H, self._g, self._A, self._b, self._lower, self._upper,
                             scaled_rows):
            return None
        z = self.x
        if rows is None:  # exact on the face proxsuite's answer lies on
            start, none = _clock(), np.zeros(z.size, bool)
            exact = least_energy_on_face(self._H, self._g, self._A, self._b, self._lower,
                                         self._upper, z, none, none)
            self.solver_time += _clock() - start
            z = z if exact is None else exact
        return z[:-1].copy(), float(z[-1])
