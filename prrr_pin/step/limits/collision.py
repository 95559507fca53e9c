"""Collision avoidance: the robot's collision geometry kept out of a scene of obstacles (and,
where asked, out of itself), as inequality rows, the velocity damper of Faverjon and
Tournassoud (cpp/src/limits/collision.cpp). For a pair at distance d < d_i,

    d'(qd) = n^T (J_b(p_b) - J_a(p_a)) qd >= -xi (d - d_s) / (d_i - d_s)

with p_a, p_b the pair's witness points, n the unit normal from a to b and J the point
Jacobians on world axes, all from coal at the step's q: the distance may shrink at xi [m/s]
at most where it is d_i, not at all at d_s, and must grow below d_s (at xi at most, so that
a deep start asks no more than the joints can give), so a start inside d_s or in penetration
(coal's distance then negative) moves out. The row is the distance's
first-order change: over a step of dt the distance can fall below d_s by the linearisation
error, O(dt^2). The robot's meshes, and a mesh obstacle's, are replaced by their convex hulls
(coal, qhull): a pair of hulls costs about a microsecond, a pair of meshes a hundred
(docs/benchmarks.md). The self pairs leave out the bodies on one joint or on a joint and its
parent, and the link pairs the robot's SRDF disables. After a run, :func:`clearance` replays
the limit along the recorded configurations for the least distance at each sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import coal
import numpy as np
import pinocchio as pin
from pydantic import Field, model_validator

from ...errors import ConfigError, InputError, ModelError, first_line
from ...native import core
from ...robot import Robot
from ...schema import (
    FiniteFloat,
    Flag,
    NonNegativeFloat,
    PositiveFloat,
    Section,
    Text,
    file_in,
)
from ..context import BuildContext
from ..recording import ClearanceRecord
from ..state import KinematicState
from . import LimitOptions

Vector3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]


@dataclass(frozen=True)
class Body:
    """A shape kept apart: ``kind`` and ``parameters`` as the core takes them [m], on joint
    ``joint`` (0: fixed in the world) at ``placement`` (4, 4) in that joint's frame; ``link``
    the robot's link it is part of, None for an obstacle of the scene."""

    name: str
    kind: str
    parameters: np.ndarray
    joint: int
    placement: np.ndarray
    link: str | None = None


class CollisionLimit(core.CollisionLimit):
    """Two rows per pair of ``bodies`` (indices into them), ``influence`` d_i and ``safety`` d_s
    [m], ``gain`` xi [m/s], ``qdot_max`` (nv,) the joints' speed limits (inf where none);
    computed by the core (cpp/src/limits/collision.cpp)."""

    def __init__(self, bodies: Sequence[Body], pairs: Sequence[tuple[int, int]],
                 qdot_max: np.ndarray, influence: float, safety: float, gain: float):
        if not 0.0 <= safety < influence:
            raise InputError(f"collision limit: need 0 <= safety < influence, got safety "
                             f"{safety} and influence {influence}")
        if not gain > 0.0:
            raise InputError(f"collision limit: gain must be positive, got {gain}")
        self.bodies = tuple(bodies)
        super().__init__([b.kind for b in bodies], [b.parameters for b in bodies],
                         [b.joint for b in bodies], [b.placement for b in bodies],
                         [tuple(p) for p in pairs], np.asarray(qdot_max, dtype=float),
                         influence, safety, gain)

    def pair_names(self) -> list[str]:
        """Each pair as "a - b", by the bodies' names."""
        return [f"{self.bodies[a].name} - {self.bodies[b].name}" for a, b in self.pairs]

    def obstacles(self) -> list[Body]:
        """The scene's bodies."""
        return [body for body in self.bodies if body.link is None]


def clearance(limit: CollisionLimit, robot: Robot, q: np.ndarray) -> ClearanceRecord:
    """How near the pairs of ``limit`` came along a run's configurations ``q`` (N+1, nq): per
    sample the least distance and its pair, per step the rows with a bound, replayed by the
    core from a copy of the limit that has seen no step (its rows at each step are those the
    run's step had)."""
    least, closest, active = limit.along(KinematicState(robot), q)
    return ClearanceRecord(least, closest, active, np.array(limit.pair_names(), dtype=str),
                           limit.safety, limit.influence)


