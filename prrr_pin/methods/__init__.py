"""Ways to choose the joint velocity of one step: each solves a
:class:`~prrr_pin.problem.StepProblem` and returns a :class:`~prrr_pin.problem.StepResult`.
Notation of ERRATA.md: W and c come from the objective terms (W = wk D(q) or wk I,
c = wp g(q) for the paper's energy).

- :class:`~prrr_pin.methods.analytic.Analytic`: the closed form of the equality-constrained
  problem (eq. 8-10, ERRATA sign); it ignores the box.
- :class:`~prrr_pin.methods.bounded_qp.BoundedQP`: the same problem with the box, on
  proxsuite (eq. 28-32, ERRATA).
- :class:`~prrr_pin.methods.drift_qp.DriftQP`: the tasks as weighted least-squares terms, so
  the box can never make them infeasible (eq. 33-38, ERRATA); paired with v = xd_d - K e it
  corrects drift.

A returned joint velocity is always finite. A step whose problem could not be solved returns
zero velocity with status ``FAILED``: an unsolved iterate never reaches the integrator.
:mod:`prrr_pin.registry` lists the methods by their config tag.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from ..deferred import deferred
from ..errors import InputError
from ..problem import Status, StepProblem, StepResult

# scipy's BLAS and LAPACK wrappers (a step calls them directly: numpy.linalg costs about 12 us
# a call on 4x4 systems, these about 2 us) and its optimizers (the exact fallbacks)
linalg = deferred("scipy.linalg")
optimize = deferred("scipy.optimize")


class Method(Protocol):
    name: str  #: the config's tag (``ik.method``)

    def solve(self, problem: StepProblem) -> StepResult: ...


class MethodBase:
    """Sizes, the one result object, and the check of each new problem's sizes."""

    name = "method"
    honours_limits = True  #: whether the box (and any limit) shapes its answer

    def __init__(self, nv: int, m: int, n_in: int = 0):
        if n_in and not self.honours_limits:
            raise InputError(f"{self.name} knows no limits: no inequality rows")
        #: the joints, task rows and general inequality rows it was built for
        self.nv, self.m, self.n_in = nv, m, n_in
        self.result = StepResult()
        self._checked: StepProblem | None = None

    @classmethod
    def from_config(cls, ik: Any, nv: int, m: int, n_in: int = 0) -> MethodBase:
        """The method with the ``ik`` section's options."""
        return cls(nv, m, n_in)

    def _check(self, problem: StepProblem) -> None:
        """Sizes checked once per problem object (the loop passes the same one every step)."""
        if problem is not self._checked:
            problem.check(self.name, self.nv, self.m, self.n_in)
            self._checked = problem

    def _failed(self) -> StepResult:
        """Zero velocity, FAILED: no solution this step."""
        out = self.result
        out.qdot, out.status, out.alpha = np.zeros(self.nv), Status.FAILED, 1.0
        return out
