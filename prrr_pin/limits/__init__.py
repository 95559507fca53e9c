"""Limits: the joint-velocity box qd_min <= qd <= qd_max of one step (paper eq. 24).

Each limit gives bounds for the step from (q, the previous step's qd, dt), and the limits
combine in order: the first one's bounds are the box, and each next one's are clipped into the
box so far,

    lower = min(max(lo_i, lower), upper),   upper = min(max(hi_i, lower), upper)

so a later limit narrows the box as far as the earlier ones allow and never empties it, and
the first (the velocity limits) always holds. The previous qd is an argument, never state kept
between steps. A limit is built by its options, keys of the config's ``ik`` section;
:mod:`prrr_pin.registry` lists the built-in ones in the order they combine.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np


class Limit(ABC):
    @abstractmethod
    def bounds(
        self, q: np.ndarray, qdot_previous: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (nv,) each, lo <= hi, for the step from q after ``qdot_previous`` (zero
        before the first step) [m/s or rad/s]. The arrays may be reused by the next call."""


class Limits:
    """``limits`` combined into one box for a robot of ``nv`` joints."""

    def __init__(self, limits: Sequence[Limit], nv: int):
        if not limits:
            raise ValueError("give at least one limit (the velocity limits)")
        self.limits = tuple(limits)
        self._first, self._rest = self.limits[0], self.limits[1:]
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
