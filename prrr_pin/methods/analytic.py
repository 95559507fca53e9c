"""The paper's closed form (eq. 8-10 with ERRATA), which knows no limits."""

from __future__ import annotations

from typing import Any

from ..native import core
from ..schema import PositiveFloat, Section


class Analytic(core.Analytic):
    """Closed form of min 1/2 qd^T W qd + c^T qd s.t. J qd = v (eq. 8-10 with ERRATA):

        B = (J W^-1 J^T)^-1,   G = W^-1 J^T B,   qd = G v - (I - G J) W^-1 c

    computed as qd = W^-1 J^T B (v + J W^-1 c) - W^-1 c with two Cholesky solves. Near a
    singular configuration J W^-1 J^T loses rank; its eigenvalues are then floored at
    ``singular_tol`` times the largest (B = (J W^-1 J^T + mu I)^-1 with mu >= 0 the smallest
    shift that does it: damped least squares) and the step reports ``DAMPED``.
    The velocity box is not used. ``Analytic(nv, m, singular_tol=1e-4)``.
    """

    name = "analytic"
    honours_limits = False  #: whether the box (and any limit) shapes its answer

    @classmethod
    def from_config(cls, ik: Any, nv: int, m: int, n_in: int = 0) -> Analytic:
        """The method with the ``ik`` section's options."""
        return cls(nv, m, ik.singular_tol, n_in)


class AnalyticOptions(Section):
    singular_tol: PositiveFloat = 1e-4
    """analytic: the smallest eigenvalue of J W^-1 J^T allowed, relative to the largest;
    below it the step is damped (DAMPED)."""
