"""Joint acceleration limits: ``|qd[k] - qd[k-1]| <= qddot_max dt``, with qd[-1] = 0 (a run starts
at rest), and the braking distance: a joint moving toward a position limit is never faster
than it can stop at qddot_max before the position limit's own rule bites.

Steps of dt at deceleration a cover v dt + (v - a dt) dt + ... ~ v^2 / (2 a) + v dt / 2, so a
joint that must stop within a distance x may move at most

    v_brake(x) = a dt (sqrt(1/4 + 2 x / (a dt^2)) - 1/2)

(the braking bound of pink's AccelerationLimit, Flacco et al. 2015, in discrete time). The
position limits (:mod:`prrr_pin.limits.position`) allow at most g d / dt at distance d, g their
gain; sqrt(2 a (d - c)) stays below g d / dt for every d > c when c >= a dt^2 / (2 g^2), so
with x = d - c the joint brakes before that rule takes over, and from there the rule's
geometric approach (the speed halved each step at g = 1/2) asks for less than a. Each side is
clipped to the other so that lo <= hi; the combination rule of :mod:`prrr_pin.limits` then
clips this box into the velocity and position limits, which it yields to.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..context import BuildContext
from ..errors import ConfigError, InputError
from ..robot import PositionLimits
from ..schema import PositivePerJoint, Section
from . import Limit


class AccelerationLimit(Limit):
    """Bounds from ``qddot_max`` (nv,) [rad/s^2 or m/s^2] and the robot's finite position
    limits ``limits``, enforced with gain ``position_gain``."""

    def __init__(self, qddot_max: np.ndarray, limits: PositionLimits,
                 position_gain: float = 0.5):
        self.qddot_max = np.array(qddot_max, dtype=float)
        if not np.all(self.qddot_max > 0.0):
            raise InputError(f"qddot_max must be positive, got {self.qddot_max}")
        nv = self.qddot_max.size
        #: the position limits it brakes toward, and the gain they are enforced with
        self.limits, self.position_gain = limits, position_gain
        self._v_index, self._q_index = limits.v_index, limits.q_index
        self._q_lower, self._q_upper = limits.lower, limits.upper
        self._a = self.qddot_max[limits.v_index]
        self._margin_steps = 1.0 / (2.0 * position_gain**2)  # c = a dt^2 / (2 g^2)
        self.lo, self.hi = np.empty(nv), np.empty(nv)

    def bounds(
        self, q: np.ndarray, qdot_previous: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        step = self.qddot_max * dt
        np.subtract(qdot_previous, step, out=self.lo)
        np.add(qdot_previous, step, out=self.hi)
        if self._v_index.size:
            qv, a, rows = q[self._q_index], self._a, self._v_index
            margin = self._margin_steps * a * dt * dt
            ahead = np.maximum(self._q_upper - qv - margin, 0.0)  # room left to brake in
            behind = np.maximum(qv - self._q_lower - margin, 0.0)
            brake_up = a * dt * (np.sqrt(0.25 + 2.0 * ahead / (a * dt * dt)) - 0.5)
            brake_down = a * dt * (np.sqrt(0.25 + 2.0 * behind / (a * dt * dt)) - 0.5)
            lo, hi = self.lo[rows], self.hi[rows]
            hi = np.maximum(np.minimum(hi, brake_up), lo)
            lo = np.minimum(np.maximum(lo, -brake_down), hi)
            self.lo[rows], self.hi[rows] = lo, hi
        return self.lo, self.hi


class AccelerationLimitOptions(Section):
    qddot_max: PositivePerJoint | None = None
    """[rad/s^2 or m/s^2], one for every joint or one per joint; null: off."""

    OPT_IN: ClassVar[str] = "qddot_max"  #: the key that turns it on (analytic refuses)

    def limit(self, context: BuildContext) -> Limit | None:
        if self.qddot_max is None:
            return None
        nv = context.robot.nv
        values = self.qddot_max if isinstance(self.qddot_max, list) else [self.qddot_max] * nv
        if len(values) != nv:
            raise ConfigError(f"ik.qddot_max: {len(values)} values, the robot needs {nv} "
                              "(one per joint)")
        # braking only toward position limits that are enforced, as early as their gain asks
        # (keys of the same ik section, :mod:`prrr_pin.limits.position`)
        limits = context.robot.position_limits
        if not getattr(self, "position_limits", False):
            limits = PositionLimits(*(np.zeros(0, dtype=int),) * 2, np.zeros(0), np.zeros(0))
        return AccelerationLimit(np.array(values), limits, getattr(self, "limit_gain", 0.5))
