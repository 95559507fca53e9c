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
- :class:`~prrr_pin.methods.prioritized.Prioritized`: the task as closely as the box allows,
  then the least energy.

Each is the compiled core's class (``cpp/src/methods/``), subclassed here for its config tag
and options. A returned joint velocity is always finite. A step whose problem could not be
solved returns zero velocity with status ``FAILED``: an unsolved iterate never reaches the
integrator. :mod:`prrr_pin.registry` lists the methods by their config tag.

A method of your own is a class with ``name`` (its ``ik.method`` tag), ``from_config(ik, nv,
m, n_in)`` and ``solve(problem) -> StepResult`` (``honours_limits = False`` for one that
ignores the limits); the compiled loop calls its ``solve`` with the step's problem.
"""

from __future__ import annotations

from typing import Protocol

from ..problem import StepProblem, StepResult


class Method(Protocol):
    name: str  #: the config's tag (``ik.method``)

    def solve(self, problem: StepProblem) -> StepResult: ...
