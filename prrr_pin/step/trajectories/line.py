"""A straight point-to-point move (the paper's "initial to desired point")."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ...errors import ConfigError
from ...schema import FiniteFloat, PositiveFloat
from . import TrajectoryOptions, minimum_jerk


@dataclass(frozen=True)
class Line:
    """A straight move from ``start`` to ``goal`` in ``duration`` seconds, then a hold, on the
    minimum-jerk time law."""

    start: np.ndarray
    goal: np.ndarray
    duration: float

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s, sdot = minimum_jerk(t, self.duration)
        delta = np.asarray(self.goal, dtype=float) - self.start
        return self.start + s[:, None] * delta, sdot[:, None] * delta


class LineOptions(TrajectoryOptions):
    type: Literal["line"]
    """A straight minimum-jerk move from the start point to ``goal``, then a hold."""
    goal: list[FiniteFloat]
    """The end point on the task axes [m]."""
    move_time: PositiveFloat
    """Time to reach the goal [s]; the run may hold it after."""

    def notes(self) -> list[str]:
        notes = super().notes()
        if self.move_time > self.duration:
            notes.append(f"trajectory.move_time: {self.move_time:g} s, longer than the run "
                         f"({self.duration:g} s): it ends before the goal")
        return notes

    def build(self, start: np.ndarray, axes: list[str]) -> Line:
        if len(self.goal) != len(axes):
            raise ConfigError(f"trajectory.goal: {len(self.goal)} values, the robot needs "
                              f"{len(axes)} (one per task axis)")
        return Line(start, np.array(self.goal, dtype=float), self.move_time)
