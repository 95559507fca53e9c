"""Limits: the joint-velocity box qd_min <= qd <= qd_max of one step (paper eq. 24).

Each limit gives bounds for the step from (q, the previous step's qd, dt), and the limits
combine in order: the first one's bounds are the box, and each next one's are clipped into the
box so far,

    lower = min(max(lo_i, lower), upper),   upper = min(max(hi_i, lower), upper)

so a later limit narrows the box as far as the earlier ones allow and never empties it, and
the first (the velocity limits) always holds. The previous qd is an argument, never state kept
between steps. A limit that is linear in qd but not a box (torque limits) gives general
inequality rows l <= C qd <= u instead (:class:`Inequality`), stacked in registry order into the
step problem's C, l, u. A limit is built by its options, keys of the config's ``ik`` section;
:mod:`prrr_pin.registry` lists the built-in ones in the order they combine.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np

from ..errors import InputError
from ..native import core
from ..problem import StepProblem
from ..state import KinematicState


class Limit(ABC):
    @abstractmethod
    def bounds(
        self, q: np.ndarray, qdot_previous: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (nv,) each, lo <= hi, for the step from q after ``qdot_previous`` (zero
        before the first step) [m/s or rad/s]. The arrays may be reused by the next call."""


class Inequality(ABC):
    """A limit as ``n_rows`` general inequality rows."""

    n_rows: int

    @abstractmethod
    def rows(
        self, state: KinematicState, qdot_previous: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(C (n_rows, nv), l, u (n_rows,)) for the step from the state's q after
        ``qdot_previous``; l <= u, infinite where a row has no bound on that side."""


#: the core's limits (the built-in ones) are limits too
Limit.register(core.BoxLimit)
Inequality.register(core.RowLimit)


class Limits:
    """``limits`` combined for a robot of ``nv`` joints: the box limits into one box, the
    inequality limits into ``n_rows`` stacked rows."""

    def __init__(self, limits: Sequence[Limit | Inequality], nv: int):
        self.limits = tuple(limits)
        boxes = [limit for limit in self.limits if isinstance(limit, Limit)]
        if not boxes:
            raise InputError("give at least one box limit (the velocity limits)")
        self._first, self._rest = boxes[0], boxes[1:]
        self._inequalities = [limit for limit in self.limits if isinstance(limit, Inequality)]
        self.n_rows = sum(limit.n_rows for limit in self._inequalities)
        self._lower, self._upper, self._scratch = np.empty(nv), np.empty(nv), np.empty(nv)

    def box(
        self, q: np.ndarray, qdot_previous: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) for the step (arrays that the next call may reuse)."""
        lower, upper = self._first.bounds(q, qdot_previous, dt)
        for limit in self._rest:
            lo, hi = limit.bounds(q, qdot_previous, dt)
            # the lower side first, in place after the first limit: with lo <= hi its new
            # value never changes max(hi, lower)
            new_lower = np.maximum(lo, lower, out=self._lower)
            np.minimum(new_lower, upper, out=new_lower)
            np.maximum(hi, lower, out=self._scratch)
            lower, upper = new_lower, np.minimum(self._scratch, upper, out=self._upper)
        return lower, upper

    def fill_rows(
        self, state: KinematicState, qdot_previous: np.ndarray, dt: float, problem: StepProblem
    ) -> None:
        """The inequality limits' rows, stacked into the problem's C, l, u."""
        start = 0
        for limit in self._inequalities:
            C, low, high = limit.rows(state, qdot_previous, dt)
            end = start + limit.n_rows
            problem.C[start:end], problem.l[start:end], problem.u[start:end] = C, low, high
            start = end
