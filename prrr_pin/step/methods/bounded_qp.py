"""The paper's bounded QP (eq. 28-32, ERRATA), and the scaling of a command the box cannot
give whole."""

from __future__ import annotations

from typing import Literal

from ...native import core
from . import MethodOptions


class BoundedQP(core.BoundedQP):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper  (eq. 28-32, ERRATA).

    When no joint velocity inside the box gives J qd = v (the solver reports it), the command
    is scaled along its own direction, and the step reports ``SCALED`` with the alpha applied:
    the task direction is kept and the arm slows down. Two policies (``scaling``):

    - ``"smooth"`` (default): alpha in [0, 1] and qd from one QP that weighs the two,
      max alpha - eps E(qd) s.t. J qd = alpha v in the box, E the objective (eps = 1e-3). Its
      shortfall from the largest feasible alpha* is bounded step by step: alpha* - alpha <=
      eps (E*(alpha*) - E(qd)), E*(alpha*) the least energy at alpha*.
    - ``"exact"``: lexicographic, alpha* by a linear program (HiGHS), then the least energy at
      alpha*. On the paper's bounded circle this switches between faces of the box from step
      to step (README, "The methods", measured), and a linear program costs about a
      millisecond.

    Where proxsuite stops short on the smooth QP, the exact route settles that step, so a
    step reports ``FAILED`` only when no alpha has a solution in the box.
    ``BoundedQP(nv, m, n_in=0, scaling="smooth")``.
    """


class BoundedQPOptions(MethodOptions):
    method: Literal["qp"]
    scaling: Literal["smooth", "exact"] = "smooth"
    """Where the box cannot give v whole, "smooth" (the default) or "exact", the largest share
    of v first (README: "qp's scaling")."""

    def build(self, nv: int, m: int, n_in: int) -> BoundedQP:
        return BoundedQP(nv, m, n_in, self.scaling)
