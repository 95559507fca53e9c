"""Circles in the plane of two task axes: the paper's (Sec. 4.1) and any other."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ...errors import ConfigError
from ...native import core
from ...schema import Axis, FiniteFloat, PositiveFloat
from . import TrajectoryOptions


@dataclass(frozen=True)
class Circle:
    """A circle through ``start`` in the plane of two task axes.

    x_d(t) = c + r (cos(phi + w t), sin(phi + w t)) on the axes ``plane``, with the centre
    c = start - r (cos phi, sin phi); the other task axes hold their start value.
    ``phase`` phi is the angle of the start point seen from the centre [rad], ``omega`` w the
    angular speed [rad/s] (positive: counter-clockwise from the first plane axis to the second).
    """

    start: np.ndarray
    radius: float = 1.0
    omega: float = 1.0
    phase: float = np.pi / 2
    plane: tuple[int, int] = (0, 1)

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Computed by the core (cpp/src/trajectories.cpp)."""
        t = np.asarray(t, dtype=float)
        x_des, xdot_des = np.empty((t.size, self.start.size)), np.empty((t.size, self.start.size))
        core.circle_along(self.start, self.radius, self.omega, self.phase, *self.plane, t, x_des,
                          xdot_des)
        return x_des, xdot_des


def paper_circle(start: np.ndarray, plane: tuple[int, int] = (0, 1)) -> Circle:
    """The paper's command xd_d(t) = (-cos t, -sin t) from the start point (Sec. 4.1).

    Integrated, x_d(t) = start + (-sin t, cos t - 1): a unit circle below the start point,
    period 2 pi s (ERRATA, experiments).
    """
    return Circle(start=start, radius=1.0, omega=1.0, phase=np.pi / 2, plane=plane)


class _InAPlane(TrajectoryOptions):
    plane: tuple[Axis, Axis] | None = None
    """The circle's plane, two of the task axes; default: the first two."""

    def _plane(self, axes: list[str]) -> tuple[int, int]:
        """The plane's axes as indices into the task axes. Raises ConfigError."""
        plane_axes = self.plane or tuple(axes[:2])
        if len(plane_axes) < 2 or plane_axes[0] == plane_axes[1]:
            raise ConfigError("trajectory.plane: a circle needs two distinct task axes")
        missing = [a for a in plane_axes if a not in axes]
        if missing:
            raise ConfigError(f"trajectory.plane: axis {missing[0]} is not among the task axes")
        return axes.index(plane_axes[0]), axes.index(plane_axes[1])


class PaperCircleOptions(_InAPlane):
    """xd_d(t) = (-cos t, -sin t) from the start point, in the plane of ``plane``."""

    type: Literal["paper_circle"]
    """The paper's unit circle at 1 rad/s, starting where the frame starts."""

    def build(self, start: np.ndarray, axes: list[str]) -> Circle:
        return paper_circle(start, self._plane(axes))


class CircleOptions(_InAPlane):
    """A circle through the start point, in the plane of ``plane``."""

    type: Literal["circle"]
    """A circle of any radius and speed through the start point."""
    radius: PositiveFloat = 1.0
    """Radius [m]."""
    omega: FiniteFloat = 1.0
    """Angular speed [rad/s]; negative: clockwise in the plane."""
    phase: FiniteFloat = math.pi / 2
    """Angle of the start point from the centre [rad]."""

    def build(self, start: np.ndarray, axes: list[str]) -> Circle:
        return Circle(start, self.radius, self.omega, self.phase, self._plane(axes))
