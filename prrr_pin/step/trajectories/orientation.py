"""Desired orientations for pose tasks: R_d(t) and its angular velocity."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...deferred import deferred
from . import minimum_jerk

spatial = deferred("scipy.spatial")  # its transform.Rotation


@dataclass(frozen=True)
class Orientation:
    """From ``start`` to ``goal`` (3x3 rotations, world frame) about one fixed axis,
    minimum-jerk in ``duration`` seconds, then held.

    R_d(t) = R_0 exp(s(t) w) with w = log(R_0^T R_goal); its angular velocity, in its own axes,
    is ds/dt w [rad/s]. ``goal = start`` holds the start orientation.
    """

    start: np.ndarray
    goal: np.ndarray
    duration: float = 1.0

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) times [s] -> R_d (N, 3, 3) and its angular velocity (N, 3) [rad/s]."""
        Rotation = spatial.transform.Rotation
        w = Rotation.from_matrix(self.start.T @ self.goal).as_rotvec()
        s, sdot = minimum_jerk(t, self.duration)
        R = self.start @ Rotation.from_rotvec(s[:, None] * w).as_matrix()
        return R, sdot[:, None] * w


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The rotation of URDF roll, pitch, yaw [rad]: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    # lower case: fixed (extrinsic) axes
    return spatial.transform.Rotation.from_euler("xyz", rpy).as_matrix()
