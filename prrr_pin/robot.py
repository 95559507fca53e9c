"""The robot: a URDF (a file, or a robot of example-robot-data) or a Pinocchio model given from
Python, its root fixed or a free flyer (a legged robot's base), with the limits its description
declares and its joints as users write them.

This module and :mod:`prrr_pin.step.state` are the ones that know Pinocchio's API. The
per-step kinematic state (frames, Jacobians, D(q), g(q) at one q) is
:class:`prrr_pin.step.state.KinematicState`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .errors import InputError, ModelError, first_line

if TYPE_CHECKING:
    from ._core import Model as CoreModel


@dataclass(frozen=True)
class PositionLimits:
    """Finite position limits of the one-dimensional joints (revolute, prismatic).

    ``q_index`` and ``v_index`` locate each limited joint in q and in qdot.
    """

    q_index: np.ndarray
    v_index: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class JointInfo:
    """One joint as Pinocchio reads it: kind (RZ, PX, RUBZ, ...), sizes, URDF limits."""

    name: str
    kind: str
    nq: int
    nv: int
    lower: float  #: [rad or m]
    upper: float
    velocity: float  #: [rad/s or m/s]; 0 where the URDF gives none
    effort: float  #: [N m or N]


@dataclass(frozen=True)
class _Reduction:
    """Joints locked at fixed values: the full model and what ``pin.buildReducedModel`` needs."""

    full: pin.Model
    joint_ids: list[int]
    q_full: np.ndarray  #: the full configuration holding the locked values


#: the six velocity rows of a free-flyer base, as names: its twist in its own frame (linear
#: [m/s], angular [rad/s]), and as positions its place and roll, pitch, yaw in the world
BASE_ROWS = ("base_x", "base_y", "base_z", "base_rx", "base_ry", "base_rz")


class Robot:
    """A robot whose joints each have one degree of freedom (revolute, prismatic, continuous),
    on a fixed base or on a free-flyer root (Pinocchio's: q starts with the base's position and
    quaternion (x, y, z, w), qd with its twist in its own frame), read from ``source``;
    ``urdf`` is the file its visuals come from."""

    def __init__(
        self,
        model: pin.Model,
        source: str,
        urdf: Path | None = None,
        reduction: _Reduction | None = None,
        mimics: Mapping[str, str] | None = None,
    ):
        refuse_unhandled_joints(model, source)
        refuse_unphysical_bodies(model, source)
        if model.nv == 0:
            why = "every joint is locked" if reduction is not None else "its joints are all fixed"
            raise ModelError(f"{source}: no joint to move ({why})")
        self.model = model
        self.data = model.createData()  #: for the post-run kinematics here, not the step's
        self.source = source
        self.urdf = urdf  #: the URDF file the model was read from, for its geometry
        self._reduction = reduction
        #: the URDF's mimic joints: name -> the joint it follows (:func:`mimic_joints`)
        self.mimics = dict(mimics or {})
        self._geometry: dict[pin.GeometryType, pin.GeometryModel] = {}
        #: (nv,) joint speed limits from the URDF [m/s or rad/s]; inf where none is given and
        #: on a free-flyer base's rows (a base_velocity limit bounds those)
        self.velocity_limit = self._unbounded_base(_declared(model.velocityLimit))
        #: (nv,) joint effort limits from the URDF [N m or N]; inf where none is given and on
        #: a free-flyer base's rows (no actuator: the contacts push it)
        self.effort_limit = self._unbounded_base(_declared(model.effortLimit))
        #: finite position limits of the revolute and prismatic joints
        self.position_limits = self._position_limits()
        #: the SRDF its disabled collision pairs come from (:meth:`use_srdf`), if any
        self.srdf: Path | None = None
        #: the link pairs that SRDF says never collide, or need not be checked
        self.disabled_collisions: frozenset[frozenset[str]] = frozenset()

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        locked_joints: Mapping[str, float] | None = None,
        q_reference: np.ndarray | None = None,
        source: str | None = None,
        floating_base: bool = False,
    ) -> Robot:
        """Load a URDF file (gravity along -z, Pinocchio's default), its root link fixed in the
        world or, with ``floating_base``, on a free flyer.

        ``locked_joints`` (name -> value [rad or m]) are removed from the model, held at their
        value; the other joints of ``q_reference`` (default: neutral) do not matter."""
        path = Path(path)
        if not path.is_file():
            raise ModelError(f"{path}: no such URDF file")
        root = check_urdf_values(path)
        try:
            model = (pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if floating_base
                     else pin.buildModelFromUrdf(str(path)))
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"{path}: not a usable URDF ({first_line(exc, 'parse error')})"
                             ) from None
        source = source or str(path)
        reduction = None
        if locked_joints:
            reduction = _lock(model, locked_joints, q_reference, str(path))
            model = pin.buildReducedModel(model, reduction.joint_ids, reduction.q_full)
        return cls(model, source, path, reduction, mimic_joints(root))

    def use_srdf(self, path: Path, strict: bool = True) -> None:
        """Take the link pairs of the SRDF at ``path`` (its ``disable_collisions`` elements) as
        the pairs a self-collision limit skips; a pair naming a link the robot lacks is
        refused, or with ``strict`` false left out (a shipped robot whose SRDF is its whole
        family's). Raises ModelError for a file that does not read or a link refused."""
        self.disabled_collisions = read_srdf(path, {f.name for f in self.model.frames}, strict)
        self.srdf = path

    @cached_property
    def archive(self) -> str:
        """The model as Pinocchio's archive (``pin.Model.saveToString``), how it crosses into
        the compiled core; made once, as the model is fixed once loaded."""
        return self.model.saveToString()

    @cached_property
    def core_model(self) -> CoreModel:
        """The model as the compiled core holds it (``prrr_pin._core.Model``), parsed from
        :attr:`archive` once: every kinematic state of the robot shares it, every pipeline
        and energy account copies it."""
        from .native import core

        return core.Model(self.archive)

    def frame_id(self, frame: str) -> int:
        """The index of the frame named ``frame``. Raises ModelError listing the frames."""
        if not self.model.existFrame(frame):
            names = ", ".join(f.name for f in self.model.frames if f.name != "universe")
            raise ModelError(f"{self.source}: no frame '{frame}' (frames: {names})")
        return self.model.getFrameId(frame)

    @property
    def locked(self) -> bool:
        """Whether joints of the URDF are locked out of this model."""
        return self._reduction is not None

    def reduce(self, q_full: np.ndarray) -> np.ndarray:
        """The configuration of this (possibly reduced) model from a full one."""
        if self._reduction is None:
            return q_full.copy()
        full = self._reduction.full
        kept = [j for j in range(1, full.njoints) if j not in self._reduction.joint_ids]
        return np.concatenate([q_full[full.idx_qs[j] : full.idx_qs[j] + full.nqs[j]] for j in kept])

    # -- sizes and names -------------------------------------------------------------------
    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @cached_property
    def floating_base(self) -> bool:
        """Whether its root is a free flyer: velocity rows 0..5 its base's twist."""
        return self.model.njoints > 1 and self.model.joints[1].shortname() == "JointModelFreeFlyer"

    @property
    def actuated(self) -> slice:
        """The velocity rows of the joints (all but a free-flyer base's six)."""
        return slice(6 if self.floating_base else 0, self.nv)

    @property
    def joint_names(self) -> list[str]:
        """A name per velocity row: the moving joints in the order of qd, a free-flyer base's
        six rows as :data:`BASE_ROWS` (a new list)."""
        return list(self._row_names)

    @cached_property
    def _row_names(self) -> tuple[str, ...]:
        names = list(self.model.names[1:])
        return (*BASE_ROWS, *names[1:]) if self.floating_base else tuple(names)

    def _unbounded_base(self, limit: np.ndarray) -> np.ndarray:
        limit[: self.actuated.start] = np.inf
        return limit

    def neutral(self) -> np.ndarray:
        return pin.neutral(self.model)

    def joints(self) -> list[JointInfo]:
        """The 1-DoF joints as Pinocchio reads them, in the order of q (a free-flyer base is
        not one: :meth:`base`)."""
        m = self.model
        return [
            JointInfo(
                name, joint.shortname().removeprefix("JointModel"), joint.nq, joint.nv,
                float(m.lowerPositionLimit[joint.idx_q]), float(m.upperPositionLimit[joint.idx_q]),
                float(m.velocityLimit[joint.idx_v]), float(m.effortLimit[joint.idx_v]),
            )
            for joint, name in zip(m.joints[1:], m.names[1:], strict=True)
            if joint.nv == 1
        ]

    def base(self) -> str:
        """The base in a line: fixed in the world, or its free flyer and the link it moves."""
        if not self.floating_base:
            return "base: fixed in the world"
        link = next(f.name for f in self.model.frames
                    if f.parentJoint == 1 and f.type == pin.FrameType.BODY)
        return (f"base: free flyer '{self.model.names[1]}' moving link '{link}' (q: x, y, z [m], "
                "quaternion x, y, z, w; qd: its twist in its own frame, linear then angular); "
                "velocity rows " + ", ".join(BASE_ROWS))

    def frame_names(self) -> list[str]:
        """Names of the frames a task can use (links and fixed joints' children)."""
        return [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]

    def total_mass(self) -> float:
        """[kg]"""
        return float(pin.computeTotalMass(self.model))

    def massless_links(self) -> list[str]:
        """The links moved by a joint that carry no mass (no ``<inertial>``, or mass 0, with
        whatever is fixed to them): D(q) is singular when there is one at the end of a chain."""
        m = self.model
        bodies = [f for f in m.frames if f.type == pin.FrameType.BODY]
        return [
            next((f.name for f in bodies if f.parentJoint == j), f"the link of joint {m.names[j]}")
            for j in range(1, m.njoints)
            if m.inertias[j].mass <= 0.0
        ]

    # -- limits from the URDF ----------------------------------------------------------------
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

    def outside_limits(self, q: np.ndarray, tol: float = 1e-9) -> list[str]:
        """The joints of q past their finite position limits (to ``tol``), each as
        ``name = value outside [lower, upper]``."""
        lim, names = self.position_limits, self.joint_names
        return [
            f"{names[v]} = {q[i]:.4g} outside [{low:.4g}, {high:.4g}]"
            for i, v, low, high in zip(lim.q_index, lim.v_index, lim.lower, lim.upper, strict=True)
            if not low - tol <= q[i] <= high + tol
        ]

    def within_limits(self, q: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether q respects the finite position limits (to ``tol``)."""
        return not self.outside_limits(q, tol)

    # -- joint positions as users write them ----------------------------------------------------
    def configuration(self, positions: Sequence[float]) -> np.ndarray:
        """Pinocchio's configuration q (nq) from one position per velocity row (nv) [rad or m]:
        a continuous joint's angle becomes its (cos, sin) pair, a free-flyer base's x, y, z
        [m], roll, pitch, yaw [rad] (URDF's, world frame) its position and quaternion. Raises
        InputError."""
        if len(positions) != self.nv:
            rows = "the base's six, then one per joint" if self.floating_base else "joints"
            raise InputError(f"{self.source}: {len(positions)} positions, the robot has "
                             f"{self.nv} {rows} ({', '.join(self.joint_names)})")
        q = np.empty(self.nq)
        values = list(positions)
        if self.floating_base:
            base = pin.SE3(pin.rpy.rpyToMatrix(*values[3:6]), np.array(values[:3], dtype=float))
            q[:7] = pin.SE3ToXYZQUAT(base)
        joints = self.model.joints[2:] if self.floating_base else self.model.joints[1:]
        for joint, value in zip(joints, values[self.actuated], strict=True):
            if joint.nq == 2:  # continuous: (cos, sin)
                q[joint.idx_q : joint.idx_q + 2] = math.cos(value), math.sin(value)
            else:
                q[joint.idx_q] = value
        return q

    def positions(self, q: np.ndarray) -> np.ndarray:
        """One position per velocity row [rad or m] from configurations q (..., nq): a
        continuous joint's angle is atan2(sin, cos), a free-flyer base's orientation roll,
        pitch, yaw, each unwrapped along a sequence of them (..., nv). Raises InputError."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 0 or q.shape[-1] != self.nq:
            raise InputError(f"{self.source}: configurations of shape {q.shape}, the robot's "
                             f"have nq = {self.nq}")
        out = np.empty((*q.shape[:-1], self.nv))
        for joint in self.model.joints[1:]:
            if joint.nq == 7:
                out[..., :3] = q[..., :3]
                rpy = _quaternions_to_rpy(q[..., 3:7].reshape(-1, 4)).reshape((*q.shape[:-1], 3))
                out[..., 3:6] = np.unwrap(rpy, axis=0) if q.ndim > 1 else rpy
            elif joint.nq == 2:
                angle = np.arctan2(q[..., joint.idx_q + 1], q[..., joint.idx_q])
                out[..., joint.idx_v] = np.unwrap(angle, axis=0) if q.ndim > 1 else angle
            else:
                out[..., joint.idx_v] = q[..., joint.idx_q]
        return out

    # -- kinematics and dynamics along a recorded run ----------------------------------------
    def potential_energy(self, q: np.ndarray) -> float:
        """U(q) [J], the gravity potential of the moving links (zero at height zero)."""
        return float(pin.computePotentialEnergy(self.model, self.data, q))

    def frame_pose(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """(4, 4) homogeneous pose of frame ``frame_id`` in the world frame [m]."""
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, frame_id).homogeneous

    def visual_model(self) -> pin.GeometryModel:
        """The URDF's visual geometry (:meth:`geometry_model`)."""
        return self.geometry_model(pin.GeometryType.VISUAL)

    def geometry_model(self, kind: pin.GeometryType) -> pin.GeometryModel:
        """The URDF's visual or collision geometry, ``package://`` meshes resolved from its
        folder up (read once). Raises ModelError."""
        if kind not in self._geometry:
            self._geometry[kind] = self._read_geometry(kind)
        return self._geometry[kind]

    def _read_geometry(self, kind: pin.GeometryType) -> pin.GeometryModel:
        what = "visuals" if kind == pin.GeometryType.VISUAL else "collision geometry"
        if self.urdf is None:
            raise ModelError(f"{self.source}: no URDF file to read {what} from")
        package_dirs = [str(d) for d in self.urdf.resolve().parents]
        full = self.model if self._reduction is None else self._reduction.full
        try:
            geometry = pin.buildGeomFromUrdf(full, str(self.urdf), kind,
                                             package_dirs=package_dirs)
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"{self.urdf}: {what} not loadable "
                             f"({first_line(exc, 'load error')})") from None
        if self._reduction is not None:
            r = self._reduction
            _, geometry = pin.buildReducedModel(r.full, geometry, r.joint_ids, r.q_full)
        return geometry

    def integrate(self, q: np.ndarray, qdot: np.ndarray, dt: float) -> np.ndarray:
        """q (+) qdot dt on the configuration manifold (plain addition for 1-DoF joints)."""
        return pin.integrate(self.model, q, qdot * dt)


def _lock(
    model: pin.Model, locked: Mapping[str, float], q_reference: np.ndarray | None, source: str
) -> _Reduction:
    q_full = pin.neutral(model) if q_reference is None else np.array(q_reference, dtype=float)
    ids = []
    for name, value in locked.items():
        if not model.existJointName(name):
            names = ", ".join(model.names[1:])
            raise ModelError(f"{source}: no joint '{name}' to lock (joints: {names})")
        joint = model.joints[model.getJointId(name)]
        if joint.nv != 1:
            raise ModelError(f"{source}: joint '{name}' is not 1-DoF, it cannot be locked")
        if joint.nq == 2:  # continuous: the angle as (cos, sin), no limits
            q_full[joint.idx_q : joint.idx_q + 2] = math.cos(value), math.sin(value)
        else:
            low = model.lowerPositionLimit[joint.idx_q]
            high = model.upperPositionLimit[joint.idx_q]
            if not low - 1e-12 <= value <= high + 1e-12:
                raise ModelError(f"{source}: '{name}' locked at {value}, outside [{low}, {high}]")
            q_full[joint.idx_q] = value
        ids.append(model.getJointId(name))
    return _Reduction(model, sorted(ids), q_full)


def mimic_joints(root: ET.Element) -> dict[str, str]:
    """A URDF's mimic joints: name -> the joint it follows. A fixed joint that carries a
    ``<mimic>`` tag has nothing to follow with, and is none."""
    return {
        joint.get("name", ""): mimic.get("joint", "")
        for joint in root.iter("joint")
        if (mimic := joint.find("mimic")) is not None and joint.get("type") != "fixed"
    }


def read_srdf(path: Path, links: set[str], strict: bool = True) -> frozenset[frozenset[str]]:
    """The link pairs an SRDF file's ``disable_collisions`` elements name, each of two links
    of ``links``; a pair naming another link raises ModelError naming the file and that link,
    or with ``strict`` false is left out."""
    if not path.is_file():
        raise ModelError(f"{path}: no such file")
    try:
        root = ET.parse(path).getroot()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read the SRDF ({exc.strerror or exc})") from None
    except ET.ParseError as exc:
        raise ModelError(f"{path}: not an SRDF ({exc})") from None
    pairs = set()
    for element in root.iter("disable_collisions"):
        pair = (element.get("link1", ""), element.get("link2", ""))
        lacking = [link for link in pair if link not in links]
        if lacking and strict:
            raise ModelError(f"{path}: disable_collisions names link '{lacking[0]}', which the "
                             "robot lacks")
        if not lacking:
            pairs.add(frozenset(pair))
    return frozenset(pairs)


#: the numbers of a URDF, by element and attribute: (what may be given, what must hold)
_NUMBERS: dict[tuple[str, str], str] = {
    ("mass", "value"): "nonnegative",
    **{("inertia", key): "finite" for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    ("origin", "xyz"): "finite", ("origin", "rpy"): "finite", ("axis", "xyz"): "nonzero",
    ("limit", "lower"): "finite", ("limit", "upper"): "finite",
    ("limit", "velocity"): "nonnegative", ("limit", "effort"): "nonnegative",
}


def check_urdf_values(path: Path) -> ET.Element:
    """Refuse a URDF whose numbers are not physical: a mass, inertia, origin or limit that is
    not a finite number (Pinocchio would drop or keep it silently), a negative mass, speed or
    effort, a joint axis of length zero, or a lower limit above the upper one. Returns the
    file's XML root; raises ModelError naming the link or joint."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ModelError(f"{path}: not a usable URDF (XML: {exc})") from None
    for owner in (*root.iter("link"), *root.iter("joint")):
        where = f"{path}: {owner.tag} '{owner.get('name', '')}'"
        moving = owner.tag == "joint" and owner.get("type") != "fixed"
        for element in owner.iter():
            if owner.tag == "joint" and element.tag in ("axis", "limit") and not moving:
                continue  # a fixed joint's axis and limits mean nothing
            for attribute, text in element.attrib.items():
                rule = _NUMBERS.get((element.tag, attribute))
                if rule is not None:
                    _check_numbers(text, rule, f"{where}: <{element.tag} {attribute}>")
        limit = owner.find("limit")
        if moving and limit is not None and owner.get("type") != "continuous":
            lower, upper = (float(limit.get(k, "0")) for k in ("lower", "upper"))
            if lower > upper:
                raise ModelError(f"{where}: <limit> lower {lower:g} above upper {upper:g}")
    return root


def _check_numbers(text: str, rule: str, where: str) -> None:
    try:
        values = [float(word) for word in text.split()]
    except ValueError:
        raise ModelError(f"{where}: {text!r} is not a number") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise ModelError(f"{where}: {text!r} is not a finite number")
    if rule == "nonnegative" and values[0] < 0:
        raise ModelError(f"{where}: {text!r} is negative")
    if rule == "nonzero" and not any(values):
        raise ModelError(f"{where}: {text!r} has length zero (a joint needs an axis)")


def refuse_unphysical_bodies(model: pin.Model, source: str) -> None:
    """Each moving body (a joint's links merged, as Pinocchio holds them) must have a finite,
    nonnegative mass and a rotational inertia about its centre of mass with no negative
    principal moment: no body has one (a URDF's own rounding, absorbed by the merge, is
    allowed for). Raises ModelError naming the joint."""
    for j in range(1, model.njoints):
        body = model.inertias[j]
        values = np.concatenate([[body.mass], body.lever, body.inertia.ravel()])
        where = f"{source}: the body moved by joint '{model.names[j]}'"
        if not np.isfinite(values).all() or body.mass < 0.0:
            raise ModelError(f"{where} has mass {body.mass:g} kg and inertia entries that "
                             "are not all finite numbers")
        smallest = np.linalg.eigvalsh(body.inertia)[0]
        if smallest < -1e-9 * max(1.0, float(np.trace(body.inertia))):
            raise ModelError(f"{where} has a negative principal moment of inertia "
                             f"({smallest:.3g} kg m^2): no body has that inertia")


def _quaternions_to_rpy(quaternions: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (x, y, z, w) -> (N, 3) roll, pitch, yaw [rad]: URDF's angles
    about the fixed world axes x, y then z."""
    from scipy.spatial.transform import Rotation  # scipy: only for a free-flyer base's runs

    return Rotation.from_quat(quaternions).as_euler("xyz")


def refuse_unhandled_joints(model: pin.Model, source: str) -> None:
    """The methods take joints of one degree of freedom each (revolute, prismatic,
    continuous), on a fixed base or a free-flyer root; anything else is refused rather than
    answered wrongly."""
    for index, (joint, name) in enumerate(zip(model.joints[1:], model.names[1:], strict=True)):
        kind = joint.shortname()
        if joint.nv != 1 and not (index == 0 and kind == "JointModelFreeFlyer"):
            what = ("a free flyer below the root" if "FreeFlyer" in kind
                    else f"a {kind} joint")
            raise ModelError(
                f"{source}: joint '{name}' is {what}; prrr_pin handles 1-DoF joints, on a fixed "
                "base or a free-flyer root"
            )


def _declared(limit: np.ndarray) -> np.ndarray:
    """A URDF limit per velocity row, inf where the URDF writes 0 (or nothing) for "no limit"."""
    limit = np.array(limit, dtype=float)
    limit[limit <= 0.0] = np.inf
    return limit
