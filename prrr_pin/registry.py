"""The parts, by the config tag or key that selects them: the built-in ones, those other
installed packages declare as entry points, and those a script registers with
:func:`register`. The schema (:mod:`prrr_pin.config`), ``prrr-pin schema`` and ``validate``
derive their tags and keys from these lists each time they read a config, so a part
registered later is known from then on (docs/architecture.md).

An installed package declares its parts in its pyproject, one group per kind (:data:`KINDS`),
each entry naming the options class (or the source)::

    [project.entry-points."prrr_pin.limits"]
    floor = "my_package.floor:FloorOptions"
"""

from __future__ import annotations

from importlib.metadata import entry_points
from typing import Any, get_args

from .errors import PrrrPinError, first_line
from .sources.example_robot_data import ExampleRobotData
from .sources.urdf import URDFFile
from .step.limits.acceleration import AccelerationLimitOptions
from .step.limits.base_velocity import BaseVelocityLimitOptions
from .step.limits.collision import CollisionLimitOptions
from .step.limits.contact import ContactLimitOptions
from .step.limits.position import PositionLimitOptions
from .step.limits.torque import TorqueLimitOptions
from .step.limits.velocity import VelocityLimitOptions
from .step.methods.analytic import AnalyticOptions
from .step.methods.bounded_qp import BoundedQPOptions
from .step.methods.drift_qp import DriftQPOptions
from .step.methods.preview import PreviewOptions
from .step.methods.prioritized import PrioritizedOptions
from .step.objective.kinetic import KineticOptions
from .step.objective.losses import LossesOptions
from .step.objective.posture import PostureOptions
from .step.objective.potential import PotentialOptions
from .step.tasks.center_of_mass import CenterOfMassOptions
from .step.tasks.frame_orientation import FrameOrientationOptions
from .step.tasks.frame_position import FramePositionOptions
from .step.trajectories.circle import CircleOptions, PaperCircleOptions
from .step.trajectories.line import LineOptions
from .step.trajectories.sine import SineOptions

#: ``ik.method``: each options model (its ``method`` tag) builds its method
METHODS: list[Any] = [AnalyticOptions, BoundedQPOptions, DriftQPOptions, PrioritizedOptions,
                      PreviewOptions]
#: ``tasks[i].type``: each options model builds its task
TASKS: list[Any] = [FramePositionOptions, FrameOrientationOptions, CenterOfMassOptions]
#: ``objective[i].type``: each options model builds its objective term
OBJECTIVE_TERMS: list[Any] = [KineticOptions, PotentialOptions, PostureOptions, LossesOptions]
#: ``limits[i].type``: each options model builds its limit
LIMITS: list[Any] = [VelocityLimitOptions, PositionLimitOptions, AccelerationLimitOptions,
                     TorqueLimitOptions, CollisionLimitOptions, ContactLimitOptions,
                     BaseVelocityLimitOptions]
#: ``trajectory.type``: each options model builds its trajectory
TRAJECTORIES: list[Any] = [PaperCircleOptions, CircleOptions, LineOptions, SineOptions]
#: ``robot.<key>``: where a robot comes from (``inspect`` asks them in this order)
SOURCES: list[Any] = [URDFFile(), ExampleRobotData()]

#: the kinds of part, by their entry-point group (``prrr_pin.<kind>``), and the key that
#: carries each one's tag
KINDS: dict[str, tuple[list[Any], str]] = {
    "methods": (METHODS, "method"), "tasks": (TASKS, "type"),
    "objective_terms": (OBJECTIVE_TERMS, "type"), "limits": (LIMITS, "type"),
    "trajectories": (TRAJECTORIES, "type"), "sources": (SOURCES, "key"),
}


def tag(part: Any, key: str) -> str:
    """The tag that selects ``part``: its ``key`` field's one literal (a source: its key)."""
    if key == "key":
        return part.key
    field = part.model_fields.get(key)
    tags = get_args(field.annotation) if field is not None else ()
    if len(tags) != 1 or not isinstance(tags[0], str):
        raise PrrrPinError(f"{part.__name__}: its {key} must be one Literal string, the tag "
                           "that selects it in an experiment file")
    return tags[0]


def tags(kind: str) -> list[str]:
    """The tags of the parts of ``kind`` registered now."""
    parts, key = KINDS[kind]
    return [tag(part, key) for part in parts]


def register(kind: str, part: Any) -> None:
    """Add ``part`` (an options class; for ``sources`` a source) to the parts of ``kind``
    (a key of :data:`KINDS`); the schema knows it from the next config read. Raises
    PrrrPinError for an unknown kind or a tag already taken."""
    if kind not in KINDS:
        raise PrrrPinError(f"register: no kind of part '{kind}' (kinds: {', '.join(KINDS)})")
    parts, key = KINDS[kind]
    new = tag(part, key)
    if new in tags(kind):
        raise PrrrPinError(f"register: {kind} already has a part '{new}'")
    parts.append(part)


def contents() -> tuple[tuple[Any, ...], ...]:
    """What is registered now, comparable with what was (the schema is rebuilt on change)."""
    return tuple(tuple(parts) for parts, _ in KINDS.values())


def _installed(kind: str, declared: Any) -> None:
    """Register the parts installed packages declare (``declared``, every package's entry
    points) in group ``prrr_pin.<kind>``, in their names' order. Raises PrrrPinError naming an
    entry that cannot be loaded."""
    group = f"prrr_pin.{kind}"
    for entry in sorted(declared.select(group=group), key=lambda e: e.name):
        try:
            part = entry.load()
        except Exception as exc:  # any error of another package's import
            raise PrrrPinError(f"the part {entry.name} = {entry.value} (entry point group "
                               f"{group}) cannot be loaded: {type(exc).__name__}: "
                               f"{first_line(exc)}") from None
        register(kind, part() if kind == "sources" and isinstance(part, type) else part)


_declared = entry_points()  # read once: each read walks every installed package's metadata
for _kind in KINDS:
    _installed(_kind, _declared)
