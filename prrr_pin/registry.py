"""The parts, by the config tag or key that selects them: the built-in ones, then those other
installed packages declare as entry points (their pyproject's ``[project.entry-points.
"prrr_pin.tasks"]`` and so on, one group per list below, each entry naming the options class or
the source). Adding a part to prrr_pin is its own file plus one entry here; the schema
(:mod:`prrr_pin.config`), ``prrr-pin schema`` and ``validate`` derive their tags and keys from
these lists (docs/architecture.md).

    [project.entry-points."prrr_pin.limits"]
    floor = "my_package.floor:FloorOptions"
"""

from __future__ import annotations

from importlib.metadata import entry_points
from typing import Any

from .errors import PrrrPinError, first_line
from .limits.acceleration import AccelerationLimitOptions
from .limits.position import PositionLimitOptions
from .limits.torque import TorqueLimitOptions
from .limits.velocity import VelocityLimitOptions
from .methods.analytic import Analytic, AnalyticOptions
from .methods.bounded_qp import BoundedQP, BoundedQPOptions
from .methods.drift_qp import DriftQP
from .methods.prioritized import Prioritized
from .objective.kinetic import KineticOptions
from .objective.posture import PostureOptions
from .objective.potential import PotentialOptions
from .sources.example_robot_data import ExampleRobotData
from .sources.urdf import URDFFile
from .tasks.frame_orientation import FrameOrientationOptions
from .tasks.frame_position import FramePositionOptions
from .trajectories.circle import CircleOptions, PaperCircleOptions
from .trajectories.line import LineOptions

#: ``ik.method``: the method classes, each with ``name`` and ``from_config(ik, nv, m)``
METHODS = [Analytic, BoundedQP, DriftQP, Prioritized]
#: ``tasks[i].type``: each options model builds its task
TASKS = [FramePositionOptions, FrameOrientationOptions]
#: ``trajectory.type``: each options model builds its trajectory
TRAJECTORIES = [PaperCircleOptions, CircleOptions, LineOptions]
#: ``robot.<key>``: where a robot comes from (``inspect`` asks them in this order)
SOURCES = [URDFFile(), ExampleRobotData()]

#: keys of the ``ik`` section, each a model whose own method builds its part, called on the
#: model's class (``Options.limit(ik, context)``: the ``ik`` section holds them all): objective
#: terms (``objective_term``); limits (``limit``), combined in this order, the velocity limits
#: first (inequality rows stack in this order); and the methods' own options
OBJECTIVE_TERMS = [KineticOptions, PotentialOptions, PostureOptions]
LIMITS = [VelocityLimitOptions, PositionLimitOptions, AccelerationLimitOptions,
          TorqueLimitOptions]
METHOD_OPTIONS = [AnalyticOptions, BoundedQPOptions]


#: every installed package's entry points, read once (each read walks every package's metadata)
_DECLARED = entry_points()


def installed(group: str) -> list[Any]:
    """The parts installed packages declare in entry-point group ``prrr_pin.<group>``, in
    their names' order. Raises PrrrPinError naming an entry that cannot be loaded."""
    parts = []
    for entry in sorted(_DECLARED.select(group=f"prrr_pin.{group}"), key=lambda e: e.name):
        try:
            parts.append(entry.load())
        except Exception as exc:  # any error of another package's import
            raise PrrrPinError(f"the part {entry.name} = {entry.value} (entry point group "
                               f"prrr_pin.{group}) cannot be loaded: {type(exc).__name__}: "
                               f"{first_line(exc)}") from None
    return parts


METHODS += installed("methods")
TASKS += installed("tasks")
TRAJECTORIES += installed("trajectories")
SOURCES += [source() if isinstance(source, type) else source
            for source in installed("sources")]
OBJECTIVE_TERMS += installed("objective_terms")
LIMITS += installed("limits")  # after the built-in ones: they yield to those
METHOD_OPTIONS += installed("method_options")

