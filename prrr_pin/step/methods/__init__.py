"""Ways to choose the joint velocity of one step: each solves a
:class:`~prrr_pin.step.problem.StepProblem` and returns a
:class:`~prrr_pin.step.problem.StepResult`.
Notation of ERRATA.md: W and c come from the objective terms (W = wk D(q) or wk I,
c = wp g(q) for the paper's energy).

- :class:`~prrr_pin.step.methods.analytic.Analytic`: the closed form of the equality-constrained
  problem (eq. 8-10, ERRATA sign); it ignores the box.
- :class:`~prrr_pin.step.methods.bounded_qp.BoundedQP`: the same problem with the box, on
  proxsuite (eq. 28-32, ERRATA).
- :class:`~prrr_pin.step.methods.drift_qp.DriftQP`: the tasks as weighted least-squares terms, so
  the box can never make them infeasible (eq. 33-38, ERRATA); paired with v = xd_d - K e it
  corrects drift.
- :class:`~prrr_pin.step.methods.prioritized.Prioritized`: the task as closely as the box allows,
  then the least energy.

Each is the compiled core's class (``cpp/src/methods/``), subclassed here for its config tag
and options. A returned joint velocity is always finite. A step whose problem could not be
solved returns zero velocity with status ``FAILED``: an unsolved iterate never reaches the
integrator. A method is built by its options, the config's ``ik`` section chosen by its
``method`` tag; :mod:`prrr_pin.registry` lists the built-in ones.

A method of your own is any object with ``solve(problem) -> StepResult``, built by an options
class of its own (:class:`MethodOptions`, ``honours_limits = False`` for one that ignores the
limits); the compiled loop calls its ``solve`` with the step's problem.
"""

from __future__ import annotations

from typing import ClassVar, Protocol

from ...schema import Gain, Section, TaskWeight
from ..problem import StepProblem, StepResult


class Method(Protocol):
    def solve(self, problem: StepProblem) -> StepResult: ...


class MethodOptions(Section):
    """The ``ik`` section: the method, by its ``method`` tag (a Literal in each subclass),
    with its own keys, and the defaults of the tasks that give none."""

    method: str
    """How each step's joint velocity is chosen (README: "Which method")."""
    K: Gain = 0.0
    """Feedback gain [1/s] of every task without its own, or one per task row."""
    wt: TaskWeight = 300.0
    """The soft methods' task weight, for tasks without their own."""

    #: the keys that are the tasks' defaults: a method is built from the others alone
    TASK_DEFAULTS: ClassVar[frozenset[str]] = frozenset({"K", "wt"})
    honours_limits: ClassVar[bool] = True  #: whether the limits shape its answer
    #: the limits it cannot take, by type: why (a config giving one is refused)
    refused_limits: ClassVar[dict[str, str]] = {}

    def build(self, nv: int, m: int, n_in: int) -> Method:
        """The method for ``nv`` joints, ``m`` task rows and ``n_in`` inequality rows, from
        its own keys (not :attr:`TASK_DEFAULTS`)."""
        raise NotImplementedError
