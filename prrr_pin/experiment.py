"""A validated config becomes the parts of one run: the robot and its start, the tasks, the
objective, the limits and the method, each built by its own options (:mod:`prrr_pin.registry`).

This is the one place that turns configuration into solver objects.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from . import interrupts
from .config import ExperimentConfig, RobotConfig, default_limits
from .errors import ConfigError, InputError, ModelError
from .robot import Robot
from .schema import AXES
from .step.context import BuildContext
from .step.energy import account
from .step.limits import Limits
from .step.limits.collision import CollisionLimit, clearance
from .step.limits.contact import ContactLimit, ContactLimitOptions
from .step.loop import CHUNK, chunks, in_core, simulate
from .step.methods import Method, MethodOptions
from .step.objective import Objective
from .step.recording import (
    ClearanceRecord,
    ContactRecord,
    EnergyRecord,
    Recording,
    StepEnergy,
    TaskBlock,
    TaskView,
)
from .step.state import KinematicState
from .step.tasks import Task, TaskOptions, task_blocks


@dataclass(frozen=True)
class Built:
    """A part of a build, what it was built from besides the robot and the trajectory
    section (its options, and the values it was given) and the notes its build added: a
    later build on the same robot section and trajectory section takes it as it is where its
    inputs are equal (:func:`build`'s ``reusing``)."""

    inputs: tuple[Any, ...]
    part: Any
    notes: tuple[str, ...] = ()


@dataclass
class Experiment:
    config: ExperimentConfig
    robot: Robot
    q0: np.ndarray
    tasks: list[Task]
    objective: Objective
    limits: Limits
    method: Method
    #: what the run will do that the config did not say, a line each (``validate`` and
    #: ``run`` print them)
    notes: tuple[str, ...] = ()
    #: each task's view and rows (:func:`~prrr_pin.step.tasks.task_blocks`), made once from
    #: the tasks it is built with: the path and the recording's task errors are read by them
    blocks: tuple[TaskBlock, ...] = field(init=False, repr=False)
    #: what a later build may take of this one's (:class:`Built`), by part: ("context",) the
    #: robot, q0 and the state there, ("task", i), ("term", i), ("limit", i), ("method",)
    built: Mapping[tuple[Any, ...], Built] = field(default_factory=dict, repr=False)

    #: the index of :attr:`path`'s task (none without a path), found with the blocks
    path_index: int | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.blocks = task_blocks(self.tasks)
        self.path_index = next((i for i, (view, _) in enumerate(self.blocks) if is_point(view)),
                               None)

    @property
    def path(self) -> tuple[Task, TaskBlock] | None:
        """The task whose path the results draw: the first whose rows are a point on world
        axes (:class:`~prrr_pin.step.recording.TaskView`)."""
        i = self.path_index
        return None if i is None else (self.tasks[i], self.blocks[i])

    @property
    def marker_frame(self) -> int:
        """The frame the replay marks: the first task's that names one, else the robot's last
        frame."""
        marked = first_task(self.tasks, self.blocks, lambda view: view.frame_id is not None)
        return self.robot.model.nframes - 1 if marked is None else marked[1][0].frame_id

    @property
    def collision(self) -> CollisionLimit | None:
        """The run's collision limit, if it has one (its clearance is recorded)."""
        return next((limit for limit in self.limits.limits if isinstance(limit, CollisionLimit)),
                    None)

    @property
    def contacts(self) -> ContactLimit | None:
        """The contacts that hold its free-flyer base, if any (what they supply is recorded)."""
        if not self.robot.floating_base:
            return None
        return next((limit for limit in self.limits.limits if isinstance(limit, ContactLimit)),
                    None)

    @property
    def task_axes(self) -> list[str]:
        """The path's axes (none without a path)."""
        return [] if self.path is None else [AXES[i] for i in self.path[1][0].axes]

    def simulate(self, on_progress: Callable[[int], None] | None = None) -> Recording:
        """The step loop alone (:func:`prrr_pin.step.loop.simulate`), with the path's desired and
        actual positions and the orientation error (the first task's whose error is an angle)
        drawn from the task errors."""
        timing = self.config.trajectory
        rec = simulate(self.robot, self.tasks, self.objective, self.limits, self.method, self.q0,
                       timing.dt, timing.n_steps, on_progress, self.path_index, self.blocks)
        self.record_paths(rec)
        return rec

    def record_paths(self, rec: Recording) -> None:
        """Fill the path's actual positions and the orientation error of ``rec`` from its task
        errors (the first task's whose error is an angle), and the path's desired positions
        where the step loop did not keep them."""
        if self.path is not None:
            task, block = self.path
            n, p = rec.t.size, len(block[0].axes)
            if rec.x_des.shape != (n, p):
                rec.x_des, rec.xdot_des = np.empty((n, p)), np.empty((n, p))
                for rows in chunks(n, CHUNK):
                    rec.x_des[rows], rec.xdot_des[rows] = task.reference(rec.t[rows])
            rec.x = rec.x_des + rec.error_of(block)
        turn = first_task(self.tasks, self.blocks, is_angle)
        if turn is not None:
            rec.orientation_error = rec.error_of(turn[1]).copy()

    def run(self, on_progress: Callable[[int], None] | None = None) -> Recording:
        """The step loop, then the energy account of the recorded motion and, with a collision
        limit, its clearance. Ctrl-C during them keeps the run, marked interrupted, without
        what was not finished."""
        return self.accounted(self.simulate(on_progress))

    def accounted(self, rec: Recording) -> Recording:
        """``rec`` with the energy account of its motion and, with a collision limit, its
        clearance; Ctrl-C during them marks it interrupted, without what was not finished."""
        try:
            rec.energy = account(self.robot, rec, self.objective, self.config.trajectory.dt,
                                 self.contacts)
            if self.collision is not None:
                rec.clearance = clearance(self.collision, self.robot, rec.q)
        except KeyboardInterrupt:
            rec.interrupted = True
        return rec


def simulate_many(experiments: Sequence[Experiment], threads: int = 1) -> list[Recording | None]:
    """Each experiment's run (:meth:`Experiment.run`: the step loop, then its energy account),
    ``threads`` at a time in threads of this process, in the order given. The compiled loops
    run without the GIL, so threads go side by side where the loop dominates; what runs
    without it is each run's own copy of its parts (experiments may share a robot), and each
    recording is the one its run gives alone, bit for bit.

    Ctrl-C (or SIGTERM, SIGHUP) stops the runs at their next report: those under way come back
    marked interrupted, those not begun as None."""
    if threads < 1:
        raise InputError(f"threads: {threads}, at least 1")
    with interrupts.deferred() as stop:

        def stopped(k: int) -> None:
            if stop.requested:
                raise KeyboardInterrupt  # the loop's report ends the run with its steps done

        def one(exp: Experiment) -> Recording | None:
            if stop.requested:
                return None
            rec = exp.run(stopped)
            stop.requested |= rec.interrupted  # a stop the run's own loop took
            return rec

        if threads == 1:
            return [one(exp) for exp in experiments]
        return _in_threads(one, experiments, threads)


def _in_threads(one: Callable[[Experiment], Recording | None],
                experiments: Sequence[Experiment], threads: int) -> list[Recording | None]:
    """``one`` of each experiment, ``threads`` threads taking the next one not begun until
    none is left; the calling thread waits for them once, at the end (where a pool would
    wake it for every run, taking the GIL from the runs each time). An exception in a run
    stops the threads at their next run and is raised here."""
    results: list[Recording | None] = [None] * len(experiments)
    failed: list[BaseException] = []
    order, taking = iter(range(len(experiments))), threading.Lock()

    def work() -> None:
        while not failed:
            with taking:
                i = next(order, None)
            if i is None:
                return
            try:
                results[i] = one(experiments[i])
            except BaseException as exc:  # raised in the caller's thread, below
                failed.append(exc)

    workers = [threading.Thread(target=work, name=f"prrr_pin-{k}") for k in range(threads)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    if failed:
        raise failed[0]
    return results


def is_point(view: TaskView) -> bool:
    """A task whose rows are a point on world axes: its path is drawn, recorded as x, x_des."""
    return bool(view.axes)


def is_angle(view: TaskView) -> bool:
    """A task whose error is an angle: recorded as the orientation error."""
    return view.unit == "rad"


def first_task(tasks: Sequence[Task], blocks: Sequence[TaskBlock],
               shows: Callable[[TaskView], bool]) -> tuple[Task, TaskBlock] | None:
    """The first of ``tasks`` whose view ``shows``, and its block (of ``blocks``, theirs)."""
    pairs = zip(tasks, blocks, strict=True)
    return next(((task, block) for task, block in pairs if shows(block[0])), None)


def _vector(values: list[float], size: int, key: str, what: str) -> np.ndarray:
    if len(values) != size:
        raise ConfigError(f"{key}: {len(values)} values, the robot needs {size} ({what})")
    return np.array(values, dtype=float)


def build(config: ExperimentConfig, source: str = "config",
          robots: Callable[[RobotConfig], tuple[Robot, np.ndarray]] | None = None,
          reusing: Experiment | None = None) -> Experiment:
    """Check the config against the robot and build the run; ``robots`` gives the robot of a
    ``robot`` section and its default start (default :func:`load_robot`; a sweep's worker
    keeps those it loaded). With ``reusing``, an experiment built before: where both have the
    same robot section, its robot, start and the checks made there are taken, and where the
    trajectory sections are equal too, each of its parts that the core copies into a run's
    pipeline (a part of your own in Python is built anew) built from the same options and
    values; the experiments share those parts. A run of the result equals, bit for bit, the
    run of the config built alone.

    Raises ConfigError, its message prefixed with ``source`` (the config file's name).
    """
    try:
        return _build(config, robots or load_robot, {} if reusing is None else reusing.built)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load_robot(robot: RobotConfig) -> tuple[Robot, np.ndarray]:
    """The robot a config's ``robot`` section names, and its source's default start (the
    SRDF's reference posture for example-robot-data, the neutral configuration for a URDF
    file). Raises ConfigError."""
    source, value = robot.source()
    if robot.floating_base and not getattr(source, "floating_base", False):
        raise ConfigError(f"robot.floating_base: only with a URDF file (robot.urdf); "
                          f"robot.{source.key} gives its robot's own base")
    try:
        loaded, q_default = (source.load(value, robot.locked_joints, floating_base=True)
                             if robot.floating_base else source.load(value, robot.locked_joints))
    except ModelError as exc:
        raise ConfigError(f"robot: {exc}") from None
    if robot.srdf is not None:
        try:
            loaded.use_srdf(robot.srdf)
        except ModelError as exc:
            raise ConfigError(f"robot.srdf: {exc}") from None
    # Pinocchio would move a mimic joint on its own, breaking the coupling the URDF declares
    for name, leader in loaded.mimics.items():
        if name not in robot.locked_joints or leader not in robot.locked_joints:
            raise ConfigError(f"robot.locked_joints: joint '{name}' mimics '{leader}', a coupling "
                              "prrr_pin cannot keep: lock both")
    return loaded, q_default


class _Parts:
    """The parts a build makes, each taken from an earlier build where it was built from the
    same inputs (:class:`Built`), and the record of them for a later build."""

    def __init__(self, earlier: Mapping[tuple[Any, ...], Built]):
        self.earlier = earlier
        self.built: dict[tuple[Any, ...], Built] = {}

    def get(self, key: tuple[Any, ...], inputs: tuple[Any, ...], notes: list[str],
            make: Callable[..., Any], *args: Any) -> Any:
        """The part ``key`` built by ``make(*args)`` from ``inputs``, or the earlier build's
        from equal ones; the notes its build added to ``notes`` are added again where it is
        taken."""
        old = self.earlier.get(key)
        if old is not None and old.inputs == inputs:
            notes.extend(old.notes)
            self.built[key] = old
            return old.part
        before = len(notes)
        part = make(*args)
        if part is None or in_core(part) is not None:  # a run takes a copy of it
            self.built[key] = Built(inputs, part, tuple(notes[before:]))
        return part

    def same(self, key: tuple[Any, ...], options: Any) -> bool:
        """Whether the part ``key``, one the core copies, is built here from the options (its
        first input) the earlier build's was built from: what depends on them alone was
        checked there."""
        old = self.earlier.get(key)
        return old is not None and key in self.built and old.inputs[0] == options


def _start(robot_keys: RobotConfig, trajectory: Any,
           robots: Callable[[RobotConfig], tuple[Robot, np.ndarray]]) -> BuildContext:
    """The context at the start: the robot of a ``robot`` section at its q0, checked within
    the URDF's position limits. Raises ConfigError."""
    robot, q_default = robots(robot_keys)
    if robot_keys.q0 is None:
        q0 = q_default
        start = (f"no q0 given, and the SRDF's reference posture of {robot.source} has "
                 if robot_keys.example_robot_data else
                 "no q0 given, and the neutral configuration has ")
    else:
        joints = ", ".join(robot.joint_names)
        q0 = robot.configuration(_vector(robot_keys.q0, robot.nv, "robot.q0",
                                         f"one per joint: {joints}"))
        start = ""
    outside = robot.outside_limits(q0)
    if outside:
        hint = "; give robot.q0" if robot_keys.q0 is None else ""
        raise ConfigError(
            f"robot.q0: {start}{'; '.join(outside)} (the URDF's position limits){hint}")
    return BuildContext(robot, q0, KinematicState(robot).update(q0), trajectory)


def _build(config: ExperimentConfig, robots: Callable[[RobotConfig], tuple[Robot, np.ndarray]],
           earlier: Mapping[tuple[Any, ...], Built]) -> Experiment:
    ik, traj = config.ik, config.trajectory
    old = earlier.get(("context",))
    if old is not None and old.inputs[0] == config.robot:  # the same robot at the same q0
        context = replace(old.part, trajectory=traj, notes=[])
        parts = _Parts(earlier if old.inputs[1] == traj else {})
    else:
        context = _start(config.robot, traj, robots)
        parts = _Parts({})
    parts.built[("context",)] = Built((config.robot, traj), context)
    robot, q0 = context.robot, context.q0
    nq, nv = robot.nq, robot.nv
    task_options = config.task_list()
    m = sum(options.n_rows for _, options in task_options)
    if traj.dt > traj.duration:
        raise ConfigError(f"trajectory.dt: {traj.dt:g} s is longer than the run "
                          f"(trajectory.duration {traj.duration:g} s)")
    gains = (_vector(ik.K, m, "ik.K", "one per task row") if isinstance(ik.K, list)
             else np.full(m, ik.K))
    tasks, row = [], 0
    for i, (key, options) in enumerate(task_options):
        gain = gains[row : row + options.n_rows]
        if options.K is not None:
            gain = (_vector(options.K, options.n_rows, f"{key}.K", "one per task row")
                    if isinstance(options.K, list) else np.full(options.n_rows, options.K))
        _check_gain(gain, traj.dt, f"{key}.K" if options.K is not None else "ik.K")
        weight = ik.wt if options.weight is None else options.weight
        own = own_path(context, options, key)
        tasks.append(parts.get(("task", i), (options, tuple(gain.tolist()), weight),
                               context.notes, options.build, own, key, gain, weight))
        row += options.n_rows
    # a task taken, or built again from the same options (another gain or weight: the same
    # rows' Jacobian), was checked where it was first built
    _check_tasks([(task, key) for i, (task, (key, options)) in enumerate(
        zip(tasks, task_options, strict=True)) if not parts.same(("task", i), options)], context)
    blocks = task_blocks(tasks)
    point, angle = first_task(tasks, blocks, is_point), first_task(tasks, blocks, is_angle)
    if traj.goal_rpy is not None and angle is None:
        raise ConfigError("trajectory.goal_rpy: only with an orientation task "
                          "(robot.orientation: true, or a frame_orientation task)")
    shapes = Recording.row_shapes(nq, nv, m, 0 if point is None else len(point[1][0].axes),
                                  0 if angle is None else angle[0].n_rows)
    more = tuple(a + b for a, b in zip(EnergyRecord.row_bytes(nv), StepEnergy.row_bytes(nv),
                                       strict=True))
    if any(options.type == "collision" for options in config.limits):
        more = tuple(a + b for a, b in zip(more, ClearanceRecord.ROW_BYTES, strict=True))
    held = [o for o in config.limits if isinstance(o, ContactLimitOptions)]
    if held and robot.floating_base:
        frames = len(held[0].frames)
        rows = frames * (6 if held[0].orientation else 3)
        more = tuple(a + b for a, b in zip(more, ContactRecord.row_bytes(rows, frames),
                                           strict=True))
    check_memory(traj.n_steps, Recording.bytes_needed(traj.n_steps, shapes, more))
    terms = [parts.get(("term", i), (options,), context.notes, options.build, context,
                       f"objective[{i}]")
             for i, options in enumerate(config.objective)]
    try:
        objective = Objective(terms)
    except InputError as exc:
        raise ConfigError(f"objective: {exc} (kinetic or posture)") from None
    ignored = {options.type for options in default_limits()}  # what a method may ignore
    limits: list = []
    noted = replace(context, notes=[])  # what the limits say matters where a method heeds them
    for i, options in enumerate(config.limits):
        key = f"limits[{i}]"
        if not ik.honours_limits and options.type not in ignored:
            raise ConfigError(f"{key}: {ik.method} knows no limits (give {options.type} limits "
                              "to a QP method: qp, drift_qp or prioritized)")
        if options.type in ik.refused_limits:
            raise ConfigError(f"{key}: {ik.method} takes no {options.type} limit: "
                              f"{ik.refused_limits[options.type]}")
        limit = parts.get(("limit", i), (options, *limits), noted.notes, options.build,
                          replace(noted, limits=tuple(limits)), key)
        if isinstance(limit, CollisionLimit) and any(isinstance(it, CollisionLimit)
                                                     for it in limits):
            raise ConfigError(f"{key}: a second collision limit: give one, its obstacles and "
                              "self_collision together")
        if isinstance(limit, ContactLimit) and any(isinstance(it, ContactLimit)
                                                   for it in limits):
            raise ConfigError(f"{key}: a second contact limit: give its frames in one")
        if limit is not None:
            limits.append(limit)
    try:
        combined = Limits(limits, nv)
    except InputError as exc:
        raise ConfigError(f"limits: {exc}") from None
    own_keys = {name: value for name, value in ik if name not in MethodOptions.TASK_DEFAULTS}
    method = parts.get(("method",), (type(ik), own_keys, nv, m, combined.n_rows), [],
                       ik.build, nv, m, combined.n_rows)
    notes = [*traj.notes(), *context.notes, *(noted.notes if ik.honours_limits else ())]
    return Experiment(config, robot, q0.copy(), tasks, objective, combined, method,
                      notes=tuple(notes), built=parts.built)


def own_path(context: BuildContext, options: TaskOptions, key: str) -> BuildContext:
    """The context a task is built in: with its own trajectory, timed by the run's, where it
    gives one (whose notes join the run's). Raises ConfigError for a timing of its own, or an
    orientation goal on a task that is no orientation."""
    own = options.trajectory
    if own is None:
        return context
    for name in ("dt", "duration"):
        if name in own.model_fields_set:
            raise ConfigError(f"{key}.trajectory.{name}: the run's timing is the trajectory "
                              f"section's ({name} {getattr(context.trajectory, name):g})")
    if own.goal_rpy is not None and options.type != "frame_orientation":
        raise ConfigError(f"{key}.trajectory.goal_rpy: only for a frame_orientation task")
    timed = own.model_copy(update={"dt": context.trajectory.dt,
                                   "duration": context.trajectory.duration})
    context.notes.extend(f"{key}.{note}" for note in timed.notes())
    return replace(context, trajectory=timed)


def _check_gain(gain: np.ndarray, dt: float, key: str) -> None:
    """The discrete feedback e_k+1 = (1 - K dt) e_k grows unless K dt < 2."""
    if gain.max(initial=0.0) * dt >= 2.0:
        raise ConfigError(f"{key}: {gain.max():g} with trajectory.dt {dt:g}: K dt = "
                          f"{gain.max() * dt:g}, and the error grows each step unless K dt < 2 "
                          f"(e_k+1 = (1 - K dt) e_k): keep K below {2.0 / dt:g}")


def _check_tasks(tasks: list[tuple[Task, str]], context: BuildContext) -> None:
    """A task that no joint moves would make every step meaningless: found at q0 (each task
    with its key)."""
    for task, key in tasks:
        _, J_e, _ = task.compute(context.start, task.reference(np.zeros(1)), 0)
        if not np.abs(J_e).max() > 1e-12:
            hint = ": pick a frame on the arm" if hasattr(task, "frame_id") else ""
            raise ConfigError(f"{key}: no joint moves {task.what} (its Jacobian is zero at q0)"
                              f"{hint}")


def check_memory(n_steps: int, needed: int) -> None:
    """A run's arrays must fit in the memory this machine has available (Linux), with half as
    much again for saving and plotting them."""
    try:
        with open("/proc/meminfo", "rb", buffering=0) as meminfo:  # one read, no decoding
            text = meminfo.read(8192)
        available = 1024 * int(text.split(b"MemAvailable:", 1)[1].split(maxsplit=1)[0])
    except (OSError, IndexError, ValueError):
        return  # not Linux: nothing to check against
    if 1.5 * needed > available:
        raise ConfigError(f"trajectory.duration: {n_steps} steps need {_size(1.5 * needed)} of "
                          f"memory, {_size(available)} is available (shorten it or raise dt)")


def _size(n_bytes: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n_bytes < 1024 or unit == "TiB":
            return f"{n_bytes:.3g} {unit}"
        n_bytes /= 1024
    raise AssertionError("unreachable")
