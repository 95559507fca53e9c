"""The context a part is built in besides its own options (:mod:`prrr_pin.experiment` makes
it once per run): the robot, its start, the run's trajectory section and the limits built so
far."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..robot import Robot
from .state import KinematicState
from .trajectories import TrajectoryOptions


@dataclass(frozen=True)
class BuildContext:
    """What a part is built from besides its own options: the robot, the start q0 with the
    kinematic state there, the run's trajectory section, and for a limit those listed before
    it (built, in order). A part adds to ``notes`` what it will do that its keys do not say, a
    line each (``validate`` and ``run`` print them)."""

    robot: Robot
    q0: np.ndarray
    start: KinematicState  #: updated at q0
    trajectory: TrajectoryOptions
    limits: tuple[Any, ...] = ()
    notes: list[str] = field(default_factory=list)


def refuse_floating_base(robot: Robot, key: str, part: str) -> None:
    """A part written for a fixed base, where the world takes whatever the joints push on:
    on a free-flyer base its joints' torques depend on the contact forces, which the step
    does not solve for. Raises ConfigError naming ``key``."""
    if robot.floating_base:
        raise ConfigError(f"{key}: {part} reads the joints' torques, which on a free-flyer base "
                          f"({robot.source}) depend on the contact forces the step does not "
                          "solve for: give it a fixed-base robot")
