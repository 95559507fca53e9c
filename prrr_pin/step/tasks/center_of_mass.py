"""The robot's centre of mass on chosen world axes follows the run's trajectory:

    e = c(q) - c_d(t)     J_e = the rows of J_c = dc/dq     ff = cd_d(t)

with c the mass-weighted mean of the bodies' centres of mass (Pinocchio's), the whole body's,
a free-flyer base included: the task a legged robot balances and squats with.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ...errors import ConfigError
from ...native import core
from ...schema import AXES, TaskAxes
from ..context import BuildContext
from ..trajectories import Trajectory
from ..trajectories.line import Line
from . import Task, TaskOptions, TaskView, row_gains, task_weight


class CenterOfMass(core.CenterOfMass):
    """The centre of mass on ``axes`` (indices into x, y, z) following ``trajectory`` [m];
    its rows computed by the core (cpp/src/tasks/center_of_mass.cpp), ``compute(state,
    reference, i)``."""

    def __init__(self, axes: list[int], trajectory: Trajectory, gain: np.ndarray | float = 0.0,
                 weight: float = 1.0):
        axes = list(axes)
        super().__init__(axes, row_gains(gain, len(axes)), task_weight(weight))
        self.trajectory = trajectory

    @property
    def what(self) -> str:
        return "the centre of mass"

    def reference(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(c_d (N, rows) [m], cd_d (N, rows) [m/s])."""
        return self.trajectory.sample(t)

    def view(self) -> TaskView:
        """A point on its axes."""
        return TaskView(self.what, "m", tuple(self.axes), com=True)


class CenterOfMassOptions(TaskOptions):
    type: Literal["center_of_mass"]
    """The robot's centre of mass on some of the world's axes (a row per axis)."""
    axes: TaskAxes = Field(default=["x", "y", "z"])
    """The world axes the task controls, distinct."""
    reference: Literal["trajectory", "start"] = "trajectory"
    """What it follows: the run's trajectory from its start position, or that position held."""

    @property
    def n_rows(self) -> int:
        return len(self.axes)

    def build(self, context: BuildContext, key: str, gain: np.ndarray, weight: float) -> Task:
        if not context.robot.total_mass() > 0.0:
            raise ConfigError(f"{key}: {context.robot.source} has no moving mass (0 kg): its "
                              "centre of mass is nowhere")
        rows = [AXES.index(a) for a in self.axes]
        start = context.start.com()[rows]
        if self.reference == "start":
            held = Line(start, start, context.trajectory.duration)
            return CenterOfMass(rows, held, gain, weight)
        try:
            trajectory = context.trajectory.build(start, list(self.axes))
        except ConfigError as exc:
            raise ConfigError(f"{key}: on axes {', '.join(self.axes)}: {exc} (or give the task "
                              "reference: start, to hold its start position)") from None
        return CenterOfMass(rows, trajectory, gain, weight)
