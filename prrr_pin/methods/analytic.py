"""The paper's closed form (eq. 8-10 with ERRATA), which knows no limits."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.linalg import lapack

from ..problem import Status, StepProblem, StepResult
from ..schema import PositiveFloat, Section
from . import MethodBase

# LAPACK directly: numpy.linalg costs about 12 us a call on 4x4 systems, these about 2 us
_clock = time.perf_counter
cholesky_solve = lapack.dposv  # (a, b) -> (cholesky factor, a^-1 b, info)
_symmetric_eigenvalues = lapack.dsyev  # (a, compute_v=0) -> (ascending eigenvalues, _, info)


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

    def __init__(self, nv: int, m: int, singular_tol: float = 1e-4):
        super().__init__(nv, m)
        self.singular_tol = singular_tol
        self._rhs = np.zeros((nv, m + 1))
        self._diag = np.arange(m)

    @classmethod
    def from_config(cls, ik: Any, nv: int, m: int) -> Analytic:
        return cls(nv, m, ik.singular_tol)

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        J, m, out = problem.J, self.m, self.result
        self._rhs[:, :m] = J.T
        self._rhs[:, m] = problem.c
        out.alpha, out.iterations = 1.0, 0
        start = _clock()
        _, X, info = cholesky_solve(problem.W, self._rhs)  # [W^-1 J^T | W^-1 c]
        out.solver_time = _clock() - start
        if info != 0:  # W not positive definite: a URDF without proper inertias
            return self._failed()
        Winv_Jt, Winv_c = X[:, :m], X[:, m]
        A = J @ Winv_Jt
        start = _clock()
        eig, _, _ = _symmetric_eigenvalues(A, compute_v=0)
        out.solver_time += _clock() - start
        floor = max(self.singular_tol * eig[-1], 1e-12)
        status = Status.SOLVED
        if eig[0] < floor:
            A[self._diag, self._diag] += floor - eig[0]
            status = Status.DAMPED
        b = problem.v + J @ Winv_c
        start = _clock()
        _, y, info = cholesky_solve(A, b)
        out.solver_time += _clock() - start
        qdot = Winv_Jt @ y - Winv_c
        if info != 0 or not math.isfinite(qdot.dot(qdot)):  # NaN terms pass LAPACK's checks
            return self._failed()
        out.qdot, out.status = qdot, status
        return out


class AnalyticOptions(Section):
    singular_tol: PositiveFloat = 1e-4  #: analytic's damping threshold
