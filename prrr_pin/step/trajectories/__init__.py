"""Desired task-space trajectories: x_d(t) [m] and its derivative xd_d(t) [m/s].

Every trajectory starts at the frame's start position, so that the error e = x - x_d is zero
at t = 0 and any later error is tracking error. ``sample`` is vectorised over time: the step
loop evaluates the reference a few thousand samples at a time.

A trajectory is built by its options, the config's ``trajectory`` section (a ``type`` tag,
the run's timing, and its own keys); :mod:`prrr_pin.registry` lists the built-in ones.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from ...schema import FiniteFloat, PositiveFloat, Section


class Trajectory(Protocol):
    start: np.ndarray

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) times [s] -> x_d (N, m) [m] and xd_d (N, m) [m/s]."""
        ...


class TrajectoryOptions(Section):
    """The ``trajectory`` section's keys that every type has: the run's timing, and the goal
    orientation of pose tasks."""

    dt: PositiveFloat = 1e-3
    """Control period: the length of one step [s]."""
    duration: PositiveFloat = 2 * math.pi
    """Length of the run [s]."""
    goal_rpy: tuple[FiniteFloat, FiniteFloat, FiniteFloat] | None = None
    """Pose tasks: a goal orientation (URDF roll, pitch, yaw [rad], world frame) reached in
    ``rotate_time``; default: the start orientation held."""
    rotate_time: PositiveFloat = 2.0
    """Time to reach ``goal_rpy`` [s], minimum-jerk about one fixed axis."""

    @property
    def n_steps(self) -> int:
        return max(1, round(self.duration / self.dt))

    def notes(self) -> list[str]:
        """What the run will do that the keys may not mean: a goal it ends before reaching."""
        if self.goal_rpy is not None and self.rotate_time > self.duration:
            return [f"trajectory.rotate_time: {self.rotate_time:g} s, longer than the run "
                    f"({self.duration:g} s): it ends before the goal orientation"]
        return []

    def build(self, start: np.ndarray, axes: list[str]) -> Trajectory:
        """The trajectory from ``start`` (m,) on the task axes ``axes``. Raises ConfigError
        naming the key."""
        raise NotImplementedError


def minimum_jerk(t: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """s(t) from 0 to 1 in ``duration`` [s], then 1, and ds/dt [1/s]: s(tau) = 10 tau^3 -
    15 tau^4 + 6 tau^5, tau = t / duration, zero velocity and acceleration at both ends."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    return s, 30.0 * tau**2 * (1.0 - tau) ** 2 / duration
