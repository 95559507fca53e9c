"""The compiled core's step loop (``cpp/``, built with the package). The built-in tasks,
objective terms and limits are the core's own classes, copied into a pipeline; each built-in
method has a C++ counterpart doing the Python method's operations in its order (the tests
hold the two to the same statuses and q). A task, objective term or limit of your own, written
in Python, is called from the compiled step (only its own call costs Python time); a method of
your own runs the Python path.

:func:`pipeline` builds the core's pipeline from the parts, for a whole run
(:func:`simulate`) or for one step at a time in your own loop::

    core = compiled.pipeline(robot, [task], objective, limits, method)
    core.set_reference(0, x_des[None], xdot_des[None])  # task 0's desired sample(s)
    result = core.step(q, qdot_previous, dt, 0)         # at sample 0: qdot, status, ...

The exact routes a method takes where proxsuite stops short (scipy's, rare) are called back
in Python, so FAILED keeps its meaning on both paths.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from types import SimpleNamespace
from typing import Any

import numpy as np

from . import interrupts
from .limits import Inequality, Limits
from .methods import Method, MethodBase
from .methods.analytic import Analytic
from .methods.bounded_qp import BoundedQP, largest_scale
from .methods.drift_qp import DriftQP, box_least_squares
from .methods.prioritized import Prioritized, closest_in_box
from .methods.proxsuite_qp import active_set_qp
from .native import core
from .objective import Objective, ObjectiveTerm, defines
from .problem import Status, StepProblem, StepResult
from .recording import Recording
from .robot import Robot
from .tasks import Task

#: the routes of :mod:`prrr_pin.methods` the core calls back where proxsuite stops short
_EXACT = SimpleNamespace(box_least_squares=box_least_squares, active_set_qp=active_set_qp,
                         largest_scale=largest_scale, closest_in_box=closest_in_box)

#: each kind of the core's parts: how a pipeline takes one (a copy), and the Python methods
#: that compute it (a Python subclass overriding one is called as a part of your own)
_KINDS: tuple[tuple[type, str, tuple[str, ...]], ...] = (
    (core.Task, "task", ("compute",)),
    (core.Term, "term", ("quadratic", "linear")),
    (core.BoxLimit, "limit", ("bounds",)),
    (core.RowLimit, "inequality", ("rows",)),
)


def in_core(part: Any) -> str | None:
    """The Builder method that copies ``part`` into a pipeline, where the core computes it
    whole (a built-in part, or a subclass that overrides none of its computation); None
    where Python must be called."""
    for base, add, computes in _KINDS:
        if isinstance(part, base):
            own = next(c for c in type(part).__mro__ if c.__module__ == core.__name__)
            same = all(getattr(type(part), name, None) is getattr(own, name, None)
                       for name in computes)
            return add if same else None
    return None


#: each built-in method's compiled counterpart, from the method (its sizes and options)
METHODS: dict[type, Callable[[Any, Any], Any]] = {
    Analytic: lambda lib, me: lib.analytic(me.nv, me.m, me.singular_tol),
    DriftQP: lambda lib, me: lib.drift_qp(me.nv, me.m, me.n_in, _EXACT),
    BoundedQP: lambda lib, me: lib.bounded_qp(me.nv, me.m, me.n_in, me.scaling == "smooth",
                                              _EXACT),
    Prioritized: lambda lib, me: lib.prioritized(me.nv, me.m, me.n_in, _EXACT),
}


def _python_part(builder: Any, part: Any) -> None:
    """A part of your own (or a subclass of a built-in one that computes in Python), called
    from the compiled step with the step's :class:`~prrr_pin.state.KinematicState`, as the
    Python path calls it."""
    if isinstance(part, Task):
        builder.python_task(part, part.n_rows, part.gain, part.weight)
    elif isinstance(part, ObjectiveTerm):
        builder.python_term(part, defines(part, "quadratic"), defines(part, "linear"))
    elif isinstance(part, Inequality):
        builder.python_inequality(part, part.n_rows)
    else:
        builder.python_limit(part)


def part_missing(
    robot: Robot, tasks: Sequence[Task], objective: Objective, limits: Limits, method: Method
) -> str | None:
    """The part the core does not run, as the end of "the compiled core runs an experiment
    only where ..." (None: it runs every one: the built-in ones, and those written in Python
    on the protocols of :mod:`prrr_pin.tasks`, :mod:`prrr_pin.objective` and
    :mod:`prrr_pin.limits`, called from its step)."""
    if type(method) not in METHODS:
        return f"its method is a built-in one ({type(method).__name__} is not)"
    return None


def pipeline(
    robot: Robot, tasks: Sequence[Task], objective: Objective, limits: Limits, method: Method
) -> Any:
    """The core's pipeline of these parts (check :func:`part_missing` first), on the robot's
    own model (Pinocchio's archive of it: any model crosses, once per
    pipeline)."""
    builder = core.Builder(robot.model.saveToString())
    for part in (*tasks, *objective.terms, *limits.limits):
        add = in_core(part)
        if add is None:
            _python_part(builder, part)
        else:
            getattr(builder, add)(part)
    return builder.build(METHODS[type(method)](core, method))


def motion_dynamics(robot: Robot) -> Callable[..., tuple[np.ndarray, ...]]:
    """The energy account's dynamics along recorded steps, (q, qdot, v, a) -> (T, U, g, tau),
    row k a step: T_k = 1/2 qd_k^T D(q_k) qd_k [J], U(q_k) [J], g(q_k), tau_k = rnea(q_k, v_k,
    a_k) [N m or N]; its loop over the steps in the core (1.5 us a step against 4.0 us for the
    same Pinocchio calls from Python on the PRRR)."""
    dynamics = core.Dynamics(robot.model.saveToString())

    def along(q: np.ndarray, qdot: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
              ) -> tuple[np.ndarray, ...]:
        n, nv = qdot.shape
        T, U, g, tau = np.empty(n), np.empty(n), np.empty((n, nv)), np.empty((n, nv))
        dynamics.along(q, qdot, velocity, acceleration, T, U, g, tau)
        return T, U, g, tau

    return along


def poses_along(robot: Robot) -> Callable[[np.ndarray, int], tuple[np.ndarray, ...]]:
    """The replay's poses along configurations, (q (F, nq), frame) -> ((F, njoints, 4, 4) world
    poses of the joint frames, the universe first; (F, 4, 4) of the frame), homogeneous [m], by
    forward kinematics in a loop in the core."""
    dynamics = core.Dynamics(robot.model.saveToString())

    def along(q: np.ndarray, frame_id: int) -> tuple[np.ndarray, ...]:
        joints, frame = np.empty((len(q), 16 * dynamics.njoints)), np.empty((len(q), 16))
        dynamics.poses_along(q, frame_id, joints, frame)
        return joints.reshape(len(q), -1, 4, 4), frame.reshape(len(q), 4, 4)

    return along


class CompiledMethod(MethodBase):
    """A built-in method run by the core, one :class:`~prrr_pin.problem.StepProblem` at a
    time: the :class:`~prrr_pin.methods.Method` protocol, with ``method``'s sizes and options."""

    def __init__(self, method: MethodBase):
        super().__init__(method.nv, method.m, method.n_in)
        self.name = method.name
        self._solver = METHODS[type(method)](core, method)

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        answer = self._solver.solve(problem.W, problem.c, problem.J, problem.v, problem.lower,
                                    problem.upper, problem.C, problem.l, problem.u,
                                    problem.weights)
        out = self.result
        out.qdot, out.status = answer.qdot.copy(), Status(answer.status)
        out.alpha, out.iterations = answer.alpha, answer.iterations
        out.solver_time = answer.solver_time
        return out


