"""The compiled core (``cpp/``, built with the package): the step loop of an experiment whose
every part it has, in C++, with the Python path's operations in the Python path's order (the
Python path stays the reference; the tests hold the two to the same statuses and q). Where the
core is not built, or the experiment has a part it does not have, the Python path runs.

Prototype: the core has the frame-position task, the kinetic (mass metric) and potential
terms, the velocity and position limits and ``drift_qp``."""

from __future__ import annotations

import functools
from collections.abc import Callable
from importlib.metadata import version
from importlib.util import find_spec
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from .limits.position import PositionLimit
from .limits.velocity import VelocityLimit
from .loop import Recording
from .methods.drift_qp import DriftQP, box_least_squares
from .objective.kinetic import Kinetic
from .objective.potential import Potential
from .tasks.frame_position import FramePosition

if TYPE_CHECKING:
    from .experiment import Experiment


def built_for() -> dict[str, str] | None:
    """The pin and proxsuite releases the core was built against, read beside it without
    loading it (None: no core built)."""
    spec = find_spec(f"{__package__}._core")
    if spec is None or spec.origin is None:
        return None
    try:
        text = (Path(spec.origin).parent / "_core_build.txt").read_text()
    except OSError:
        return None
    return dict(line.split(" ", 1) for line in text.splitlines() if " " in line)


@functools.cache
def missing() -> str | None:
    """Why the core cannot load here (None: it can): not built, or built against other
    releases of pin or proxsuite than those installed (their libraries would not match)."""
    releases = built_for()
    if releases is None:
        return "the compiled core is not built"
    for package, release in releases.items():
        if version(package) != release:
            return (f"the compiled core was built against {package} {release}, and "
                    f"{package} {version(package)} is installed")
    return None


def core() -> ModuleType | None:
    """The compiled module, or None where it cannot load (:func:`missing`)."""
    if missing() is not None:
        return None
    from . import _core  # type: ignore[attr-defined]

    return _core


def unsupported(exp: Experiment) -> str | None:
    """Why ``exp`` cannot run compiled (None: it can): a part the core does not have, or
    else (:func:`missing`) no core to run it."""
    reason = part_missing(exp)
    return reason if reason is not None else missing()


def part_missing(exp: Experiment) -> str | None:
    """The part of ``exp`` the core does not have, as the end of "the compiled core runs an
    experiment only where ..." (None: it has every part)."""
    if exp.robot.urdf is None or exp.robot.locked:
        return "its robot is a URDF file's whole model (no locked joints)"
    if len(exp.tasks) != 1 or not isinstance(exp.tasks[0], FramePosition):
        return "it has one frame-position task only"
    terms = exp.objective.terms
    if not (terms and isinstance(terms[0], Kinetic) and terms[0].metric == "mass"
            and all(isinstance(t, Potential) for t in terms[1:]) and len(terms) <= 2):
        return "its objective is the kinetic term (mass metric) and the potential only"
    kinds = [type(limit) for limit in exp.limits.limits]
    if kinds not in ([VelocityLimit], [VelocityLimit, PositionLimit]):
        return "its limits are the velocity and position limits only"
    if not isinstance(exp.method, DriftQP):
        return "its method is drift_qp only"
    return None


def _nothing(k: int) -> None:
    pass


def simulate(exp: Experiment, on_progress: Callable[[int], None] | None = None) -> Recording:
    """:func:`prrr_pin.loop.simulate` of ``exp`` in the compiled core (check
    :func:`unsupported` first)."""
    timing, robot = exp.config.trajectory, exp.robot
    task, n = exp.tasks[0], timing.n_steps
    t = np.arange(n + 1, dtype=float) * timing.dt
    x_des, xd_des = task.reference(t)
    kinetic, *rest = exp.objective.terms
    wp = rest[0].wp if rest else 0.0
    velocity = exp.limits.limits[0]
    if len(exp.limits.limits) > 1:  # the position rule, on the joints with limits
        gain, limits = exp.limits.limits[1].gain, robot.position_limits
        q_index, v_index = list(map(int, limits.q_index)), list(map(int, limits.v_index))
        lower, upper = np.asarray(limits.lower, float), np.asarray(limits.upper, float)
    else:
        gain, q_index, v_index, lower, upper = 1.0, [], [], np.zeros(0), np.zeros(0)

    run = core().drift_qp_run(
        str(robot.urdf), task.frame, list(task.axes), exp.q0, np.ascontiguousarray(x_des),
        np.ascontiguousarray(xd_des), timing.dt, kinetic.wk, wp, task.weight,
        np.broadcast_to(np.asarray(task.gain, float), (task.n_rows,)).copy(),
        velocity.qdot_min, velocity.qdot_max, q_index, v_index, lower, upper, gain,
        box_least_squares,
        on_progress or _nothing)
    done = run.done
    return Recording(
        t=t[: done + 1], q=run.q[: done + 1], task_error=run.task_error[: done + 1],
        x=np.zeros((done + 1, 0)), x_des=np.zeros((done + 1, 0)),
        xdot_des=np.zeros((done + 1, 0)), orientation_error=np.zeros((done + 1, 0)),
        qdot=run.qdot[:done], qdot_min=run.qdot_min[:done], qdot_max=run.qdot_max[:done],
        status=run.status[:done].astype(np.int8), alpha=np.ones(done),
        iterations=run.iterations[:done].astype(np.int32), step_time=run.step_time[:done],
        interrupted=done < n)
