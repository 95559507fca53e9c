"""Limits: the joint-velocity box qd_min <= qd <= qd_max of one step (paper eq. 24).

Each limit gives bounds for the step from (q, the previous step's qd, dt), and the limits
combine in order: the first one's bounds are the box, and each next one's are clipped into the
box so far,

    lower = min(max(lo_i, lower), upper),   upper = min(max(hi_i, lower), upper)

so a later limit narrows the box as far as the earlier ones allow and never empties it, and
the first (the velocity limits) always holds. The previous qd is an argument, never state kept
between steps (but for the collision limit's memory of each pair's earlier witness point,
cleared in each pipeline's copy). A limit that is linear in qd but not a box (torque and
collision limits) gives general
inequality rows l <= C qd <= u instead (:class:`Inequality`), stacked in order into the
step problem's C, l, u. A limit is built by its options, an entry of the config's ``limits``
list chosen by its ``type`` tag, in the list's order (the order they combine in);
:mod:`prrr_pin.registry` lists the built-in ones.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...native import core
from ...schema import Section
from ..context import BuildContext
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
    """``limits`` combined for a robot of ``nv`` joints (the core combines them each step, in
    this order): the box limits into one box, the inequality limits into ``n_rows`` stacked
    rows."""

    def __init__(self, limits: Sequence[Limit | Inequality], nv: int):
        self.limits = tuple(limits)
        if not any(isinstance(limit, Limit) for limit in self.limits):
            raise InputError("give at least one box limit (the velocity limits)")
        self.nv = nv
        self.n_rows = sum(limit.n_rows for limit in self.limits if isinstance(limit, Inequality))


class LimitOptions(Section):
    """A ``limits`` entry: its ``type`` tag (a Literal in each subclass) and its keys."""

    type: str

    def build(self, context: BuildContext, key: str) -> Limit | Inequality | None:
        """The limit on the context's robot (``context.limits``: those listed before it), None
        where it has nothing to bound on that robot; ``key`` is this entry's key path, for
        errors. Raises ConfigError naming the key."""
        raise NotImplementedError

    def resolved(self, folder: Path) -> LimitOptions:
        """The entry read from an experiment file in ``folder``: the files it names made
        absolute (a run's recorded config replays from anywhere); itself where it names none."""
        return self
