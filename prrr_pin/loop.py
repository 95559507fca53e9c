"""The step loop: from q0, choose qd_k, integrate, record, N times.

Each step k at t_k = k dt:

    terms = model terms at q_k                  x_k, J_k, D_k, g_k
    v_k   = xd_d(t_k) + K (x_d(t_k) - x_k)       feedback; K = 0 is the paper's open loop
            (pose tasks, 3 more rows: ff_k - K e_k, e_k = log3(R_d^T R_k); model.orientation_task)
    box   = velocity box at q_k
    qd_k  = method.solve(terms, v_k, box)
    q_k+1 = q_k (+) qd_k dt                      pin.integrate

q[k] and x[k] belong to t[k]; qdot[k] acts on [t[k], t[k+1]].
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .limits import VelocityBox
from .methods import Method
from .model import RobotModel
from .trajectories import Orientation, Trajectory

if TYPE_CHECKING:
    from .energy import EnergyRecord

#: A step's phases: model terms; assembly (command, velocity box and the method's own
#: arithmetic); the numerical solver (method.solver_time); integration; recording the arrays.
PHASES = ("terms", "assembly", "solver", "integrate", "record")
#: samples of the reference evaluated at a time: its temporaries stay below a megabyte however
#: long the run (sampled whole, 10^6 steps took 11 MB beyond the recorded arrays)
CHUNK = 8192


@dataclass
class Recording:
    """A run's arrays; N steps (fewer if the run was interrupted)."""

    t: np.ndarray  #: (N+1,) time [s]
    q: np.ndarray  #: (N+1, nq) configuration
    qdot: np.ndarray  #: (N, nv) joint velocity applied on [t_k, t_k+1]
    qdot_min: np.ndarray  #: (N, nv) lower side of the velocity box of each step
    qdot_max: np.ndarray  #: (N, nv) upper side of the velocity box of each step
    x: np.ndarray  #: (N+1, m) frame position on the task axes [m]
    x_des: np.ndarray  #: (N+1, m) desired position [m]
    xdot_des: np.ndarray  #: (N+1, m) desired velocity [m/s]
    status: np.ndarray  #: (N,) :class:`~prrr_pin.methods.Status` of each step
    #: (N, 5) wall time of each step's phases [s], the columns of :data:`PHASES`
    step_time: np.ndarray
    #: (N+1, 3) pose tasks: e = log3(R_d^T R) [rad]; (N+1, 0) for position tasks
    orientation_error: np.ndarray
    interrupted: bool = False
    #: what the motion cost (:func:`prrr_pin.energy.account`); None until accounted
    energy: EnergyRecord | None = None

    #: the arrays with a row per sample (N+1) and per step (N): every list of them derives
    #: from these two
    PER_SAMPLE: ClassVar = ("t", "q", "x", "x_des", "xdot_des", "orientation_error")
    PER_STEP: ClassVar = ("qdot", "qdot_min", "qdot_max", "status", "step_time")

    @property
    def n_steps(self) -> int:
        return self.qdot.shape[0]

    @staticmethod
    def bytes_needed(n_steps: int, nq: int, nv: int, n_task: int, n_position: int) -> int:
        """The memory [bytes] of a run's arrays, the energy account's included."""
        per_sample = 8 * (1 + nq + 3 * n_position + (n_task - n_position)) + 8
        per_step = 8 * (3 * nv + len(PHASES)) + 1 + 8 * (3 + nv)
        return (n_steps + 1) * per_sample + n_steps * per_step

    def truncated(self, n: int) -> Recording:
        """The first n steps (copies), for a run stopped early."""
        return Recording(
            **{name: getattr(self, name)[: n + 1].copy() for name in self.PER_SAMPLE},
            **{name: getattr(self, name)[:n].copy() for name in self.PER_STEP},
            interrupted=True,
        )


