"""A posture term: ``weight/2 |qd - gain (q_ref - q)|^2``, which keeps a redundant arm near a
chosen posture q_ref by asking its joint velocity to follow the first-order return to it.

Expanded, its parts are W += weight I and c += -weight gain (q_ref (-) q), with q_ref (-) q the
tangent vector from q to q_ref (``pin.difference``: q_ref - q for 1-DoF joints); the constant
``weight/2 gain^2 |q_ref (-) q|^2`` changes no answer but is part of the value reported.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ...errors import ConfigError, InputError
from ...native import core
from ...schema import FiniteFloat, NonNegativeFloat, PositiveFloat
from ..context import BuildContext
from . import TermOptions


class Posture(core.Posture):
    """weight [in the objective's units per (rad/s)^2], gain [1/s], q_ref (nq,); its parts and
    value computed by the core (cpp/src/objective/posture.cpp)."""

    def __init__(self, q_ref: np.ndarray, weight: float, gain: float = 1.0):
        if not weight > 0.0 or not gain >= 0.0:
            raise InputError(f"posture: weight > 0 and gain >= 0, got {weight} and {gain}")
        super().__init__(np.array(q_ref, dtype=float), weight, gain)


class PostureOptions(TermOptions):
    type: Literal["posture"]
    """A posture term that keeps the arm near q_ref."""
    weight: PositiveFloat
    """The term's weight in ``weight/2 |qd - gain (q_ref - q)|^2``."""
    gain: NonNegativeFloat = 1.0
    """Rate of the return to q_ref asked of the joint velocity [1/s]."""
    q_ref: list[FiniteFloat] | None = None
    """One position per joint [rad or m], as robot.q0; default: q0."""

    def build(self, context: BuildContext, key: str) -> Posture:
        robot = context.robot
        if self.q_ref is None:
            q_ref = context.q0
        elif len(self.q_ref) != robot.nv:
            names = ", ".join(robot.joint_names)
            raise ConfigError(f"{key}.q_ref: {len(self.q_ref)} values, the robot needs "
                              f"{robot.nv} (one per joint: {names})")
        else:
            q_ref = robot.configuration(self.q_ref)
        return Posture(q_ref, self.weight, self.gain)
