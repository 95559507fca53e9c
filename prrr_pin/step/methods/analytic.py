"""The paper's closed form (eq. 8-10 with ERRATA), which knows no limits."""

from __future__ import annotations

from typing import ClassVar, Literal

from ...native import core
from ...schema import PositiveFloat
from . import MethodOptions


class Analytic(core.Analytic):
    """Closed form of min 1/2 qd^T W qd + c^T qd s.t. J qd = v (eq. 8-10 with ERRATA):

        B = (J W^-1 J^T)^-1,   G = W^-1 J^T B,   qd = G v - (I - G J) W^-1 c

    computed as qd = W^-1 J^T B (v + J W^-1 c) - W^-1 c with two Cholesky solves. Near a
    singular configuration J W^-1 J^T loses rank; its eigenvalues are then floored at
    ``singular_tol`` times the largest (B = (J W^-1 J^T + mu I)^-1 with mu >= 0 the smallest
    shift that does it: damped least squares) and the step reports ``DAMPED``.
    The velocity box is not used. ``Analytic(nv, m, singular_tol=1e-4)``.
    """


class AnalyticOptions(MethodOptions):
    method: Literal["analytic"]
    singular_tol: PositiveFloat = 1e-4
    """The smallest eigenvalue of J W^-1 J^T allowed, relative to the largest; below it the
    step is damped (DAMPED)."""

    honours_limits: ClassVar[bool] = False

    def build(self, nv: int, m: int, n_in: int) -> Analytic:
        return Analytic(nv, m, self.singular_tol, n_in)