def robot_bodies(robot: Robot) -> list[Body]:
    """The robot's collision geometry as bodies, a mesh as its convex hull. Raises ModelError
    for a shape the limit does not know."""
    bodies = []
    for obj in robot.geometry_model(pin.GeometryType.COLLISION).geometryObjects:
        geometry = obj.geometry
        if isinstance(geometry, coal.Sphere):
            kind, parameters = "sphere", [geometry.radius]
        elif isinstance(geometry, coal.Box):
            kind, parameters = "box", 2.0 * geometry.halfSide
        elif isinstance(geometry, coal.Capsule | coal.Cylinder):
            kind = "capsule" if isinstance(geometry, coal.Capsule) else "cylinder"
            parameters = [geometry.radius, 2.0 * geometry.halfLength]
        elif hasattr(geometry, "vertices"):  # a mesh (its vertices scaled as loaded)
            kind, parameters = "convex", np.asarray(geometry.vertices()).ravel()
        else:
            raise ModelError(f"{robot.source}: collision geometry '{obj.name}' is a "
                             f"{type(geometry).__name__}, which the collision limit does not "
                             "take (sphere, box, capsule, cylinder or mesh)")
        bodies.append(Body(obj.name, kind, np.asarray(parameters, dtype=float),
                           int(obj.parentJoint), obj.placement.homogeneous,
                           robot.model.frames[obj.parentFrame].name))
    return bodies


