"""A frame's orientation follows a desired rotation R_d(t) (the pose tasks' three more rows)::

    e = log3(R_d^T R)                   the rotation [rad] from the desired orientation to the
                                        actual one, in the desired frame's axes
    J_e = Jlog3(R_d^T R) J_w            J_w: the frame's angular velocity in its own axes
    ff = Jlog3(R_d^T R) R^T R_d w_d     w_d: R_d's angular velocity in its own axes

With R = R_d exp(e), de/dt = Jlog3 (w - R^T R_d w_d), so J_e qd = ff - K e gives de/dt = -K e.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ...errors import ConfigError, ModelError
from ...native import core
from ...schema import Text
from ..context import BuildContext
from ..trajectories.orientation import Orientation, rpy_matrix
from . import Task, TaskOptions, TaskView, row_gains, task_weight


class FrameOrientation(core.FrameOrientation):
    """The orientation of frame ``frame_id`` following ``orientation``; its rows computed by
    the core (cpp/src/tasks/frame_orientation.cpp), ``compute(state, reference, i)``."""

    def __init__(
        self, frame: str, frame_id: int, orientation: Orientation, gain: np.ndarray | float = 0.0,
        weight: float = 1.0,
    ):
        super().__init__(frame_id, row_gains(gain, 3), task_weight(weight))
        self.frame = frame
        self.orientation = orientation

    @property
    def what(self) -> str:
        return f"the orientation of frame '{self.frame}'"

    def reference(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R_d (N, 3, 3), w_d (N, 3) [rad/s], in R_d's axes)."""
        return self.orientation.sample(t)

    def view(self) -> TaskView:
        """An angle, and its frame."""
        return TaskView(self.what, "rad", (), self.frame_id)


class FrameOrientationOptions(TaskOptions):
    """From the start orientation to ``trajectory.goal_rpy`` in ``trajectory.rotate_time``
    (held at the start without a goal)."""

    type: Literal["frame_orientation"]
    """The orientation of a frame, in the world's axes (3 rows)."""
    frame: Text = "ee"
    """The frame, by its URDF name."""

    @property
    def n_rows(self) -> int:
        return 3

    def build(self, context: BuildContext, key: str, gain: np.ndarray, weight: float) -> Task:
        try:
            frame_id = context.robot.frame_id(self.frame)
        except ModelError as exc:
            raise ConfigError(f"{key}.frame: {exc}") from None
        start = context.start.frame(frame_id)[0].rotation.copy()
        timing = context.trajectory
        goal = start if timing.goal_rpy is None else rpy_matrix(timing.goal_rpy)
        orientation = Orientation(start, goal, timing.rotate_time)
        return FrameOrientation(self.frame, frame_id, orientation, gain, weight)
