"""The step loop: from q0, choose qd_k, integrate, record, N times, in the compiled core
(``cpp/src/loop.cpp``). Each step k at t_k = k dt fills one
:class:`~prrr_pin.step.problem.StepProblem`::

    state    = kinematic state at q_k                 one Pinocchio pass: frames, J, D, g
    J, v     = each task's rows: J_e, ff - K e         e = actual - desired at t_k
    W, c     = the objective terms at q_k              each term's parts, summed
    box, C   = the limits at (q_k, qd_k-1, dt)         qd_-1 = 0: the run starts at rest;
                                                      each box clipped into the one so far
    qd_k     = method.solve(problem)                  qdot, status, alpha, iterations
    q_k+1    = q_k (+) qd_k dt                         pin.integrate

q[k] and task_error[k] belong to t[k]; qdot[k] acts on [t[k], t[k+1]].

The built-in tasks, objective terms, limits and methods are the core's classes, copied into a
:func:`pipeline`; a part of your own, written in Python, is called from the compiled step
(only its own call costs Python time). A pipeline runs a whole experiment (:func:`simulate`)
or one step at a time in your own loop::

    core = loop.pipeline(robot, [task], objective, limits, method)
    core.set_reference(0, x_des[None], xdot_des[None])  # task 0's desired sample(s)
    result = core.step(q, qdot_previous, dt, 0)         # at sample 0: qdot, status, ...
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from .. import interrupts
from ..native import core
from ..robot import Robot
from .limits import Inequality, Limits
from .methods import Method
from .objective import Objective, ObjectiveTerm, defines
from .recording import Recording, StepEnergy, TaskBlock
from .tasks import Task, task_blocks

#: samples of the reference evaluated at a time: its temporaries stay below a megabyte however
#: long the run (cpp/src/constants.hpp)
CHUNK: int = core.CHUNK


def chunks(n: int, size: int) -> Iterator[slice]:
    """[0, n) as slices of ``size`` samples, the last one shorter: what a long run's
    temporaries are made for, one at a time."""
    return (slice(k, min(k + size, n)) for k in range(0, n, size))


#: each kind of the core's parts: how a pipeline takes one (a copy), and the Python methods
#: that compute it (a Python subclass overriding one is called as a part of your own)
_KINDS: tuple[tuple[type, str, tuple[str, ...]], ...] = (
    (core.Task, "task", ("compute",)),
    (core.Term, "term", ("quadratic", "linear")),
    (core.BoxLimit, "limit", ("bounds",)),
    (core.RowLimit, "inequality", ("rows",)),
    (core.Method, "method", ("solve",)),
)


def in_core(part: Any) -> str | None:
    """The Builder method that copies ``part`` into a pipeline, where the core computes it
    whole (a built-in part, or a subclass that overrides none of its computation); None
    where Python must be called."""
    kind = type(part)
    if kind not in _DECIDED:
        _DECIDED[kind] = _in_core(kind)
    return _DECIDED[kind]


#: :func:`in_core` of each part class met so far, decided at its first part (a method given
#: to the class after that is not seen); a class leaves it when it is freed
_DECIDED: weakref.WeakKeyDictionary[type, str | None] = weakref.WeakKeyDictionary()


def _in_core(kind: type) -> str | None:
    for base, add, computes in _KINDS:
        if issubclass(kind, base):
            own = next(c for c in kind.__mro__ if c.__module__ == core.__name__)
            same = all(getattr(kind, name, None) is getattr(own, name, None)
                       for name in computes)
            return add if same else None
    return None


def _python_part(builder: Any, part: Any) -> None:
    """A part of your own (or a subclass of a built-in one that computes in Python), called
    from the compiled step with the step's :class:`~prrr_pin.step.state.KinematicState` (a method:
    with the step's :class:`~prrr_pin.step.problem.StepProblem`)."""
    if isinstance(part, Task):
        builder.python_task(part, part.n_rows, part.gain, part.weight)
    elif isinstance(part, ObjectiveTerm):
        builder.python_term(part, defines(part, "quadratic"), defines(part, "linear"))
    elif isinstance(part, Inequality):
        builder.python_inequality(part, part.n_rows)
    elif hasattr(part, "solve"):
        builder.python_method(part)
    else:
        builder.python_limit(part)


