"""The paper's closed form (eq. 8-10 with ERRATA), which knows no limits."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..problem import Status, StepProblem, StepResult
from ..schema import PositiveFloat, Section
from . import MethodBase, linalg

_clock = time.perf_counter


class Analytic(MethodBase):
    """Closed form of min 1/2 qd^T W qd + c^T qd s.t. J qd = v (eq. 8-10 with ERRATA):

        B = (J W^-1 J^T)^-1,   G = W^-1 J^T B,   qd = G v - (I - G J) W^-1 c

    computed as qd = W^-1 J^T B (v + J W^-1 c) - W^-1 c with two Cholesky solves. Near a
    singular configuration J W^-1 J^T loses rank; its eigenvalues are then floored at
    ``singular_tol`` times the largest (B = (J W^-1 J^T + mu I)^-1 with mu >= 0 the smallest
    shift that does it: damped least squares) and the step reports ``DAMPED``.
    The velocity box is not used.
    """

    name = "analytic"
    honours_limits = False

    def __init__(self, nv: int, m: int, singular_tol: float = 1e-4, n_in: int = 0):
        super().__init__(nv, m, n_in)
        self.singular_tol = singular_tol
        self._rhs = np.zeros((nv, m + 1))
        self._diag = np.arange(m)

    @classmethod
    def from_config(cls, ik: Any, nv: int, m: int, n_in: int = 0) -> Analytic:
        return cls(nv, m, ik.singular_tol, n_in)

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        out = self.result
        qdot, status, out.solver_time = self.closed_form(problem.W, problem.c, problem.J,
                                                         problem.v)
        out.alpha, out.iterations = 1.0, 0
        if qdot is None:
            return self._failed()
        out.qdot, out.status = qdot, status
        return out

    def closed_form(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray | None, Status, float]:
        """(qd, SOLVED or DAMPED, the seconds spent in LAPACK); qd None where W is not
        positive definite or a term is not finite."""
        m = self.m
        self._rhs[:, :m] = J.T
        self._rhs[:, m] = c
        start = _clock()
        _, X, info = linalg.lapack.dposv(W, self._rhs)  # (L, [W^-1 J^T | W^-1 c], info)
        spent = _clock() - start
        if info != 0:  # W not positive definite: a URDF without proper inertias
            return None, Status.FAILED, spent
        Winv_Jt, Winv_c = X[:, :m], X[:, m]
        A = J @ Winv_Jt
        start = _clock()
        eig, _, _ = linalg.lapack.dsyev(A, compute_v=0)
        spent += _clock() - start
        floor = max(self.singular_tol * eig[-1], 1e-12)
        status = Status.SOLVED
        if eig[0] < floor:
            A[self._diag, self._diag] += floor - eig[0]
            status = Status.DAMPED
        b = v + J @ Winv_c
        start = _clock()
        _, y, info = linalg.lapack.dposv(A, b)
        spent += _clock() - start
        qdot = Winv_Jt @ y - Winv_c
        if info != 0 or not math.isfinite(qdot.dot(qdot)):  # NaN terms pass LAPACK's checks
            return None, Status.FAILED, spent
        return qdot, status, spent


class AnalyticOptions(Section):
    singular_tol: PositiveFloat = 1e-4
    """analytic: the smallest eigenvalue of J W^-1 J^T allowed, relative to the largest;
    below it the step is damped (DAMPED)."""
