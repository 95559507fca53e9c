"""The least-energy motion of an experiment's path: the whole-path optimal control problem that
every per-step method is measured against, solved with crocoddyl (Box-FDDP) on the
experiment's Pinocchio model::

    min  sum_k 1/2 [E(tau_k) + w_t |e_k|^2 + w_l |B_k|^2] dt + 1/2 [w_t |e_N|^2 + w_l |B_N|^2]
    s.t. v_k+1 = v_k + a(q_k, v_k, tau_k) dt,  q_k+1 = q_k (+) v_k+1 dt    forward dynamics, ABA
         -effort <= tau_k <= effort                                       box on the controls
         q_0 = q0, v_0 = 0                                                at rest at q0

E(tau) = sum_i (tau_i / effort_i)^2 (``joule``: the copper losses of motors sized to their
efforts, [1/s] summed to [s]) or tau^T tau (``torque``); e_k each task's error at t_k, the
experiment's own, stacked (a frame's position on its axes, a frame's orientation
log3(R_d^T R)); B_k the excess of (q_k, v_k) over the URDF's position and velocity limits
(crocoddyl's quadratic barrier: zero inside them). The
recording follows the step loop's conventions: qd_k = v_k+1 acts on [t_k, t_k+1].

crocoddyl's wheels are built against one libpinocchio release and crash beside another:
:func:`check_crocoddyl` tries it in a child process before anything runs.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from importlib.metadata import PackageNotFoundError, version
from typing import Any, Literal

import numpy as np

from .errors import ConfigError, PrrrPinError
from .experiment import Experiment, check_memory
from .extras import require
from .step.problem import Status
from .step.recording import PHASES, Recording
from .step.state import KinematicState
from .step.tasks.frame_orientation import FrameOrientation
from .step.tasks.frame_position import FramePosition

Energy = Literal["joule", "torque"]
ENERGIES: tuple[str, ...] = ("joule", "torque")

#: how long :func:`check_crocoddyl` waits for its child process [s] (it takes about 2 s)
PROBE_TIMEOUT = 120.0
#: what the child process of :func:`check_crocoddyl` does: make a dynamics model and its data
_PROBE = """
import pinocchio, crocoddyl
model = pinocchio.buildSampleModelManipulator()
state = crocoddyl.StateMultibody(model)
actuation = crocoddyl.ActuationModelFull(state)
costs = crocoddyl.CostModelSum(state, actuation.nu)
dynamics = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
dynamics.createData()
"""


@dataclass(frozen=True)
class OptimumOptions:
    """How the optimum is posed and solved."""

    energy: Energy = "joule"  #: the energy measure E(tau) minimised
    #: w_t [1/(m^2 s) or 1/(rad^2 s)], on each task's squared error: 1e4 holds the paper's
    #: circle within 1 cm (docs/benchmarks.md)
    tracking_weight: float = 1e4
    limit_weight: float = 1e5  #: w_l, on the barrier of the position and velocity limits
    max_iterations: int = 1000
    #: the stopping threshold on the expected improvement of a step (crocoddyl's th_stop;
    #: its default, 5e-5, stops 20 % above the optimum's cost on the paper's circle:
    #: docs/benchmarks.md)
    tolerance: float = 1e-10


#: the memory of one crocoddyl node, a + b nv^2 [bytes] (measured: 86 KB a node on the PRRR,
#: 167 KB on the Panda)
NODE_BYTES = (48_000, 2_500)

#: the options of ``prrr-pin optimal`` without flags
DEFAULTS = OptimumOptions()


@dataclass
class Optimum:
    """The least-energy motion: its recording (energy account and clearance left to
    :meth:`~prrr_pin.experiment.Experiment.accounted`), the solver's torques (N, nv) [N m or
    N], tau_k acting on [t_k, t_k+1], and how the solve ended."""

    recording: Recording
    torque: np.ndarray
    convergence: Convergence


@dataclass
class Convergence:
    """How the solve ended (summary.json's ``optimal``)."""

    solver: str
    converged: bool
    iterations: int
    stop: float  #: the solver's stopping criterion at the end
    cost: float  #: the total cost
    energy: float  #: sum_k E(tau_k) dt, the measure minimised [s for joule]
    solve_time: float  #: [s]
    #: the most any step exceeds a position [m or rad], velocity [m/s or rad/s] or effort
    #: [N or N m] limit of the URDF (0: none exceeded)
    violation: dict[str, float]
    options: dict[str, Any]

    def line(self) -> str:
        ended = "converged" if self.converged else "did not converge"
        over = ", ".join(f"{k} {v:.2g}" for k, v in self.violation.items() if v > 0)
        return (f"{self.solver} {ended} in {self.iterations} iterations ({self.solve_time:.1f} s;"
                f" stop criterion {self.stop:.2g}); {self.options['energy']} energy "
                f"{self.energy:.4g}; limits exceeded: {over or 'none'}")


def check_crocoddyl() -> None:
    """Raise PrrrPinError, in one line, where crocoddyl is not installed or does not work
    beside this Pinocchio (it is tried in a child process: a mismatch crashes it)."""
    require("optimal", [("optimal", "crocoddyl", "")])
    found = {name: _version(name) for name in ("crocoddyl", "pin")}
    try:
        probe = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                               timeout=PROBE_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise PrrrPinError(f"optimal: crocoddyl {found['crocoddyl']} made no dynamics model "
                           f"within {PROBE_TIMEOUT:g} s beside pin {found['pin']}") from None
    if probe.returncode == 0:
        return
    if probe.returncode < 0:
        how = f"crashed ({signal.Signals(-probe.returncode).name})"
    else:
        said = probe.stderr.strip().splitlines() or [f"exit {probe.returncode}"]
        how = f"failed ({said[-1]})"
    raise PrrrPinError(
        f"optimal: crocoddyl {found['crocoddyl']} {how} making a dynamics model beside pin "
        f"{found['pin']}: its wheels are built against one pin release; install the pair "
        "tested together, pip install 'prrr_pin[optimal]' (crocoddyl 3.2.1, pin 4.0.0)")


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "(not installed)"


def check_posable(exp: Experiment, options: OptimumOptions) -> None:
    """Raise ConfigError where the optimum of ``exp`` cannot be posed: a free-flyer base, a
    task it cannot track, a joint with no effort limit for the ``joule`` measure, bad
    options."""
    if exp.robot.floating_base:
        raise ConfigError(f"robot: {exp.robot.source} has a free-flyer base; the optimum is "
                          "posed for a fixed base (its contacts would be crocoddyl's contact "
                          "models)")
    keys = [key for key, _ in exp.config.task_list()]
    for key, task in zip(keys, exp.tasks, strict=True):
        if not isinstance(task, FramePosition | FrameOrientation):
            raise ConfigError(f"{key}: the optimum tracks frame_position and frame_orientation "
                              f"tasks, not {type(task).__name__}")
    effort = exp.robot.effort_limit
    if options.energy == "joule" and not np.isfinite(effort).all():
        free = [n for n, e in zip(exp.robot.joint_names, effort, strict=True)
                if not np.isfinite(e)]
        raise ConfigError(f"--energy joule: joint '{free[0]}' has no effort limit in the URDF "
                          "to size its motor by (use --energy torque)")
    if options.energy not in ENERGIES:
        raise ConfigError(f"--energy {options.energy}: one of {', '.join(ENERGIES)}")
    for name in ("tracking_weight", "limit_weight"):
        if not getattr(options, name) > 0:
            raise ConfigError(f"{name}: {getattr(options, name)} must be > 0")
    n, nv = exp.config.trajectory.n_steps, exp.robot.nv
    check_memory(n, (n + 1) * (NODE_BYTES[0] + NODE_BYTES[1] * nv**2))


def limit_notes(exp: Experiment) -> list[str]:
    """What the optimum keeps of the experiment's limits, a line each where it differs."""
    kept = {"velocity", "position"}
    dropped = [options.type for options in exp.config.limits if options.type not in kept]
    notes = ["the optimum holds the URDF's position and velocity limits by a barrier cost and "
             "its effort limits as bounds on the torques"]
    if dropped:
        notes.append(f"the optimum does not apply the experiment's {', '.join(dropped)} "
                     "limits")
    return notes


def solve_optimum(
    exp: Experiment, options: OptimumOptions = DEFAULTS,
    on_iteration: Callable[[int], None] | None = None,
) -> Optimum:
    """The least-energy motion of ``exp``'s path; ``on_iteration(i)`` after each iteration.
    Raises ConfigError where it cannot be posed (:func:`check_posable`)."""
    check_posable(exp, options)
    import crocoddyl
    import pinocchio as pin

    robot, timing = exp.robot, exp.config.trajectory
    model, nq, nv, dt, n = robot.model, robot.nq, robot.nv, timing.dt, timing.n_steps
    t = np.arange(n + 1) * dt
    references = [task.reference(t) for task in exp.tasks]
    effort = robot.effort_limit
    state = crocoddyl.StateMultibody(model)
    actuation = crocoddyl.ActuationModelFull(state)
    energy_weights = 1.0 / effort**2 if options.energy == "joule" else np.ones(nv)
    barrier = _limits_barrier(crocoddyl, state, actuation.nu, robot)

    def node(k: int) -> Any:
        costs = crocoddyl.CostModelSum(state, actuation.nu)
        for i, (task, reference) in enumerate(zip(exp.tasks, references, strict=True)):
            costs.addCost(f"task{i}", _tracking(crocoddyl, state, actuation.nu, task,
                                                reference, k), options.tracking_weight)
        costs.addCost("limits", barrier, options.limit_weight)
        if k < n:
            control = crocoddyl.ResidualModelControl(state, actuation.nu)
            costs.addCost("energy", crocoddyl.CostModelResidual(
                state, crocoddyl.ActivationModelWeightedQuad(energy_weights), control), 1.0)
        dynamics = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
        integrated = crocoddyl.IntegratedActionModelEuler(dynamics, dt if k < n else 0.0)
        if k < n and np.isfinite(effort).any():
            bound = np.where(np.isfinite(effort), effort, 1e20)
            integrated.u_lb, integrated.u_ub = -bound, bound
        return integrated

    x0 = np.concatenate([exp.q0, np.zeros(nv)])
    problem = crocoddyl.ShootingProblem(x0, [node(k) for k in range(n)], node(n))
    solver = crocoddyl.SolverBoxFDDP(problem)
    solver.th_stop = options.tolerance
    solver.setCallbacks([_progress(crocoddyl, on_iteration)] if on_iteration else [])
    hold = pin.rnea(model, model.createData(), exp.q0, np.zeros(nv), np.zeros(nv))
    start = time.perf_counter()
    converged = solver.solve([x0] * (n + 1), [hold] * n, options.max_iterations, False)
    solve_time = time.perf_counter() - start
    xs, us = np.array(solver.xs), np.array(solver.us)
    rec = _recording(exp, t, references, xs[:, :nq], xs[1:, nq:], solve_time)
    control_energy = float((us**2 * energy_weights).sum() * dt)
    convergence = Convergence(
        solver=f"crocoddyl {crocoddyl.__version__} Box-FDDP", converged=bool(converged),
        iterations=int(solver.iter), stop=float(solver.stop), cost=float(solver.cost),
        energy=control_energy, solve_time=solve_time,
        violation=_violations(robot, xs[:, :nq], xs[:, nq:], us), options=asdict(options))
    return Optimum(rec, us, convergence)


def _progress(crocoddyl: Any, on_iteration: Callable[[int], None]) -> Any:
    """A crocoddyl callback that calls ``on_iteration`` with the iteration's number."""

    class Callback(crocoddyl.CallbackAbstract):
        def __call__(self, solver: Any, *_: Any) -> None:
            on_iteration(int(solver.iter))

    return Callback()


def _tracking(crocoddyl: Any, state: Any, nu: int, task: Any, reference: Any, k: int) -> Any:
    """The cost of a task's squared error at sample ``k``: a frame's position on the task's
    axes, or its orientation's log3(R_d^T R)."""
    if isinstance(task, FramePosition):
        target, chosen = np.zeros(3), np.zeros(3)
        target[list(task.axes)], chosen[list(task.axes)] = reference[0][k], 1.0
        residual = crocoddyl.ResidualModelFrameTranslation(state, task.frame_id, target, nu)
        return crocoddyl.CostModelResidual(
            state, crocoddyl.ActivationModelWeightedQuad(chosen), residual)
    residual = crocoddyl.ResidualModelFrameRotation(state, task.frame_id, reference[0][k], nu)
    return crocoddyl.CostModelResidual(state, residual)


def _limits_barrier(crocoddyl: Any, state: Any, nu: int, robot: Any) -> Any:
    """The quadratic barrier of the position and velocity limits on x = (q, v), in the
    tangent space about the neutral configuration (q itself for revolute and prismatic
    joints); a joint without a limit is left free on it."""
    limits, wide, nv = robot.position_limits, 1e20, robot.nv
    lower, upper = np.full(2 * nv, -wide), np.full(2 * nv, wide)
    lower[limits.v_index], upper[limits.v_index] = limits.lower, limits.upper
    speed = np.where(np.isfinite(robot.velocity_limit), robot.velocity_limit, wide)
    lower[nv:], upper[nv:] = -speed, speed
    residual = crocoddyl.ResidualModelState(state, np.concatenate(
        [robot.neutral(), np.zeros(robot.nv)]), nu)
    bounds = crocoddyl.ActivationBounds(lower, upper)
    return crocoddyl.CostModelResidual(
        state, crocoddyl.ActivationModelQuadraticBarrier(bounds), residual)


def _violations(robot: Any, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> dict[str, float]:
    limits = robot.position_limits
    positions = robot.positions(q)[:, limits.v_index]
    over_q = np.maximum(positions - limits.upper, limits.lower - positions)
    over_v = np.abs(v) - robot.velocity_limit
    over_tau = np.abs(tau) - robot.effort_limit
    return {name: float(max(np.nan_to_num(over, nan=0.0, neginf=0.0).max(initial=0.0), 0.0))
            for name, over in (("position", over_q), ("velocity", over_v), ("effort", over_tau))}


def _recording(exp: Experiment, t: np.ndarray, references: list[Any], q: np.ndarray,
               qdot: np.ndarray, solve_time: float) -> Recording:
    """The optimum as a run's recording: the task errors along q (each task's ``references``
    at the times ``t``), the URDF's velocity limits
    as each step's box, every step SOLVED, the solve time spread over the steps (the
    solver's phase)."""
    n, nv = qdot.shape
    state = KinematicState(exp.robot)
    blocks = exp.blocks
    task_error = np.empty((n + 1, blocks[-1][1].stop if blocks else 0))
    for k in range(n + 1):
        state.update(q[k])
        for task, reference, (_, rows) in zip(exp.tasks, references, blocks, strict=True):
            task_error[k, rows] = task.compute(state, reference, k)[0]
    step_time = np.zeros((n, len(PHASES)))
    step_time[:, PHASES.index("solver")] = solve_time / max(n, 1)
    velocity = np.broadcast_to(exp.robot.velocity_limit, (n, nv))
    empty = np.zeros((n + 1, 0))
    rec = Recording(
        t=t, q=q, task_error=task_error, x=empty, x_des=empty, xdot_des=empty,
        orientation_error=empty, qdot=qdot, qdot_min=-velocity, qdot_max=velocity.copy(),
        status=np.full(n, int(Status.SOLVED), np.int8), alpha=np.ones(n),
        iterations=np.zeros(n, np.int32), step_time=step_time, tasks=blocks)
    exp.record_paths(rec)
    return rec

