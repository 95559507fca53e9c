"""The joint velocity limits: the URDF's, or the entry's own ``qdot_min``, ``qdot_max``."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from ...errors import ConfigError, InputError
from ...native import core
from ...schema import FiniteFloat
from ..context import BuildContext
from . import LimitOptions


class VelocityLimit(core.VelocityLimit):
    """qd_min <= qd <= qd_max, the same every step [m/s or rad/s]; computed by the core
    (cpp/src/limits/velocity.cpp)."""

    def __init__(self, qdot_min: np.ndarray, qdot_max: np.ndarray):
        qdot_min, qdot_max = np.array(qdot_min, dtype=float), np.array(qdot_max, dtype=float)
        if np.any(qdot_min > qdot_max):
            raise InputError("qdot_min must not exceed qdot_max")
        super().__init__(qdot_min, qdot_max)


class VelocityLimitOptions(LimitOptions):
    type: Literal["velocity"]
    """The joint velocity limits, the same at every step."""
    qdot_min: list[FiniteFloat] | None = None
    """Lower joint-velocity bounds, one per joint [rad/s or m/s]; both omitted: minus the
    URDF's velocity limits."""
    qdot_max: list[FiniteFloat] | None = None
    """Upper joint-velocity bounds, one per joint [rad/s or m/s]; both omitted: the URDF's
    velocity limits."""

    @model_validator(mode="after")
    def _bounds_pair(self) -> VelocityLimitOptions:
        if (self.qdot_min is None) != (self.qdot_max is None):
            raise ValueError("give both qdot_min and qdot_max, or neither")
        if self.qdot_min is not None and self.qdot_max is not None:
            if len(self.qdot_min) != len(self.qdot_max):
                raise ValueError("qdot_min and qdot_max differ in length")
            pairs = zip(self.qdot_min, self.qdot_max, strict=True)
            bad = [i for i, (low, high) in enumerate(pairs) if low > high]
            if bad:
                raise ValueError(f"qdot_min above qdot_max at joint index {bad[0]}")
        return self

    def build(self, context: BuildContext, key: str) -> VelocityLimit:
        robot = context.robot
        if self.qdot_min is None or self.qdot_max is None:
            joints = robot.actuated  # a free-flyer base's rows: a base_velocity limit's
            free = [name for name, limit in zip(robot.joint_names[joints],
                                                robot.velocity_limit[joints], strict=True)
                    if not np.isfinite(limit)]
            if free:
                context.notes.append(f"{key}: {', '.join(free)} unbounded in speed (the URDF "
                                     "gives no velocity limit, or 0): give qdot_min and "
                                     "qdot_max to bound them")
            return VelocityLimit(-robot.velocity_limit, robot.velocity_limit)
        if len(self.qdot_min) != robot.nv:
            raise ConfigError(f"{key}.qdot_min: {len(self.qdot_min)} values, the robot needs "
                              f"{robot.nv} (nv)")
        return VelocityLimit(np.array(self.qdot_min), np.array(self.qdot_max))
