"""The step loop: from q0, choose qd_k, integrate, record, N times.

Each step k at t_k = k dt fills one :class:`~prrr_pin.problem.StepProblem`::

    state    = kinematic state at q_k                 one Pinocchio pass: frames, J, D, g
    J, v     = each task's rows: J_e, ff - K e         e = actual - desired at t_k
    W, c     = the objective terms at q_k
    box, C   = the limits at (q_k, qd_k-1, dt)         qd_-1 = 0: the run starts at rest
    qd_k     = method.solve(problem)                  qdot, status, alpha, iterations
    q_k+1    = q_k (+) qd_k dt                         pin.integrate

q[k] and task_error[k] belong to t[k]; qdot[k] acts on [t[k], t[k+1]].
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .limits import Limits
from .methods import Method
from .native import core
from .objective import Objective
from .problem import StepProblem
from .recording import Recording
from .robot import Robot
from .state import KinematicState
from .tasks import Task

#: samples of the reference evaluated at a time: its temporaries stay below a megabyte however
#: long the run (cpp/src/constants.hpp)
CHUNK: int = core.CHUNK


class _Slot:
    """A task's place in the step problem: its rows of J and v, a scratch row for K e."""

    __slots__ = ("J", "feedback", "gain", "gained", "reference", "rows", "task", "v")

    def __init__(self, task: Task, rows: slice, problem: StepProblem):
        self.task, self.rows, self.gain = task, rows, task.gain
        self.J, self.v = problem.J[rows], problem.v[rows]
        self.gained = np.empty(task.n_rows)
        self.feedback = bool(task.gain.any())
        self.reference: Any = None  #: the task's reference over the current chunk


def task_rows(tasks: Sequence[Task]) -> list[slice]:
    """Each task's rows in the stacked problem."""
    ends = itertools.accumulate((task.n_rows for task in tasks), initial=0)
    return [slice(a, b) for a, b in itertools.pairwise(ends)]


def simulate(
    robot: Robot,
    tasks: Sequence[Task],
    objective: Objective,
    limits: Limits,
    method: Method,
    q0: np.ndarray,
    dt: float,
    n_steps: int,
    on_progress: Callable[[int], None] | None = None,
) -> Recording:
    """Run ``n_steps`` steps of ``dt`` seconds from ``q0``. The path and orientation arrays
    of the recording are left empty (:meth:`prrr_pin.experiment.Experiment.simulate` fills
    them).

    ``on_progress(k)`` is called about a hundred times in a run. Ctrl-C (KeyboardInterrupt)
    ends the run early and returns the steps done so far, with ``interrupted`` set.
    """
    nv, rows = robot.nv, task_rows(tasks)
    m = rows[-1].stop
    rec = Recording.allocate(n_steps, Recording.row_shapes(robot.nq, nv, m, 0, 0))
    np.multiply(np.arange(n_steps + 1, dtype=float), dt, out=rec.t)
    rec.step_time[:] = 0.0
    state, problem = KinematicState(robot), StepProblem(nv, m, limits.n_rows)
    problem.set_weights(np.concatenate([np.full(task.n_rows, task.weight) for task in tasks]))
    slots = [_Slot(task, r, problem) for task, r in zip(tasks, rows, strict=True)]
    t, report_every, clock = rec.t, max(1, n_steps // 100), time.perf_counter
    previous = np.zeros(nv)  # qd_-1: the run starts at rest
    rec.q[0] = q0
    done = 0
    try:
        for k in range(n_steps):
            start = clock()
            q = rec.q[k]
            state.update(q)
            i = k % CHUNK  # this step's sample in the current chunk of the references
            error = rec.task_error[k]
            for slot in slots:
                if i == 0:
                    slot.reference = slot.task.reference(t[k : k + CHUNK])
                e, J_e, ff = slot.task.compute(state, slot.reference, i)
                error[slot.rows] = e
                slot.J[:] = J_e
                if slot.feedback:  # v = ff - K e
                    np.subtract(ff, np.multiply(slot.gain, e, out=slot.gained), out=slot.v)
                else:
                    slot.v[:] = ff
            got_terms = clock()
            objective.fill(state, problem.W, problem.c)
            problem.lower, problem.upper = lower, upper = limits.box(q, previous, dt)
            if limits.n_rows:
                limits.fill_rows(state, previous, dt, problem)
            result = method.solve(problem)
            solved = clock()
            qdot = result.qdot
            rec.q[k + 1] = robot.integrate(q, qdot, dt)
            integrated = clock()
            rec.qdot_min[k] = lower
            rec.qdot_max[k] = upper
            rec.qdot[k] = qdot
            rec.status[k] = result.status
            rec.alpha[k] = result.alpha
            rec.iterations[k] = result.iterations
            previous = rec.qdot[k]
            done = k + 1
            if on_progress is not None and k % report_every == 0:
                on_progress(k)
            phases = rec.step_time[k]
            phases[0] = got_terms - start
            phases[1] = solved - got_terms - result.solver_time
            phases[2] = result.solver_time
            phases[3] = integrated - solved
            phases[4] = clock() - integrated
        if on_progress is not None:
            on_progress(n_steps)
    except KeyboardInterrupt:
        rec = rec.truncated(done)
    state.update(rec.q[done])
    for task, r in zip(tasks, rows, strict=True):
        rec.task_error[done, r] = task.compute(state, task.reference(t[done : done + 1]), 0)[0]
    return rec
