"""Robot model: a URDF in Pinocchio, and the terms the IK methods need at a configuration q.

This is the one module that knows Pinocchio's API. Everything above it works with the plain
numpy arrays of :class:`ModelTerms`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

TASK_AXES = ("x", "y", "z")


class ModelError(ValueError):
    """A robot description that cannot be used: missing file, unknown frame, bad axes."""


@dataclass
class ModelTerms:
    """The terms of the paper's problem (eq. 1-2) at one configuration q.

    :meth:`RobotModel.compute_terms` returns the same object at every call, with new arrays.
    """

    x: np.ndarray  #: (m,) frame position on the task axes, world frame [m]
    J: np.ndarray  #: (m, nv) task Jacobian, world-aligned: xdot = J qdot
    D: np.ndarray  #: (nv, nv) joint-space inertia (CRBA), symmetric positive definite
    g: np.ndarray  #: (nv,) generalized gravity g(q) = dU/dq [N or N m]


@dataclass(frozen=True)
class PositionLimits:
    """Finite position limits of the one-dimensional joints (revolute, prismatic).

    ``q_index`` and ``v_index`` locate each limited joint in q and in qdot.
    """

    q_index: np.ndarray
    v_index: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


class RobotModel:
    """A fixed-base robot and one task: the position of ``frame`` along ``task_axes``."""

    def __init__(
        self,
        model: pin.Model,
        frame: str,
        task_axes: Sequence[str],
        source: str,
        urdf: Path | None = None,
    ):
        self.model = model
        self.data = model.createData()
        self.source = source
        self.urdf = urdf  #: the URDF file the model was read from, for its visuals
        if not model.existFrame(frame):
            names = ", ".join(f.name for f in model.frames if f.name != "universe")
            raise ModelError(f"{source}: no frame '{frame}' (frames: {names})")
        self.frame = frame
        self.frame_id = model.getFrameId(frame)
        bad = [a for a in task_axes if a not in TASK_AXES]
        if bad or not task_axes or len(set(task_axes)) != len(task_axes):
            raise ModelError(f"task_axes {list(task_axes)}: pick distinct axes among x, y, z")
        self.task_axes = tuple(task_axes)
        self._rows = _row_selector([TASK_AXES.index(a) for a in task_axes])
        m, nv = len(task_axes), model.nv
        self._terms = ModelTerms(
            x=np.zeros(m), J=np.zeros((m, nv)), D=np.zeros((nv, nv)), g=np.zeros(nv)
        )
        #: (nv,) joint speed limits from the URDF [m/s or rad/s]; inf where none is given
        self.velocity_limit = self._velocity_limits()
        #: finite position limits of the revolute and prismatic joints
        self.position_limits = self._position_limits()

    @classmethod
    def from_urdf(cls, path: str | Path, frame: str, task_axes: Sequence[str]) -> RobotModel:
        """Load a fixed-base URDF file (gravity along -z, Pinocchio's default)."""
        path = Path(path)
        if not path.is_file():
            raise ModelError(f"{path}: no such URDF file")
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as exc:
            first_line = str(exc).strip().splitlines()[0] if str(exc).strip() else "parse error"
            raise ModelError(f"{path}: not a usable URDF ({first_line})") from None
        return cls(model, frame, task_axes, source=str(path), urdf=path)

    # -- sizes and names -------------------------------------------------------------------
    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def n_task(self) -> int:
        return len(self.task_axes)

    @property
    def joint_names(self) -> list[str]:
        """Names of the moving joints, in the order of q."""
        return list(self.model.names[1:])

    def neutral(self) -> np.ndarray:
        return pin.neutral(self.model)

    # -- limits from the URDF ----------------------------------------------------------------
    def _velocity_limits(self) -> np.ndarray:
        limit = np.array(self.model.velocityLimit, dtype=float)
        limit[limit <= 0.0] = np.inf  # URDF writes 0 (or nothing) for "no limit"
        return limit

    def _position_limits(self) -> PositionLimits:
        lower, upper = self.model.lowerPositionLimit, self.model.upperPositionLimit
        rows = [
            (j.idx_q, j.idx_v)
            for j in self.model.joints[1:]
            if j.nq == 1
            and j.nv == 1
            and np.isfinite(lower[j.idx_q])
            and np.isfinite(upper[j.idx_q])
            and 0.0 < upper[j.idx_q] - lower[j.idx_q] < 1e10
        ]
        q_index = np.array([r[0] for r in rows], dtype=int)
        v_index = np.array([r[1] for r in rows], dtype=int)
        return PositionLimits(q_index, v_index, lower[q_index].copy(), upper[q_index].copy())

    def within_limits(self, q: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether q respects the finite position limits (to ``tol``)."""
        lim = self.position_limits
        qi = q[lim.q_index]
        return bool(np.all(qi >= lim.lower - tol) and np.all(qi <= lim.upper + tol))

    # -- the terms of the problem ------------------------------------------------------------
    def compute_terms(self, q: np.ndarray) -> ModelTerms:
        """x(q), J(q), D(q), g(q) in one pass over the kinematic tree."""
        model, data, terms, rows = self.model, self.data, self._terms, self._rows
        pin.computeJointJacobians(model, data, q)  # also runs forward kinematics
        placement = pin.updateFramePlacement(model, data, self.frame_id)
        # each call below returns a new array: the terms never alias Pinocchio's data
        terms.x = placement.translation[rows].copy()  # translation is a view into data
        terms.J = pin.getFrameJacobian(model, data, self.frame_id, pin.LOCAL_WORLD_ALIGNED)[rows]
        terms.D = pin.crba(model, data, q)  # pin >= 3 fills the whole symmetric matrix
        terms.g = pin.computeGeneralizedGravity(model, data, q)
        return terms

    def frame_position(self, q: np.ndarray) -> np.ndarray:
        """(m,) position of the task frame on the task axes [m] (a new array)."""
        pin.forwardKinematics(self.model, self.data, q)
        placement = pin.updateFramePlacement(self.model, self.data, self.frame_id)
        return placement.translation[self._rows].copy()

    def frame_pose(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) homogeneous pose of the task frame in the world frame [m]."""
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, self.frame_id).homogeneous

    def joint_origins(self, q: np.ndarray) -> np.ndarray:
        """(n_joints, 3) world positions of the joint frames [m], the base first."""
        pin.forwardKinematics(self.model, self.data, q)
        return np.array([placement.translation for placement in self.data.oMi])

    def visual_model(self) -> pin.GeometryModel:
        """The URDF's visual geometry, ``package://`` meshes resolved from its folder up."""
        if self.urdf is None:
            raise ModelError(f"{self.source}: no URDF file to read visuals from")
        package_dirs = [str(d) for d in self.urdf.resolve().parents]
        try:
            return pin.buildGeomFromUrdf(
                self.model, str(self.urdf), pin.GeometryType.VISUAL, package_dirs=package_dirs
            )
        except (RuntimeError, ValueError) as exc:
            first_line = str(exc).strip().splitlines()[0] if str(exc).strip() else "load error"
            raise ModelError(f"{self.urdf}: visuals not loadable ({first_line})") from None

    def integrate(self, q: np.ndarray, qdot: np.ndarray, dt: float) -> np.ndarray:
        """q (+) qdot dt on the configuration manifold (plain addition for 1-DoF joints)."""
        return pin.integrate(self.model, q, qdot * dt)


def _row_selector(rows: list[int]) -> slice | np.ndarray:
    """Rows of the 6-D frame Jacobian as a slice where it can be one (a view, no copy)."""
    step = rows[1] - rows[0] if len(rows) > 1 else 1
    if step > 0 and rows == list(range(rows[0], rows[-1] + 1, step)):
        return slice(rows[0], rows[-1] + 1, step)
    return np.array(rows)
