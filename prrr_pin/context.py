"""The context a part is built in besides its own options (:mod:`prrr_pin.experiment` makes
it once per run): the robot, its start and the run's trajectory section."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .robot import Robot
from .state import KinematicState
from .trajectories import TrajectoryOptions


@dataclass(frozen=True)
class BuildContext:
    """What a part is built from besides its own options: the robot, the start q0 with the
    kinematic state there, and the run's trajectory section."""

    robot: Robot
    q0: np.ndarray
    start: KinematicState  #: updated at q0
    trajectory: TrajectoryOptions