def simulate(
    model: RobotModel,
    method: Method,
    trajectory: Trajectory,
    q0: np.ndarray,
    dt: float,
    n_steps: int,
    box: VelocityBox,
    K: np.ndarray | float = 0.0,
    on_progress: Callable[[int], None] | None = None,
    orientation: Orientation | None = None,
) -> Recording:
    """Run ``n_steps`` steps of ``dt`` seconds from ``q0``.

    ``K`` is the feedback gain [1/s], scalar or one per task row. ``orientation`` is the desired
    orientation of a pose task (required for one, refused otherwise). ``on_progress(k)`` is called
    about a hundred times in a run. Ctrl-C (KeyboardInterrupt) ends the run early and returns
    the steps done so far, with ``interrupted`` set.
    """
    nq, nv, m, p = model.nq, model.nv, model.n_task, len(model.task_axes)
    if (orientation is not None) != model.orientation:
        raise ValueError("give an orientation trajectory exactly for a pose task")
    t = np.arange(n_steps + 1, dtype=float)
    t *= dt
    x_des, xdot_des = np.empty((n_steps + 1, p)), np.empty((n_steps + 1, p))
    for k in range(0, n_steps + 1, CHUNK):
        x_des[k : k + CHUNK], xdot_des[k : k + CHUNK] = trajectory.sample(t[k : k + CHUNK])
    rec = Recording(
        t=t, q=np.empty((n_steps + 1, nq)), qdot=np.empty((n_steps, nv)),
        qdot_min=np.empty((n_steps, nv)), qdot_max=np.empty((n_steps, nv)),
        x=np.empty((n_steps + 1, p)), x_des=x_des, xdot_des=xdot_des,
        status=np.empty(n_steps, dtype=np.int8), step_time=np.zeros((n_steps, len(PHASES))),
        orientation_error=np.zeros((n_steps + 1, m - p)),
    )
    gain = np.broadcast_to(np.asarray(K, dtype=float), (m,)).copy()
    feedback = bool(np.any(gain != 0.0))
    if orientation is not None:
        v = np.empty(m)
    report_every = max(1, n_steps // 100)
    clock = time.perf_counter
    rec.q[0] = q0
    done = 0
    try:
        for k in range(n_steps):
            start = clock()
            q = rec.q[k]
            terms = model.compute_terms(q)
            got_terms = clock()
            if orientation is None:
                v = xdot_des[k] + gain * (x_des[k] - terms.x) if feedback else xdot_des[k]
            else:
                i = k % CHUNK  # this step's sample in the current chunk of the reference
                if i == 0:
                    R_des, w_des = orientation.sample(t[k : k + CHUNK])
                e, feed_forward = model.orientation_task(terms, R_des[i], w_des[i])
                rec.orientation_error[k] = e
                v[:p] = xdot_des[k] + gain[:p] * (x_des[k] - terms.x)
                v[p:] = feed_forward - gain[p:] * e
            lower, upper = box.update(q)
            qdot, status = method.solve(terms, v, lower, upper)
            solved = clock()
            rec.q[k + 1] = model.integrate(q, qdot, dt)
            integrated = clock()
            rec.x[k] = terms.x
            rec.qdot_min[k] = lower
            rec.qdot_max[k] = upper
            rec.qdot[k] = qdot
            rec.status[k] = status
            done = k + 1
            if on_progress is not None and k % report_every == 0:
                on_progress(k)
            phases = rec.step_time[k]
            phases[0] = got_terms - start
            phases[1] = solved - got_terms - method.solver_time
            phases[2] = method.solver_time
            phases[3] = integrated - solved
            phases[4] = clock() - integrated
        if on_progress is not None:
            on_progress(n_steps)
    except KeyboardInterrupt:
        rec = rec.truncated(done)
    rec.x[done] = model.frame_position(rec.q[done])
    if orientation is not None:
        final = model.compute_terms(rec.q[done])
        R_end, w_end = orientation.sample(t[done : done + 1])
        rec.orientation_error[done] = model.orientation_task(final, R_end[0], w_end[0])[0]
    return rec
