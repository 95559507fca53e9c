"""A robot shipped by example-robot-data: ``robot.example_robot_data: NAME`` ("ur5", "panda",
"solo12", "talos", ...), started at its SRDF's reference posture, on a free-flyer base where
its loader gives it one (the legged robots)."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import ModelError, first_line
from ..extras import require
from ..robot import Robot, refuse_unhandled_joints
from ..schema import Text


@functools.cache
def _shipped(name: str) -> tuple[pin.Model, np.ndarray, str, str]:
    """(model, SRDF reference posture, URDF path, SRDF path) of a robot the package ships, read
    once per process: its loader also builds every geometry, 0.4 s for the UR5, and a sweep
    checks each point's robot. Raises ModelError."""
    import example_robot_data  # the loaders package; slow to import, so only when asked

    if getattr(example_robot_data.ROBOTS.get(name), "sdf_filename", ""):
        raise ModelError(f"example_robot_data '{name}': an SDF model, and pin {pin.__version__} "
                         "reads URDF only (built without SDFormat)")
    try:
        loaded, q_reference, urdf, srdf = example_robot_data.load_full(name)
    except ValueError as exc:  # an unknown name: the message lists the known ones
        raise ModelError(f"example_robot_data: {exc}") from None
    except Exception as exc:  # the loaders raise what their files and parsers raise
        raise ModelError(f"example_robot_data '{name}': its loader failed "
                         f"({first_line(exc)})") from None
    q_reference.flags.writeable = False  # shared by every caller
    return loaded.model, q_reference, urdf, srdf


class ExampleRobotData:
    key = "example_robot_data"
    value_type = Text
    description = "A robot of example-robot-data by its name (ur5, panda, ...)."

    def load(self, value: str, locked_joints: Mapping[str, float]) -> tuple[Robot, np.ndarray]:
        """The robot, its SRDF's disabled collision pairs taken, and its reference posture
        (without the locked joints)."""
        require("robots", [(f"robot.example_robot_data '{value}'", "example_robot_data", "")])
        model, q_reference, urdf, srdf = _shipped(value)
        source = f"example_robot_data '{value}'"
        refuse_unhandled_joints(model, source)
        # its URDF alone reads as fixed-base: the loader's model says where the root is free
        floating = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
        robot = Robot.from_urdf(urdf, locked_joints, q_reference, source, floating)
        if srdf:  # some robots share their family's SRDF, which names links they lack
            robot.use_srdf(Path(srdf).resolve(), strict=False)
        return robot, robot.reduce(q_reference)

    def claims(self, target: str) -> bool:
        return True  # a name: asked last

    def resolved(self, value: str, folder: Path) -> str:
        return value
