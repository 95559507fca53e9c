"""Joint torque limits, linear in the step's joint velocity (precedents: TSID, ARC-OPT wbc).

With the acceleration a finite difference over the step, (qd - qd[k-1]) / dt,

    tau = D(q) (qd - qd[k-1]) / dt + h(q, qd[k-1]),    h = rnea(q, qd[k-1], 0)

so -s effort <= tau <= s effort are rows l <= C qd <= u with C = D / dt and
l, u = -+s effort - h + D qd[k-1] / dt (qd[-1] = 0), one per joint with a declared effort.
The energy account evaluates tau at the midpoint velocity (qd[k-1] + qd[k]) / 2 instead of
qd[k-1]: the recorded torques meet the limits up to that difference in h (the linearisation
margin, measured in the tests: 0.1 % on case 2's energy).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, Strict

from ...errors import ConfigError, InputError
from ...native import core
from ..context import BuildContext, refuse_floating_base
from . import LimitOptions


class TorqueLimit(core.TorqueLimit):
    """``|tau_i| <= scale effort_i`` [N m or N] for the joints with a finite ``effort`` (nv,), a
    row each, divided by its bound so that it reads -1 <= tau_i / bound_i <= 1 (the rows of
    D / dt are orders of magnitude above the box's: unscaled, they made the solvers stop short
    on feasible steps, docs/benchmarks.md); computed by the core (cpp/src/limits/torque.cpp)."""

    def __init__(self, effort: np.ndarray, scale: float = 1.0):
        if not 0.0 < scale <= 1.0:
            raise InputError(f"torque limit scale must be in (0, 1], got {scale}")
        effort = np.asarray(effort, dtype=float)
        joints = np.flatnonzero(np.isfinite(effort))
        super().__init__(joints.tolist(), scale * effort[joints])


class TorqueLimitOptions(LimitOptions):
    type: Literal["torque"]
    """``|tau| <= scale`` x the URDF's effort limits, as inequality rows."""
    scale: Annotated[float, Strict(), Field(gt=0.0, le=1.0)] = 1.0
    """Share (0, 1] of the URDF's effort limits allowed."""

    def build(self, context: BuildContext, key: str) -> TorqueLimit:
        refuse_floating_base(context.robot, key, "a torque limit")
        effort = context.robot.effort_limit
        if not np.isfinite(effort).any():
            raise ConfigError(f"{key}: {context.robot.source} declares no effort limit for any "
                              "joint (<limit effort=...> in its URDF)")
        return TorqueLimit(effort, self.scale)
