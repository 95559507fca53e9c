"""``prrr-pin inspect``: a robot's joints, frames and mass as Pinocchio and yourdfpy read them,
with a warning wherever the two disagree or the file lacks what the methods need (inertias for
D(q) and g(q), velocity limits for the bounded methods, visual meshes for the replay)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import yourdfpy

from .. import registry
from ..errors import ModelError
from ..robot import JointInfo, Robot
from ..step.state import KinematicState

#: Pinocchio's joint kinds for each URDF joint type
KINDS = {
    "revolute": ("RX", "RY", "RZ", "RevoluteUnaligned"),
    "prismatic": ("PX", "PY", "PZ", "PrismaticUnaligned"),
    "continuous": ("RUBX", "RUBY", "RUBZ", "RevoluteUnboundedUnaligned"),
}


@dataclass
class Inspection:
    lines: list[str]  #: the description, for the terminal
    warnings: list[str]  #: one line each


def load(target: str) -> Robot:
    """The robot of the first source that claims ``target`` (a URDF file, or else the name of
    an example-robot-data robot). Raises ModelError."""
    source = next(s for s in registry.SOURCES if s.claims(target))
    return source.load(target, {})[0]


def inspect(target: str) -> Inspection:
    """Read ``target`` with both libraries and compare. Raises ModelError."""
    model = load(target)
    assert model.urdf is not None
    try:
        urdf = yourdfpy.URDF.load(
            str(model.urdf), load_meshes=False, build_scene_graph=False,
            build_collision_scene_graph=False,
        )
    except Exception as exc:  # yourdfpy raises whatever its XML and schema checks raise
        raise ModelError(f"{model.urdf}: yourdfpy cannot read it ({type(exc).__name__})") from None
    joints = model.joints()
    lines = [
        f"{model.source}: robot '{urdf.robot.name}', nq {model.nq}, nv {model.nv}, "
        f"total mass {model.total_mass():.3f} kg",
        f"{'joint':<24} {'kind':<18} {'lower':>9} {'upper':>9} {'velocity':>9} {'effort':>9}",
    ]
    lines += [
        f"{j.name:<24} {j.kind:<18} {j.lower:>9.4g} {j.upper:>9.4g} {j.velocity:>9.4g}"
        f" {j.effort:>9.4g}"
        for j in joints
    ]
    lines.append(model.base())
    lines.append("frames: " + ", ".join(model.frame_names()))
    warnings = (_disagreements(joints, model.total_mass(), urdf, model.floating_base)
                + _missing(model, joints, urdf))
    return Inspection(lines, warnings)


def _disagreements(
    joints: list[JointInfo], total_mass: float, urdf: yourdfpy.URDF, floating_base: bool
) -> list[str]:
    found = []
    moving = {j.name: j for j in urdf.robot.joints if j.type != "fixed"}
    if set(moving) != {j.name for j in joints}:
        only = sorted(set(moving) ^ {j.name for j in joints})
        found.append(f"the two readers list different moving joints: {', '.join(only)}")
    for info in joints:
        joint = moving.get(info.name)
        if joint is None:
            continue
        if info.kind not in KINDS.get(joint.type, ()):
            found.append(f"joint {info.name}: {joint.type} in yourdfpy, {info.kind} in Pinocchio")
        if joint.mimic is not None:
            found.append(
                f"joint {info.name} mimics {joint.mimic.joint}; Pinocchio moves it on its own: "
                "lock both (robot.locked_joints)"
            )
        limit = joint.limit
        if limit is not None and joint.type != "continuous":
            for what, theirs, ours in (
                ("lower", limit.lower, info.lower), ("upper", limit.upper, info.upper),
                ("velocity", limit.velocity, info.velocity),
            ):
                if theirs is not None and abs(theirs - ours) > 1e-9:
                    found.append(f"joint {info.name}: {what} limit {theirs} in yourdfpy, {ours}")
    in_world = set() if floating_base else _fixed_to_base(urdf)
    theirs = sum(
        link.inertial.mass
        for link in urdf.robot.links
        if link.inertial is not None and link.name not in in_world
    )  # Pinocchio counts no mass fixed to the world (a free-flyer base's moves)
    if abs(theirs - total_mass) > 1e-9 * max(1.0, theirs):
        found.append(f"total mass {theirs:.6g} kg in yourdfpy, {total_mass:.6g} kg in Pinocchio")
    return found


def _fixed_to_base(urdf: yourdfpy.URDF) -> set[str]:
    """The links that no moving joint separates from the root link."""
    children = {j.child for j in urdf.robot.joints}
    fixed, grown = {link.name for link in urdf.robot.links if link.name not in children}, True
    while grown:
        more = {j.child for j in urdf.robot.joints if j.type == "fixed" and j.parent in fixed}
        grown = not more <= fixed
        fixed |= more
    return fixed


def _missing(model: Robot, joints: list[JointInfo], urdf: yourdfpy.URDF) -> list[str]:
    found = []
    links = {link.name: link for link in urdf.robot.links}
    for joint in urdf.robot.joints:
        body = links[joint.child]
        if joint.type != "fixed" and (body.inertial is None or body.inertial.mass <= 0):
            found.append(f"link {body.name}: moved by {joint.name} but has no inertial data")
    D = KinematicState(model).update(model.neutral()).D
    if np.linalg.eigvalsh(D)[0] < 1e-9:
        found.append("D(q) is singular at the neutral configuration: the mass metric needs it")
    for info in joints:
        if info.velocity <= 0:
            found.append(
                f"joint {info.name}: no velocity limit (the bounded methods leave it unbounded "
                "unless the velocity limits entry gives qdot_min and qdot_max)"
            )
    try:
        model.visual_model()
    except ModelError as exc:
        found.append(f"no replay meshes: {exc}")
    return found
