"""The built-in parts, by the config tag or key that selects them. Adding a part is its own
file plus one entry here; the schema (:mod:`prrr_pin.config`) derives its tags and keys from
these lists (docs/architecture.md)."""

from __future__ import annotations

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
