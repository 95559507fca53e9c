"""What a run traces in the world: the poses along its recorded configurations (forward
kinematics in a loop in the core), and the actual and desired path of each task whose rows
are a point on world axes. The figures and the replay draw both from here, so a new task that
says it is a point (:class:`~prrr_pin.step.recording.TaskView`) is drawn by either unchanged."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..native import core
from ..robot import Robot
from .recording import Recording, TaskView

#: (q (F, nq), frame) -> ((F, njoints, 4, 4) world poses of the joint frames, the universe
#: first; (F, 4, 4) of the frame, homogeneous [m]; (F, 3) the centre of mass [m])
PosesAlong = Callable[[np.ndarray, int], tuple[np.ndarray, ...]]


def poses_along(robot: Robot) -> PosesAlong:
    """The poses along configurations of ``robot``, by forward kinematics in a loop in the
    core."""
    dynamics = core.Dynamics(robot.core_model)

    def along(q: np.ndarray, frame_id: int) -> tuple[np.ndarray, ...]:
        joints, frame = np.empty((len(q), 16 * dynamics.njoints)), np.empty((len(q), 16))
        com = np.empty((len(q), 3))
        dynamics.poses_along(q, frame_id, joints, frame, com)
        return joints.reshape(len(q), -1, 4, 4), frame.reshape(len(q), 4, 4), com

    return along


@dataclass(frozen=True)
class TaskPath:
    """A point task's path at some recorded samples: its view, its place in the recording's
    task list, and its frame's actual and desired world positions (S, 3) [m]."""

    view: TaskView
    index: int
    actual: np.ndarray
    desired: np.ndarray


def task_paths(rec: Recording, along: PosesAlong, steps: np.ndarray) -> list[TaskPath]:
    """The path of each task of ``rec`` that is a point on world axes, a frame's or the centre
    of mass, at the samples ``steps``: the actual one by forward kinematics of q, the desired
    one the actual less the recorded error e = actual - desired on the task's axes (the actual
    one on the axes it leaves free)."""
    paths = []
    for index, (view, rows) in enumerate(rec.tasks):
        if not view.axes or (view.frame_id is None and not view.com):
            continue
        _, frame, com = along(rec.q[steps], 0 if view.frame_id is None else view.frame_id)
        actual = com if view.com else frame[:, :3, 3]
        desired = actual.copy()
        desired[:, list(view.axes)] -= rec.task_error[steps, rows]
        paths.append(TaskPath(view, index, actual, desired))
    return paths
