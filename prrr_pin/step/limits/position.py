"""The joint position limits as velocity bounds. For a joint with limits [q_lo, q_hi], a step
of length dt obeys

    gain (q_lo - q) / dt  <=  qd  <=  gain (q_hi - q) / dt

so one step covers at most ``gain`` (0 < gain <= 1) of the distance left to either limit: the
joint approaches its limit geometrically and never crosses it (the rule pink uses, gain 0.5).
Clipped into the velocity limits (:mod:`prrr_pin.step.limits`), a joint already outside its limits
is driven back at its speed limit.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, Strict

from ...errors import InputError
from ...native import core
from ...robot import PositionLimits
from ..context import BuildContext
from . import LimitOptions


def core_limits(limits: PositionLimits) -> core.PositionLimits:
    """The finite position limits as the core takes them."""
    return core.PositionLimits(list(map(int, limits.q_index)), list(map(int, limits.v_index)),
                               np.asarray(limits.lower, float), np.asarray(limits.upper, float))


class PositionLimit(core.PositionLimit):
    """Bounds from the finite position limits ``limits`` of a robot with ``nv`` joints;
    computed by the core (cpp/src/limits/position.cpp)."""

    def __init__(self, limits: PositionLimits, nv: int, gain: float = 0.5):
        if not 0.0 < gain <= 1.0:
            raise InputError(f"position-limit gain must be in (0, 1], got {gain}")
        super().__init__(core_limits(limits), nv, gain)
        self.limits = limits  #: the finite position limits it enforces


class PositionLimitOptions(LimitOptions):
    type: Literal["position"]
    """The URDF's joint position limits, as a box that narrows near them."""
    gain: Annotated[float, Strict(), Field(gt=0.0, le=1.0)] = 0.5
    """Share (0, 1] of the distance left to a position limit that one step may cover."""

    def build(self, context: BuildContext, key: str) -> PositionLimit | None:
        """On the joints with finite position limits; None where the robot has none."""
        limits = context.robot.position_limits
        if limits.q_index.size == 0:
            return None
        return PositionLimit(limits, context.robot.nv, self.gain)
