"""A URDF file: ``robot.urdf: PATH``, relative to the config file's folder."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..robot import Robot
from ..schema import file_in


class URDFFile:
    key = "urdf"
    value_type = Path
    description = "A URDF file, relative to the experiment file's folder."
    floating_base = True  # its root may be a free flyer (robot.floating_base)

    def load(self, value: Path, locked_joints: Mapping[str, float], floating_base: bool = False
             ) -> tuple[Robot, np.ndarray]:
        """The robot and its neutral configuration."""
        robot = Robot.from_urdf(value, locked_joints, floating_base=floating_base)
        return robot, robot.neutral()

    def claims(self, target: str) -> bool:
        return Path(target).suffix == ".urdf" or Path(target).is_file()  # a folder is a name

    def resolved(self, value: Path, folder: Path) -> Path:
        """Absolute: a run's recorded config replays from anywhere."""
        return file_in(folder, value)
