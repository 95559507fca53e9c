"""A to-and-fro move from rest: a squat, a sway."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ...errors import ConfigError
from ...native import core
from ...schema import FiniteFloat, PositiveFloat
from . import TrajectoryOptions


@dataclass(frozen=True)
class Sine:
    """x_d(t) = start + A (1 - cos(2 pi t / T)) / 2: from ``start`` [m] out to start + A and
    back every ``period`` T [s], at rest at t = 0."""

    start: np.ndarray
    amplitude: np.ndarray
    period: float

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Computed by the core (cpp/src/trajectories.cpp)."""
        t = np.asarray(t, dtype=float)
        x, xdot = np.empty((t.size, self.start.size)), np.empty((t.size, self.start.size))
        core.sine_along(self.start, self.amplitude, self.period, t, x, xdot)
        return x, xdot


class SineOptions(TrajectoryOptions):
    type: Literal["sine"]
    """Out from the start point by ``amplitude`` and back, every ``period``, from rest."""
    amplitude: list[FiniteFloat]
    """The farthest offset from the start on each task axis [m]."""
    period: PositiveFloat = 2.0
    """Time out and back [s]."""

    def build(self, start: np.ndarray, axes: list[str]) -> Sine:
        if len(self.amplitude) != len(axes):
            raise ConfigError(f"trajectory.amplitude: {len(self.amplitude)} values, the task "
                              f"needs {len(axes)} (one per task axis)")
        return Sine(start, np.array(self.amplitude, dtype=float), self.period)
