"""Robot sources: where a robot comes from, each one key of the config's ``robot`` section
(``urdf: PATH``, ``example_robot_data: NAME``) and a way for ``prrr-pin inspect`` to
recognise its targets. :mod:`prrr_pin.registry` lists them; a config gives exactly one.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..robot import Robot


class Source(Protocol):
    key: str  #: the ``robot`` section's key
    value_type: Any  #: the key's type in the schema
    description: str  #: the key's description in the schema

    def load(self, value: Any, locked_joints: Mapping[str, float]) -> tuple[Robot, np.ndarray]:
        """(the robot, its default start q). Raises ModelError."""
        ...

    def claims(self, target: str) -> bool:
        """Whether ``prrr-pin inspect TARGET`` means this source."""
        ...

    def resolved(self, value: Any, folder: Path) -> Any:
        """The value read from a config file in ``folder`` (a relative path made absolute)."""
        ...
