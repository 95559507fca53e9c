"""A frame's position on chosen world axes follows the run's trajectory (paper eq. 2):

    e = x(q) - x_d(t)     J_e = the frame Jacobian's linear rows     ff = xd_d(t)

so J_e qd = xd_d - K e is the paper's v = xd_d + K (x_d - x) (ERRATA, drift correction).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ...errors import ConfigError, ModelError
from ...native import core
from ...schema import AXES, TaskAxes, Text
from ..context import BuildContext
from ..state import KinematicState
from ..trajectories import Trajectory
from ..trajectories.line import Line
from . import Task, TaskOptions, TaskView, row_gains, task_weight


class FramePosition(core.FramePosition):
    """The position of frame ``frame_id`` on ``axes`` (indices into x, y, z) following
    ``trajectory`` [m]; its rows computed by the core (cpp/src/tasks/frame_position.cpp),
    ``compute(state, reference, i)``."""

    def __init__(
        self, frame: str, frame_id: int, axes: list[int], trajectory: Trajectory,
        gain: np.ndarray | float = 0.0, weight: float = 1.0,
    ):
        axes = list(axes)
        super().__init__(frame_id, axes, row_gains(gain, len(axes)), task_weight(weight))
        self.frame = frame
        self.trajectory = trajectory
        self._rows = _row_selector(axes)

    @property
    def what(self) -> str:
        return f"the position of frame '{self.frame}'"

    def reference(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x_d (N, rows) [m], xd_d (N, rows) [m/s])."""
        return self.trajectory.sample(t)

    def view(self) -> TaskView:
        """A point on its axes, and its frame."""
        return TaskView(self.what, "m", tuple(self.axes), self.frame_id)

    def position(self, state: KinematicState) -> np.ndarray:
        """x(q) on the task's axes [m] (a new array)."""
        return state.frame(self.frame_id)[0].translation[self._rows].copy()


class FramePositionOptions(TaskOptions):
    type: Literal["frame_position"]
    """The position of a frame's origin on some of the world's axes (a row per axis)."""
    frame: Text = "ee"
    """The frame, by its URDF name."""
    axes: TaskAxes = Field(default=["x", "z"])
    """The world axes the task controls, distinct."""

    reference: Literal["trajectory", "start"] = "trajectory"
    """What the position follows: the run's trajectory from the frame's start position, or
    that start position, held (a second point kept where it is)."""

    @property
    def n_rows(self) -> int:
        return len(self.axes)

    def build(self, context: BuildContext, key: str, gain: np.ndarray, weight: float) -> Task:
        try:
            frame_id = context.robot.frame_id(self.frame)
        except ModelError as exc:
            raise ConfigError(f"{key}.frame: {exc}") from None
        rows = [AXES.index(a) for a in self.axes]
        start = context.start.frame(frame_id)[0].translation[rows].copy()
        if self.reference == "start":
            held = Line(start, start, context.trajectory.duration)
            return FramePosition(self.frame, frame_id, rows, held, gain, weight)
        try:
            trajectory = context.trajectory.build(start, list(self.axes))
        except ConfigError as exc:
            hint = "" if key == "robot" else (" (or give the task reference: start, to hold "
                                              "its start position)")
            raise ConfigError(f"{key}: on axes {', '.join(self.axes)}: {exc}{hint}") from None
        return FramePosition(self.frame, frame_id, rows, trajectory, gain, weight)


def _row_selector(rows: list[int]) -> slice | np.ndarray:
    """Rows of the 6-D frame Jacobian as a slice where it can be one (a view, no copy)."""
    step = rows[1] - rows[0] if len(rows) > 1 else 1
    if step > 0 and rows == list(range(rows[0], rows[-1] + 1, step)):
        return slice(rows[0], rows[-1] + 1, step)
    return np.array(rows)
