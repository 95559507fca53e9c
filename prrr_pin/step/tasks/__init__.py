"""Tasks: what the motion must do, each as rows of one equation on the joint velocity.

A task has an error e(q, t) (actual minus desired) and its Jacobian J_e = de/dq, and asks

    J_e qd = ff - K e                                                (one row each)

with ff the feed-forward that makes de/dt = -K e on the rows where the task is met. Every
task uses this one sign convention. Tasks stack: their rows, in order, are the problem's
(J, v); the hard methods meet them exactly, the soft ones weigh each task's rows by its
``weight``. A task's rows are a function of (q, t) alone: computing them twice gives the same
rows.

A task says what a run shows of it (:class:`TaskView`): the recording keeps its rows of the
stacked error as a block of its own, the figures plot each block, and the figures and the
replay draw the desired and actual path of a task whose rows are a point on world axes, and
mark a task's frame. A task is built by its options (a config section with a ``type`` tag)
from a :class:`~prrr_pin.schema.BuildContext`; :mod:`prrr_pin.registry` lists the built-in
ones.
"""

from __future__ import annotations

import itertools
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import numpy as np
from pydantic import field_serializer

from ...errors import InputError
from ...native import core
from ...schema import Gain, Section, TaskWeight
from ..context import BuildContext
from ..recording import TaskBlock, TaskView
from ..state import KinematicState
from ..trajectories import TrajectoryOptions


def row_gains(gain: np.ndarray | float, n_rows: int) -> np.ndarray:
    """(n_rows,) a task's feedback gain K of each row [1/s], from one or one per row."""
    return np.broadcast_to(np.asarray(gain, dtype=float), (n_rows,)).copy()


def task_weight(weight: float) -> float:
    """The soft methods' weight on ``|J_e qd - v|^2`` of a task's rows. Raises InputError."""
    if not float(weight) > 0.0:
        raise InputError(f"a task's weight must be positive, got {weight}")
    return float(weight)


def view_of(task: Any) -> TaskView:
    """The task's :class:`~prrr_pin.step.recording.TaskView`: its own ``view()``, else its name
    alone."""
    view = getattr(task, "view", None)
    return view() if view is not None else TaskView(getattr(task, "what", type(task).__name__))


def task_blocks(tasks: Sequence[Any]) -> tuple[TaskBlock, ...]:
    """Each task's view and its rows in the stacked problem (and in the recorded error)."""
    ends = itertools.accumulate((task.n_rows for task in tasks), initial=0)
    return tuple((view_of(task), slice(a, b))
                 for task, (a, b) in zip(tasks, itertools.pairwise(ends), strict=True))


class Task(ABC):
    """Rows of J_e qd = ff - K e. Subclasses set ``n_rows`` and implement the two methods (the
    built-in tasks subclass the core's classes instead, which compute their rows)."""

    n_rows: int

    def __init__(self, gain: np.ndarray | float = 0.0, weight: float = 1.0):
        self.gain = row_gains(gain, self.n_rows)  #: (n_rows,) the feedback gain K [1/s]
        self.weight = task_weight(weight)  #: the soft methods' weight of its rows

    @property
    def what(self) -> str:
        """The task in a message: "frame 'ee'", "the centre of mass"."""
        return f"the {type(self).__name__} task"

    def view(self) -> TaskView:
        """What a run shows of it: here its name alone (its error plotted, nothing drawn)."""
        return TaskView(self.what)

    @abstractmethod
    def reference(self, t: np.ndarray) -> Any:
        """The desired motion at times t (N,) [s], in the form :meth:`compute` reads."""

    @abstractmethod
    def compute(
        self, state: KinematicState, reference: Any, i: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(e (n_rows,), J_e (n_rows, nv), ff (n_rows,)) at the state's q and sample i of
        ``reference``: new arrays, or views of arrays made for this call."""


#: the core's tasks (the built-in ones) are tasks too
Task.register(core.Task)


class TaskOptions(Section):
    """A task's config: its ``type`` tag, a gain and a weight that default to the ``ik``
    section's ``K`` and ``wt``, and the trajectory its reference follows, by default the
    ``trajectory`` section's."""

    K: Gain | None = None
    """Feedback gain [1/s] of the task's error, one for all its rows or one per row; default:
    ik.K."""
    weight: TaskWeight | None = None
    """The task's weight in the soft methods (drift_qp); default: ik.wt."""
    trajectory: TrajectoryOptions | None = None
    """Its own path, by its ``type`` and keys as in the trajectory section (a hand on a circle
    while the centre of mass sways), timed by the run's dt and duration; default: the
    trajectory section's."""

    @field_serializer("trajectory")
    def _untimed(self, own: TrajectoryOptions | None) -> dict[str, Any] | None:
        """Written without the run's timing, which is the trajectory section's."""
        return None if own is None else own.model_dump(mode="json", exclude={"dt", "duration"})

    @property
    def n_rows(self) -> int:
        """The task's rows (known before the robot is)."""
        raise NotImplementedError

    def build(self, context: BuildContext, key: str, gain: np.ndarray, weight: float) -> Task:
        """The task on the context's robot; ``key`` is this section's key path, for errors.
        Raises ConfigError naming the key."""
        raise NotImplementedError
