"""Joint acceleration limits: ``|qd[k] - qd[k-1]| <= qddot_max dt``, with qd[-1] = 0 (a run starts
at rest), and the braking distance: a joint moving toward a position limit is never faster
than it can stop at qddot_max before the position limit's own rule bites.

Steps of dt at deceleration a cover v dt + (v - a dt) dt + ... ~ v^2 / (2 a) + v dt / 2, so a
joint that must stop within a distance x may move at most

    v_brake(x) = a dt (sqrt(1/4 + 2 x / (a dt^2)) - 1/2)

(the braking bound of pink's AccelerationLimit, Flacco et al. 2015, in discrete time). The
position limits (:mod:`prrr_pin.step.limits.position`) allow at most g d / dt at distance d, g their
gain; sqrt(2 a (d - c)) stays below g d / dt for every d > c when c >= a dt^2 / (2 g^2), so
with x = d - c the joint brakes before that rule takes over, and from there the rule's
geometric approach (the speed halved each step at g = 1/2) asks for less than a. The joints
brake toward the position limits listed before this one, at their gain (none listed: no
braking). Each side is clipped to the other so that lo <= hi; the combination rule of
:mod:`prrr_pin.step.limits` then clips this box into the limits listed before it, which it yields
to.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ...errors import ConfigError, InputError
from ...native import core
from ...robot import PositionLimits
from ...schema import PositivePerJoint
from ..context import BuildContext
from . import LimitOptions
from .position import PositionLimit, core_limits


class AccelerationLimit(core.AccelerationLimit):
    """Bounds from ``qddot_max`` (nv,) [rad/s^2 or m/s^2] and the robot's finite position
    limits ``limits``, enforced with gain ``position_gain``; computed by the core
    (cpp/src/limits/acceleration.cpp)."""

    def __init__(self, qddot_max: np.ndarray, limits: PositionLimits,
                 position_gain: float = 0.5):
        qddot_max = np.array(qddot_max, dtype=float)
        if not np.all(qddot_max > 0.0):
            raise InputError(f"qddot_max must be positive, got {qddot_max}")
        super().__init__(qddot_max, core_limits(limits), position_gain)
        self.limits = limits  #: the position limits it brakes toward


class AccelerationLimitOptions(LimitOptions):
    type: Literal["acceleration"]
    """The joint acceleration limits, with braking toward the position limits before them."""
    qddot_max: PositivePerJoint
    """[rad/s^2 or m/s^2], one for every joint or one per joint."""

    def build(self, context: BuildContext, key: str) -> AccelerationLimit:
        nv = context.robot.nv
        values = self.qddot_max if isinstance(self.qddot_max, list) else [self.qddot_max] * nv
        if len(values) != nv:
            raise ConfigError(f"{key}.qddot_max: {len(values)} values, the robot needs {nv} "
                              "(one per joint)")
        position = next((limit for limit in context.limits if isinstance(limit, PositionLimit)),
                        None)
        if position is None:
            none = np.zeros(0, dtype=int)
            return AccelerationLimit(np.array(values), PositionLimits(none, none, np.zeros(0),
                                                                      np.zeros(0)))
        return AccelerationLimit(np.array(values), position.limits, position.gain)