def pipeline(
    robot: Robot, tasks: Sequence[Task], objective: Objective, limits: Limits, method: Method
) -> Any:
    """The core's pipeline of these parts, on a copy of the robot's own model (its
    :attr:`~prrr_pin.robot.Robot.core_model`: any model crosses). The method comes last: a
    method of your own is built for the parts before it."""
    builder = core.Builder(robot.core_model)
    for part in (*tasks, *objective.terms, *limits.limits, method):
        add = in_core(part)
        if add is None:
            _python_part(builder, part)
        else:
            getattr(builder, add)(part)
    return builder.build()


def _nothing(k: int) -> None:
    pass


def simulate(robot: Robot, tasks: Sequence[Task], objective: Objective, limits: Limits,
             method: Method, q0: np.ndarray, dt: float, n: int,
             on_progress: Callable[[int], None] | None = None,
             path: int | None = None, blocks: Sequence[TaskBlock] | None = None) -> Recording:
    """Run ``n`` steps of ``dt`` seconds from ``q0``. With ``path`` (a task's index), the
    recording's x_des and xdot_des are that task's reference as the steps were given it; x
    and the orientation error are left empty (:meth:`prrr_pin.experiment.Experiment.simulate`
    fills them). ``blocks`` are the tasks' :func:`~prrr_pin.step.tasks.task_blocks`, where the
    caller has them.

    ``on_progress(k)`` is called at most a hundred times and a thousand times a second, and
    at the end (``k = n``). Ctrl-C (KeyboardInterrupt,
    or SIGTERM and SIGHUP: :mod:`prrr_pin.interrupts`) ends the run at the core's next report
    and returns the steps done so far, with ``interrupted`` set."""
    t = np.arange(n + 1, dtype=float) * dt
    core_run = pipeline(robot, tasks, objective, limits, method)
    copied = [in_core(task) is not None for task in tasks]  # as the pipeline took them
    rows = 0 if path is None else tasks[path].n_rows
    x_des, xdot_des = np.empty((n + 1, rows)), np.empty((n + 1, rows))

    def references(k0: int, k1: int) -> list[Any]:
        """Each task's reference at samples [k0, k1): a built-in one's as tables with a row
        per sample, a Python task's as its ``reference`` gives it."""
        tables = []
        for i, (task, as_tables) in enumerate(zip(tasks, copied, strict=True)):
            reference = task.reference(t[k0:k1])
            if i == path:
                x_des[k0:k1], xdot_des[k0:k1] = reference
            if as_tables:
                reference = [np.ascontiguousarray(a, float).reshape(k1 - k0, -1)
                             for a in reference]
            tables.append(reference)
        return tables

    progress = on_progress or _nothing
    with interrupts.deferred() as stop:  # Ctrl-C: the core stops at its next report

        def report(k: int) -> bool:
            try:
                progress(k)
            except KeyboardInterrupt:  # raised by the callback itself
                stop.requested = True
            return stop.requested

        run = core_run.run(q0, dt, n, references, report)
    done = run.done
    empty = np.zeros((done + 1, 0))
    kinetic, potential, gravity, values = run.take_energy()
    return Recording(
        t=t[: done + 1], q=run.q[: done + 1], task_error=run.task_error[: done + 1], x=empty,
        x_des=x_des[: done + 1], xdot_des=xdot_des[: done + 1], orientation_error=empty,
        qdot=run.qdot[:done],
        qdot_min=run.qdot_min[:done], qdot_max=run.qdot_max[:done],
        status=run.status[:done], alpha=run.alpha[:done],
        iterations=run.iterations[:done], step_time=run.step_time[:done],
        interrupted=done < n, tasks=task_blocks(tasks) if blocks is None else tuple(blocks),
        at_steps=StepEnergy(kinetic[:done], potential[: done + 1], gravity[:done], values[:done]))