def _pose(position: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    """(4, 4) the pose at ``position`` [m] turned by roll, pitch, yaw [rad] (URDF's order)."""
    pose = np.eye(4)
    pose[:3, :3] = pin.rpy.rpyToMatrix(*map(float, rpy))
    pose[:3, 3] = position
    return pose


class _Obstacle(Section):
    name: Text | None = None
    """Its name in messages and in the summary; default: its type and its index."""


class _Placed(_Obstacle):
    position: Vector3 = (0.0, 0.0, 0.0)
    """Its centre in the world [m]."""
    rpy: Vector3 = (0.0, 0.0, 0.0)
    """Its orientation in the world: roll, pitch, yaw [rad] (URDF's order)."""


class SphereObstacle(_Placed):
    type: Literal["sphere"]
    """A ball."""
    radius: PositiveFloat
    """[m]"""

    def shape(self) -> tuple[str, list[float]]:
        return "sphere", [self.radius]


class BoxObstacle(_Placed):
    type: Literal["box"]
    """A box, its sides along its own axes."""
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    """Its sides along x, y, z [m]."""

    def shape(self) -> tuple[str, list[float]]:
        return "box", list(self.size)


class _Round(_Placed):
    radius: PositiveFloat
    """[m]"""
    length: PositiveFloat
    """Along its own z axis [m] (a capsule's: between its ends' centres)."""

    def shape(self) -> tuple[str, list[float]]:
        return self.type, [self.radius, self.length]


class CapsuleObstacle(_Round):
    type: Literal["capsule"]
    """A cylinder with hemispherical ends, its axis along its own z."""


class CylinderObstacle(_Round):
    type: Literal["cylinder"]
    """A cylinder, its axis along its own z."""


class MeshObstacle(_Placed):
    type: Literal["mesh"]
    """A mesh file (STL, OBJ, DAE, ... as coal reads them), kept apart as its convex hull."""
    file: Path
    """The mesh, relative to the experiment file's folder."""
    scale: tuple[PositiveFloat, PositiveFloat, PositiveFloat] = (1.0, 1.0, 1.0)
    """Its scale along its own x, y, z (a mesh in millimetres: 0.001 each)."""

    def shape(self) -> tuple[str, list[float]]:
        if not self.file.is_file():
            raise InputError(f"file: {self.file}: no such mesh file")
        try:
            mesh = coal.MeshLoader().load(str(self.file), np.asarray(self.scale, dtype=float))
        except Exception as exc:  # coal raises what its importer (assimp) reports
            raise InputError(f"file: {self.file}: not a mesh coal reads "
                             f"({first_line(exc, 'load error')})") from None
        vertices = np.asarray(mesh.vertices(), dtype=float)
        if len(vertices) < 4:
            raise InputError(f"file: {self.file}: {len(vertices)} vertices, a hull needs 4")
        return "convex", vertices.ravel().tolist()


class HalfspaceObstacle(_Obstacle):
    type: Literal["halfspace"]
    """Everything on one side of a plane: a floor, a wall."""
    normal: Vector3 = (0.0, 0.0, 1.0)
    """The plane's normal, pointing out of the solid (default: up, a floor)."""
    offset: FiniteFloat = 0.0
    """The solid is normal . x <= offset, normal made unit [m] (a floor at height h: h)."""

    @model_validator(mode="after")
    def _normal_not_zero(self) -> HalfspaceObstacle:
        if not np.linalg.norm(self.normal) > 0.0:
            raise ValueError("normal: must not be zero")
        return self

    def shape(self) -> tuple[str, list[float]]:
        n = np.asarray(self.normal, dtype=float)
        return "halfspace", [*(n / np.linalg.norm(n)), self.offset]


Obstacle = Annotated[SphereObstacle | BoxObstacle | CapsuleObstacle | CylinderObstacle
                     | MeshObstacle | HalfspaceObstacle, Field(discriminator="type")]


def obstacle_body(obstacle: Obstacle, index: int) -> Body:
    """An obstacle of the scene as a body fixed in the world."""
    kind, parameters = obstacle.shape()
    pose = (np.eye(4) if isinstance(obstacle, HalfspaceObstacle)
            else _pose(obstacle.position, obstacle.rpy))
    name = obstacle.name or f"{obstacle.type} {index}"
    return Body(name, kind, np.asarray(parameters, dtype=float), 0, pose)


def _adjacent(robot: Robot, a: Body, b: Body) -> bool:
    """Whether two robot bodies are on one joint or on a joint and its parent."""
    parents = robot.model.parents
    return a.joint == b.joint or parents[a.joint] == b.joint or parents[b.joint] == a.joint


class CollisionLimitOptions(LimitOptions):
    type: Literal["collision"]
    """The robot's collision geometry kept out of the obstacles (and out of itself with
    ``self_collision: true``), as velocity-damper rows; the qp, drift_qp and prioritized
    methods honour it."""
    influence: PositiveFloat = 0.10
    """d_i: a pair nearer than this gets a row [m]."""
    safety: NonNegativeFloat = 0.02
    """d_s: the distance a pair is kept at, below influence [m]."""
    gain: PositiveFloat = 0.5
    """xi: the speed at which a pair may close at the influence distance [m/s]."""
    obstacles: list[Obstacle] = Field(default_factory=list)
    """The scene: boxes, spheres, capsules, cylinders, meshes and half-spaces fixed in the
    world."""
    self_collision: Flag = False
    """Also keep the robot's bodies apart from one another, but for those on one joint or on
    a joint and its parent and the link pairs its SRDF disables (robot.srdf)."""
    links: list[Text] | None = None
    """The robot's collision bodies kept apart, by their geometry names; default: all of
    them."""

    def resolved(self, folder: Path) -> CollisionLimitOptions:
        """The mesh obstacles' files made absolute."""
        obstacles = [o.model_copy(update={"file": file_in(folder, o.file)})
                     if isinstance(o, MeshObstacle) else o for o in self.obstacles]
        return self.model_copy(update={"obstacles": obstacles})

    @model_validator(mode="after")
    def _safety_below_influence(self) -> CollisionLimitOptions:
        if not self.safety < self.influence:
            raise ValueError(f"safety {self.safety} must be below influence {self.influence}")
        return self

    def build(self, context: BuildContext, key: str) -> CollisionLimit:
        robot = context.robot
        try:
            bodies = robot_bodies(robot)
        except ModelError as exc:
            raise ConfigError(f"{key}: {exc}") from None
        if self.links is not None:
            names = [b.name for b in bodies]
            unknown = [name for name in self.links if name not in names]
            if unknown:
                raise ConfigError(f"{key}.links: {robot.source} has no collision body "
                                  f"'{unknown[0]}' (it has: {', '.join(names) or 'none'})")
            bodies = [b for b in bodies if b.name in self.links]
        moving = [i for i, b in enumerate(bodies) if b.joint != 0]
        if not moving:
            raise ConfigError(f"{key}: {robot.source} has no collision geometry on a moving "
                              "link (<collision> in its URDF)")
        scene = []
        for i, obstacle in enumerate(self.obstacles):
            try:
                scene.append(obstacle_body(obstacle, i))
            except InputError as exc:
                raise ConfigError(f"{key}.obstacles[{i}].{exc}") from None
        pairs = [(i, len(bodies) + k) for i in moving for k in range(len(scene))]
        if self.self_collision:
            pairs += [(i, j) for i in range(len(bodies)) for j in range(i + 1, len(bodies))
                      if (i in moving or j in moving)
                      and not _adjacent(robot, bodies[i], bodies[j])
                      and frozenset((bodies[i].link, bodies[j].link))
                      not in robot.disabled_collisions]
        if not pairs:
            raise ConfigError(f"{key}: nothing to keep apart: give obstacles, or "
                              "self_collision: true")
        if any(b.kind == "convex" for b in [*bodies, *scene]):
            context.notes.append(f"{key}: meshes are replaced by their convex hulls")
        return CollisionLimit([*bodies, *scene], pairs, robot.velocity_limit, self.influence,
                              self.safety, self.gain)
