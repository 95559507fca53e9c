"""The motors' Joule losses, ``wl sum_i r_i tau_i(qd)^2``, with the step's torque linear in qd
as the torque rows take it (cpp/src/limits/torque.cpp)::

    tau(qd) = D(q) (qd - qd_prev) / dt + h(q, qd_prev)
    W part 2 wl / dt^2 D R D        c part 2 wl / dt D R (h - D qd_prev / dt),   R = diag(r)

r_i defaults to 1 / effort_i^2: (tau_i / effort_i)^2 is the copper loss of a motor sized to its
effort limit, per unit of its loss at full effort. The term penalises what a step's torque
costs: a jump between box faces, and holding the arm up against gravity.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ...errors import ConfigError, InputError
from ...native import core
from ...robot import Robot
from ...schema import FiniteFloat, PositiveFloat
from ..context import BuildContext, refuse_floating_base
from . import TermOptions


class Losses(core.Losses):
    """r (nv,) [1/(N m)^2 or 1/N^2], wl on ``robot``; its parts computed by the core
    (cpp/src/objective/losses.cpp)."""

    def __init__(self, robot: Robot, r: np.ndarray, wl: float = 1.0):
        r = np.asarray(r, dtype=float)
        if not wl > 0.0 or r.shape != (robot.nv,) or not (r >= 0.0).all():
            raise InputError(f"losses: wl > 0 and r >= 0 with one entry per joint ({robot.nv}),"
                             f" got {wl} and {r.tolist()}")
        super().__init__(r, wl)


class LossesOptions(TermOptions):
    type: Literal["losses"]
    """The motors' Joule losses ``wl sum_i r_i tau_i^2`` of the step's torque."""
    wl: PositiveFloat = 1.0
    """Weight wl of the term."""
    r: list[FiniteFloat] | None = None
    """One weight per joint [1/(N m)^2 or 1/N^2]; default 1 / effort_i^2, the URDF's."""

    def build(self, context: BuildContext, key: str) -> Losses:
        robot = context.robot
        refuse_floating_base(robot, key, "the losses term")
        if self.r is not None:
            if len(self.r) != robot.nv or min(self.r) < 0.0:
                raise ConfigError(f"{key}.r: {self.r}: one weight >= 0 per joint ("
                                  f"{', '.join(robot.joint_names)})")
            return Losses(robot, np.array(self.r), self.wl)
        effort = robot.effort_limit
        if not np.isfinite(effort).all():
            free = robot.joint_names[int(np.argmin(np.isfinite(effort)))]
            raise ConfigError(f"{key}.r: joint '{free}' has no effort limit in the URDF to "
                              "weight its torque by (give r, one weight per joint)")
        return Losses(robot, 1.0 / effort**2, self.wl)
