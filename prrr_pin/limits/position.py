"""The joint position limits as velocity bounds. For a joint with limits [q_lo, q_hi], a step
of length dt obeys

    gain (q_lo - q) / dt  <=  qd  <=  gain (q_hi - q) / dt

so one step covers at most ``gain`` (0 < gain <= 1) of the distance left to either limit: the
joint approaches its limit geometrically and never crosses it (the rule pink uses, gain 0.5).
Clipped into the velocity limits (:mod:`prrr_pin.limits`), a joint already outside its limits
is driven back at its speed limit.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field, Strict

from ..context import BuildContext
from ..errors import InputError
from ..robot import PositionLimits
from ..schema import Flag, Section
from . import Limit


class PositionLimit(Limit):
    """Bounds from the finite position limits ``limits`` of a robot with ``nv`` joints."""

    def __init__(self, limits: PositionLimits, nv: int, gain: float = 0.5):
        if not 0.0 < gain <= 1.0:
            raise InputError(f"position-limit gain must be in (0, 1], got {gain}")
        self.gain = gain
        self.limits = limits  #: the finite position limits it enforces
        # one entry per velocity row: the q entry it limits (any, where none), and its limits
        # (-inf, +inf where the row has none)
        self._q_of_row = np.zeros(nv, dtype=int)
        self._q_of_row[limits.v_index] = limits.q_index
        self._dt = 0.0
        self.lo, self.hi = np.empty(nv), np.empty(nv)

    def _scaled(self, dt: float) -> None:
        """gain/dt times the limits, for steps of ``dt``."""
        lim, nv = self.limits, self.lo.size
        self._dt, self._scale = dt, self.gain / dt
        self._scaled_lower = np.full(nv, -np.inf)
        self._scaled_upper = np.full(nv, np.inf)
        self._scaled_lower[lim.v_index] = self._scale * np.asarray(lim.lower, dtype=float)
        self._scaled_upper[lim.v_index] = self._scale * np.asarray(lim.upper, dtype=float)

    def bounds(
        self, q: np.ndarray, qdot_previous: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        if dt != self._dt:
            self._scaled(dt)
        scaled_q = self._scale * q[self._q_of_row]
        np.subtract(self._scaled_lower, scaled_q, out=self.lo)
        np.subtract(self._scaled_upper, scaled_q, out=self.hi)
        return self.lo, self.hi


class PositionLimitOptions(Section):
    position_limits: Flag = True
    """Narrow the box near the URDF's joint position limits."""
    limit_gain: Annotated[float, Strict(), Field(gt=0.0, le=1.0)] = 0.5
    """Share (0, 1] of the distance left to a position limit that one step may cover."""

    def limit(self, context: BuildContext) -> Limit | None:
        limits = context.robot.position_limits
        if not self.position_limits or limits.q_index.size == 0:
            return None
        return PositionLimit(limits, context.robot.nv, self.limit_gain)
