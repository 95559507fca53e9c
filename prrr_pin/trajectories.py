"""Desired task-space trajectories: x_d(t) [m] and its derivative xd_d(t) [m/s]; for pose tasks
also an orientation R_d(t) and its angular velocity.

Every trajectory starts at the frame's start position, so that the error e = x_d - x is zero at
t = 0 and any later error is tracking error. ``sample`` is vectorised over time: the step loop
evaluates the reference a few thousand samples at a time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.spatial.transform import Rotation


class Trajectory(Protocol):
    start: np.ndarray

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) times [s] -> x_d (N, m) [m] and xd_d (N, m) [m/s]."""
        ...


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
        t = np.asarray(t, dtype=float)
        angle = self.phase + self.omega * t
        x_des = np.tile(self.start, (t.size, 1))
        xdot_des = np.zeros_like(x_des)
        a, b = self.plane
        x_des[:, a] += self.radius * (np.cos(angle) - np.cos(self.phase))
        x_des[:, b] += self.radius * (np.sin(angle) - np.sin(self.phase))
        xdot_des[:, a] = -self.radius * self.omega * np.sin(angle)
        xdot_des[:, b] = self.radius * self.omega * np.cos(angle)
        return x_des, xdot_des


def paper_circle(start: np.ndarray, plane: tuple[int, int] = (0, 1)) -> Circle:
    """The paper's command xd_d(t) = (-cos t, -sin t) from the start point (Sec. 4.1).

    Integrated, x_d(t) = start + (-sin t, cos t - 1): a unit circle below the start point,
    period 2 pi s (ERRATA, experiments).
    """
    return Circle(start=start, radius=1.0, omega=1.0, phase=np.pi / 2, plane=plane)


@dataclass(frozen=True)
class Line:
    """A straight move from ``start`` to ``goal`` in ``duration`` seconds, then a hold.

    Minimum-jerk time law s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / duration:
    zero velocity and acceleration at both ends (the paper's "initial to desired point").
    """

    start: np.ndarray
    goal: np.ndarray
    duration: float

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s, sdot = minimum_jerk(t, self.duration)
        delta = np.asarray(self.goal, dtype=float) - self.start
        return self.start + s[:, None] * delta, sdot[:, None] * delta


def minimum_jerk(t: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """s(t) from 0 to 1 in ``duration`` [s], then 1, and ds/dt [1/s]."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    return s, 30.0 * tau**2 * (1.0 - tau) ** 2 / duration


@dataclass(frozen=True)
class Orientation:
    """A desired orientation for pose tasks: from ``start`` to ``goal`` (3x3 rotations, world
    frame) about one fixed axis, minimum-jerk in ``duration`` seconds, then held.

    R_d(t) = R_0 exp(s(t) w) with w = log(R_0^T R_goal); its angular velocity, in its own axes,
    is ds/dt w [rad/s]. ``goal = start`` holds the start orientation.
    """

    start: np.ndarray
    goal: np.ndarray
    duration: float = 1.0

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) times [s] -> R_d (N, 3, 3) and its angular velocity (N, 3) [rad/s]."""
        w = Rotation.from_matrix(self.start.T @ self.goal).as_rotvec()
        s, sdot = minimum_jerk(t, self.duration)
        R = self.start @ Rotation.from_rotvec(s[:, None] * w).as_matrix()
        return R, sdot[:, None] * w


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The rotation of URDF roll, pitch, yaw [rad]: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return Rotation.from_euler("xyz", rpy).as_matrix()  # lower case: fixed (extrinsic) axes
