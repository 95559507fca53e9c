"""Contacts: frames held where they start, a foot on the ground or a hand on a wall, as hard
rows of the step (equalities, l = u):

    J_i qd = -K e_i

e_i the frame's drift from its start pose: its position on the world axes and, for a flat
contact (``orientation``), its orientation, log3(R_0^T R). The drift the step's first-order
integration leaves is pulled back at the rate K [1/s].
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ...errors import ConfigError, ModelError
from ...native import core
from ...robot import Robot
from ...schema import PositiveFloat, Text
from ..context import BuildContext
from ..paths import poses_along
from . import LimitOptions


class ContactLimit(core.ContactLimit):
    """The frames ``frame_ids`` held at ``positions`` (frames, 3) [m] and ``rotations``
    (frames, 3, 3); computed by the core (cpp/src/limits/contact.cpp)."""

    def __init__(self, names: list[str], frame_ids: list[int], positions: np.ndarray,
                 rotations: np.ndarray, orientation: bool, gain: float):
        super().__init__(list(frame_ids), np.asarray(positions, dtype=float).reshape(-1, 3),
                         np.asarray(rotations, dtype=float).reshape(-1, 9), orientation,
                         float(gain))
        self.names = list(names)


def held_drift(limit: ContactLimit, robot: Robot, q: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Along configurations q (S, nq): each held frame's distance from its held position [m]
    (S, frames) and, for flat contacts, the angle of R_0^T R [rad] (S, frames; no columns for
    point contacts), by forward kinematics in the core."""
    along = poses_along(robot)
    distance, angle = np.empty((len(q), len(limit.names))), []
    for i, frame in enumerate(limit.frame_ids):
        pose = along(q, frame)[1]
        distance[:, i] = np.linalg.norm(pose[:, :3, 3] - limit.held_positions[i], axis=1)
        if limit.orientation:
            turn = limit.held_rotations[i].reshape(3, 3).T @ pose[:, :3, :3]
            sine = 0.5 * np.linalg.norm(turn - turn.transpose(0, 2, 1), axis=(1, 2)) / np.sqrt(2)
            cosine = 0.5 * (np.trace(turn, axis1=1, axis2=2) - 1.0)
            angle.append(np.arctan2(sine, cosine))
    return distance, np.column_stack(angle) if angle else np.empty((len(q), 0))


class ContactLimitOptions(LimitOptions):
    type: Literal["contact"]
    """Frames held where they start (feet, hands): hard rows of the step."""
    frames: list[Text] = Field(min_length=1)
    """The frames held, by their URDF names."""
    orientation: bool = False
    """Hold their orientation too (a flat foot); default: their position (a point foot)."""
    K: PositiveFloat = 100.0
    """Rate [1/s] at which a frame's drift is pulled back."""

    def build(self, context: BuildContext, key: str) -> ContactLimit:
        robot = context.robot
        if len(set(self.frames)) != len(self.frames):
            raise ConfigError(f"{key}.frames: a frame named twice")
        ids = []
        for i, frame in enumerate(self.frames):
            try:
                ids.append(robot.frame_id(frame))
            except ModelError as exc:
                raise ConfigError(f"{key}.frames[{i}]: {exc}") from None
        if self.K * context.trajectory.dt >= 2.0:
            raise ConfigError(f"{key}.K: {self.K:g} with trajectory.dt "
                              f"{context.trajectory.dt:g}: K dt must stay below 2")
        poses = [context.start.frame(i)[0] for i in ids]
        return ContactLimit(self.frames, ids, np.array([p.translation for p in poses]),
                            np.array([p.rotation for p in poses]), self.orientation, self.K)
