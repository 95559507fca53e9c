"""What a run records: the step loop's arrays (:class:`Recording`), its energy account's
(:class:`EnergyRecord`), with a collision limit its clearance (:class:`ClearanceRecord`), with
contacts what they supply (:class:`ContactRecord`), each with the rows it has per sample and per
step, as the result files name them, and each task's block of the stacked task error with what a
run shows of it (:class:`TaskView`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..native import core

#: A step's phases: the kinematic state and the task rows (the command included); assembly
#: (objective, box and the method's own arithmetic); the numerical solver (the result's
#: solver_time); integration; recording the arrays (defined in cpp/src/constants.hpp)
PHASES: tuple[str, ...] = core.PHASES


@dataclass(frozen=True)
class TaskView:
    """What a run shows of a task: its ``name`` (a figure's legend), the ``unit`` of its error
    ("m", "rad", or "" where its rows mix them), ``axes``, the world axes (0, 1, 2 for x, y, z)
    its rows are the coordinates of a point on (its reference(t) then gives (x_d, xd_d), so
    the figures and the replay draw the desired path and the actual one), ``frame_id``, a
    frame the replay marks, and ``com``, whether that point is the robot's centre of mass
    rather than a frame's origin."""

    name: str
    unit: str = ""
    axes: tuple[int, ...] = ()
    frame_id: int | None = None
    com: bool = False


#: a task's block of the recording's task_error: what it shows, and its columns
TaskBlock = tuple[TaskView, slice]


@dataclass
class EnergyRecord:
    """The energy account of a run of N steps."""

    kinetic_energy: np.ndarray  #: (N,) T_k [J]
    objective: np.ndarray  #: (N,) the objective's value at each step's qd
    torque: np.ndarray  #: (N, nv) tau_k [N m or N]
    power: np.ndarray  #: (N,) P_k = tau_k^T v_k [W]
    potential_energy: np.ndarray  #: (N+1,) U(q_k) [J]

    #: its arrays with a row per sample (N+1) and per step (N), as trajectory.npz names them
    PER_SAMPLE: ClassVar = ("potential_energy",)
    PER_STEP: ClassVar = ("kinetic_energy", "objective", "torque", "power")

    @staticmethod
    def row_bytes(nv: int) -> tuple[int, int]:
        """The memory of its arrays [bytes] per sample and per step, for ``nv`` joints."""
        return 8 * len(EnergyRecord.PER_SAMPLE), 8 * (len(EnergyRecord.PER_STEP) - 1 + nv)


@dataclass
class StepEnergy:
    """What the loop's kinematic state held at each of N steps' q (U: at the N + 1 samples'),
    for the energy account to take instead of computing again; not saved (the account keeps T
    and U)."""

    kinetic: np.ndarray  #: (N,) T_k = 1/2 qd_k^T D(q_k) qd_k [J]
    potential: np.ndarray  #: (N + 1,) U(q_k) [J]
    gravity: np.ndarray  #: (N, nv) g(q_k) [N m or N]
    #: (N,) the values of the objective's terms the core computes, at each step's qd (a term
    #: of your own, written in Python, adds its own value in the account)
    objective: np.ndarray

    @staticmethod
    def row_bytes(nv: int) -> tuple[int, int]:
        """Its memory [bytes] per sample and per step, for ``nv`` joints."""
        return 8, 8 * (2 + nv)


@dataclass
class ContactRecord:
    """What the contacts holding a free-flyer base supply over N steps, and how well they
    held: the forces (least norm) that make up the base's rows of the inverse dynamics, in the
    world's axes at each held frame, 3 rows a frame (force [N]) or 6 for a flat one (force,
    then torque [N m]); each frame's drift from where it is held."""

    contact_force: np.ndarray  #: (N, rows)
    contact_drift: np.ndarray  #: (N+1, frames) distance from the held position [m]
    #: (N+1, frames) angle from the held orientation [rad]; no columns for point contacts
    contact_turn: np.ndarray
    contact_frames: np.ndarray  #: (frames,) the held frames' names

    PER_SAMPLE: ClassVar = ("contact_drift", "contact_turn")
    PER_STEP: ClassVar = ("contact_force",)
    CONSTANT: ClassVar = ("contact_frames",)

    @property
    def rows_per_frame(self) -> int:
        return self.contact_force.shape[1] // max(len(self.contact_frames), 1)

    def normal_force(self) -> np.ndarray:
        """(N, frames) each frame's force along the world's z [N]: below zero the ground
        would have to pull."""
        return self.contact_force[:, 2 :: self.rows_per_frame]

    @staticmethod
    def row_bytes(rows: int, frames: int) -> tuple[int, int]:
        """Its memory [bytes] per sample and per step, for ``rows`` force rows of ``frames``
        held frames."""
        flat = rows == 6 * frames
        return 8 * frames * (2 if flat else 1), 8 * rows


@dataclass
class ClearanceRecord:
    """How near a run's collision limit let its pairs come, over N steps."""

    least_distance: np.ndarray  #: (N+1,) the least signed distance over the pairs [m]
    closest_pair: np.ndarray  #: (N+1,) that pair's index into ``pair_names``
    active_rows: np.ndarray  #: (N,) the limit's rows with a bound at each step
    pair_names: np.ndarray  #: (pairs,) each pair as "a - b"
    safety_distance: float  #: d_s [m]
    influence_distance: float  #: d_i [m]

    #: its arrays with a row per sample (N+1) and per step (N), and those of neither (its
    #: scalars and names), as trajectory.npz names them
    PER_SAMPLE: ClassVar = ("least_distance", "closest_pair")
    PER_STEP: ClassVar = ("active_rows",)
    CONSTANT: ClassVar = ("pair_names", "safety_distance", "influence_distance")
    ROW_BYTES: ClassVar = (8 + 4, 4)  #: its memory [bytes] per sample and per step


@dataclass
class Recording:
    """A run's arrays; N steps (fewer if the run was interrupted)."""

    t: np.ndarray  #: (N+1,) time [s]
    q: np.ndarray  #: (N+1, nq) configuration
    #: (N+1, m) the stacked tasks' errors e = actual - desired ([m] for positions, [rad] for
    #: orientations)
    task_error: np.ndarray
    #: (N+1, p) the path: the first frame-position task's position [m] (p = 0 without one),
    x: np.ndarray
    x_des: np.ndarray  #: (N+1, p) its desired position [m]
    xdot_des: np.ndarray  #: (N+1, p) its desired velocity [m/s]
    #: (N+1, 3) the orientation task's error e = log3(R_d^T R) [rad]; (N+1, 0) without one
    orientation_error: np.ndarray
    qdot: np.ndarray  #: (N, nv) joint velocity applied on [t_k, t_k+1]
    qdot_min: np.ndarray  #: (N, nv) lower side of the velocity box of each step
    qdot_max: np.ndarray  #: (N, nv) upper side of the velocity box of each step
    status: np.ndarray  #: (N,) :class:`~prrr_pin.step.problem.Status` of each step
    alpha: np.ndarray  #: (N,) the share of the command applied (below 1 on SCALED steps)
    iterations: np.ndarray  #: (N,) QP solver iterations of each step
    #: (N, 5) wall time of each step's phases [s], the columns of :data:`PHASES`
    step_time: np.ndarray
    interrupted: bool = False
    #: what the motion cost (:func:`prrr_pin.step.energy.account`); None until accounted
    energy: EnergyRecord | None = None
    #: how near its collision limit let the pairs come
    #: (:func:`prrr_pin.step.limits.collision.clearance`); None without one
    clearance: ClearanceRecord | None = None
    #: what its contacts supply (:func:`prrr_pin.step.energy.account`); None without them
    contacts: ContactRecord | None = None
    #: each task's block of task_error, in task order
    tasks: tuple[TaskBlock, ...] = ()
    #: T, U and g at each step from the loop, until the energy account takes them
    at_steps: StepEnergy | None = None

    #: the arrays with a row per sample (N+1) and per step (N): every list of them derives
    #: from these two and :meth:`row_shapes`
    PER_SAMPLE: ClassVar = ("t", "q", "task_error", "x", "x_des", "xdot_des",
                            "orientation_error")
    PER_STEP: ClassVar = ("qdot", "qdot_min", "qdot_max", "status", "alpha", "iterations",
                          "step_time")

    @staticmethod
    def row_shapes(nq: int, nv: int, m: int, p: int, n_rot: int) -> dict[str, tuple]:
        """Each array's row shape and type, for ``m`` task rows, a path on ``p`` axes and
        ``n_rot`` orientation rows."""
        f8 = np.float64
        return {
            "t": ((), f8), "q": ((nq,), f8), "task_error": ((m,), f8), "x": ((p,), f8),
            "x_des": ((p,), f8), "xdot_des": ((p,), f8), "orientation_error": ((n_rot,), f8),
            "qdot": ((nv,), f8), "qdot_min": ((nv,), f8), "qdot_max": ((nv,), f8),
            "status": ((), np.int8), "alpha": ((), f8), "iterations": ((), np.int32),
            "step_time": ((len(PHASES),), f8),
        }

    @classmethod
    def allocate(cls, n_steps: int, shapes: dict[str, tuple]) -> Recording:
        """Uninitialised arrays for a run of ``n_steps`` (:meth:`row_shapes`)."""
        rows = {**dict.fromkeys(cls.PER_SAMPLE, n_steps + 1),
                **dict.fromkeys(cls.PER_STEP, n_steps)}
        return cls(**{name: np.empty((rows[name], *shape), dtype)
                      for name, (shape, dtype) in shapes.items()})

    @classmethod
    def bytes_needed(
        cls, n_steps: int, shapes: dict[str, tuple], more: tuple[int, int] = (0, 0)
    ) -> int:
        """The memory [bytes] of a run's arrays (:meth:`row_shapes`), with ``more`` bytes per
        sample and per step (its energy account's)."""
        row = {name: np.dtype(dtype).itemsize * math.prod(shape)
               for name, (shape, dtype) in shapes.items()}
        return ((n_steps + 1) * (sum(row[name] for name in cls.PER_SAMPLE) + more[0])
                + n_steps * (sum(row[name] for name in cls.PER_STEP) + more[1]))

    @property
    def n_steps(self) -> int:
        return self.qdot.shape[0]

    def truncated(self, n: int) -> Recording:
        """The first n steps (copies), for a run stopped early."""
        return Recording(
            **{name: getattr(self, name)[: n + 1].copy() for name in self.PER_SAMPLE},
            **{name: getattr(self, name)[:n].copy() for name in self.PER_STEP},
            interrupted=True, tasks=self.tasks,
        )

    def error_of(self, block: TaskBlock) -> np.ndarray:
        """(N+1, rows) a task's error, a view of its block."""
        return self.task_error[:, block[1]]