def _nothing(k: int) -> None:
    pass


def simulate(robot: Robot, tasks: Sequence[Task], objective: Objective, limits: Limits,
             method: Method, q0: np.ndarray, dt: float, n: int,
             on_progress: Callable[[int], None] | None = None) -> Recording:
    """:func:`prrr_pin.loop.simulate` in the compiled core (check :func:`part_missing`
    first): the same arguments, the same recording."""
    t = np.arange(n + 1, dtype=float) * dt
    core_run = pipeline(robot, tasks, objective, limits, method)
    copied = [in_core(task) is not None for task in tasks]  # as the pipeline took them

    def references(k0: int, k1: int) -> list[Any]:
        """Each task's reference at samples [k0, k1): a built-in one's as tables with a row
        per sample, a Python task's as its ``reference`` gives it."""
        tables = []
        for task, as_tables in zip(tasks, copied, strict=True):
            reference = task.reference(t[k0:k1])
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
    return Recording(
        t=t[: done + 1], q=run.q[: done + 1], task_error=run.task_error[: done + 1], x=empty,
        x_des=empty, xdot_des=empty, orientation_error=empty,
        qdot=run.qdot[:done],
        qdot_min=run.qdot_min[:done], qdot_max=run.qdot_max[:done],
        status=run.status[:done].astype(np.int8), alpha=run.alpha[:done],
        iterations=run.iterations[:done].astype(np.int32), step_time=run.step_time[:done],
        interrupted=done < n)
