"""A free-flyer base's velocity limit: its twist in its own frame (Pinocchio's velocity rows
0..5 of the base), linear ``|v_i| <= v_max`` [m/s] and angular ``|w_i| <= w_max`` [rad/s] on
each of the base's axes, the same every step; the joints' rows are left as they are."""

from __future__ import annotations

from typing import Literal

import numpy as np

from ...errors import ConfigError
from ...schema import PositiveFloat
from ..context import BuildContext
from . import LimitOptions
from .velocity import VelocityLimit


class BaseVelocityLimitOptions(LimitOptions):
    type: Literal["base_velocity"]
    """A free-flyer base's speed, linear and angular, in its own frame."""
    linear: PositiveFloat | list[PositiveFloat] = 1.0
    """Largest speed along the base's x, y, z [m/s]: one for all three, or one each."""
    angular: PositiveFloat | list[PositiveFloat] = 1.0
    """Largest turn rate about the base's x, y, z [rad/s]: one for all three, or one each."""

    def build(self, context: BuildContext, key: str) -> VelocityLimit:
        robot = context.robot
        if not robot.floating_base:
            raise ConfigError(f"{key}: {robot.source} has a fixed base (a base_velocity limit "
                              "needs a free-flyer root)")
        high = np.full(robot.nv, np.inf)
        for name, value, rows in (("linear", self.linear, slice(0, 3)),
                                  ("angular", self.angular, slice(3, 6))):
            if isinstance(value, list) and len(value) != 3:
                raise ConfigError(f"{key}.{name}: {len(value)} values, give one or three (the "
                                  "base's x, y, z)")
            high[rows] = value
        return VelocityLimit(-high, high)
