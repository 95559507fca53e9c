"""The experiment file: a YAML schema built from the registered parts, validated on load, every
default filled in.

Checks that need the robot (lengths against nq and nv, frame names, limits) are made when the
experiment is built (:mod:`prrr_pin.experiment`); both raise :class:`ConfigError` with a
one-line message that names the file and the key path.
"""

from __future__ import annotations

import copy
import difflib
import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, TypeVar, Union

import yaml
from pydantic import BaseModel, Field, ValidationError, create_model, model_validator

from . import registry
from .errors import ConfigError
from .schema import FiniteFloat, Flag, Section, TaskAxes, Text, file_in
from .step.limits import LimitOptions
from .step.limits.position import PositionLimitOptions
from .step.limits.velocity import VelocityLimitOptions
from .step.methods import MethodOptions
from .step.objective import TermOptions
from .step.objective.kinetic import KineticOptions
from .step.tasks import TaskOptions
from .step.tasks.frame_orientation import FrameOrientationOptions
from .step.tasks.frame_position import FramePositionOptions
from .step.trajectories import TrajectoryOptions

__all__ = ["ConfigError", "ExperimentConfig", "experiment_model", "load_config", "parse_config"]

SectionT = TypeVar("SectionT", bound=Section)


class RobotConfig(Section):
    """The ``robot`` section: exactly one source key (:data:`prrr_pin.registry.SOURCES`), and
    the default task: ``frame``'s position on ``task_axes``, and its orientation with
    ``orientation``."""

    frame: Text = "ee"
    """The end-effector frame."""
    task_axes: TaskAxes = Field(default=["x", "z"])
    """The world axes of the default task's position rows, distinct."""
    orientation: Flag = False
    """A pose task: the frame's orientation too."""
    floating_base: Flag = False
    """A URDF file's root link on a free flyer (a legged robot's base) rather than fixed in the
    world; example-robot-data's robots come with their own."""
    locked_joints: dict[str, FiniteFloat] = Field(default_factory=dict)
    """Joint name -> value held [rad or m]."""
    q0: list[FiniteFloat] | None = None
    """Start, one position per joint [rad or m] (an angle for a continuous joint), after a
    free-flyer base's x, y, z [m], roll, pitch, yaw [rad]; default: the source's (the SRDF's
    reference posture, or the neutral configuration)."""
    srdf: Path | None = None
    """An SRDF file whose ``disable_collisions`` pairs a self-collision limit skips, relative to
    the experiment file's folder; default: example-robot-data's own for its robots, none for a
    URDF file."""

    @model_validator(mode="after")
    def _one_source(self) -> RobotConfig:
        given = [s.key for s in registry.SOURCES if getattr(self, s.key, None) is not None]
        if len(given) != 1:
            keys = " and ".join(s.key for s in registry.SOURCES)
            raise ValueError(f"give exactly one of {keys}")
        return self

    def source(self) -> tuple[Any, Any]:
        """(the source, its value)."""
        return next((s, getattr(self, s.key)) for s in registry.SOURCES
                    if getattr(self, s.key, None) is not None)


def default_objective() -> list[TermOptions]:
    """The kinetic term of the mass metric, wk = 1: the least kinetic energy."""
    return [KineticOptions(type="kinetic")]


def default_limits() -> list[LimitOptions]:
    """The URDF's velocity limits, then its position limits (gain 0.5)."""
    return [VelocityLimitOptions(type="velocity"), PositionLimitOptions(type="position")]


class ExperimentConfig(Section):
    """An experiment file. Its parts' sections are typed here by their bases; the model that
    validates a file, :func:`experiment_model`, narrows each to the parts registered."""

    name: Text | None = None
    """A title for the run's figures and replay."""
    robot: RobotConfig
    """The robot, its start and its default task."""
    ik: MethodOptions
    """The method, by its ``method`` tag, its own keys, and the task defaults."""
    trajectory: TrajectoryOptions
    """The desired path, by its ``type``, and the run's timing."""
    tasks: list[TaskOptions] | None = Field(default=None, min_length=1)
    """The tasks, stacked in this order; default: robot.frame's position on robot.task_axes, and
    its orientation with robot.orientation."""
    objective: list[TermOptions] = Field(default_factory=default_objective, min_length=1)
    """The objective's terms, summed, each by its ``type``; default: the kinetic term of the
    mass metric."""
    limits: list[LimitOptions] = Field(default_factory=default_limits, min_length=1)
    """The limits, each by its ``type``, combined in this order (each yields to those before
    it); default: the URDF's velocity limits, then its position limits."""

    def task_list(self) -> list[tuple[str, TaskOptions]]:
        """The tasks as (key path, options): ``tasks``, or the default task of ``robot``.
        Raises ConfigError where both are given."""
        if self.tasks is not None:
            defaults = RobotConfig.model_fields
            for key in ("frame", "task_axes", "orientation"):
                if getattr(self.robot, key) != defaults[key].default:
                    raise ConfigError(f"robot.{key}: the tasks name their frames and axes; "
                                      "give them there, not here")
            return [(f"tasks[{i}]", task) for i, task in enumerate(self.tasks)]
        robot = self.robot
        tasks: list[tuple[str, TaskOptions]] = [("robot", FramePositionOptions(
            type="frame_position", frame=robot.frame, axes=robot.task_axes))]
        if robot.orientation:
            tasks.append(("robot", FrameOrientationOptions(type="frame_orientation",
                                                           frame=robot.frame)))
        return tasks


#: the experiment model of what was registered when it was built
_built: dict[tuple, type[ExperimentConfig]] = {}


def _tagged(kind: str) -> Any:
    """A field type: one of ``kind``'s parts, chosen by its tag."""
    parts, key = registry.KINDS[kind]
    return Annotated[Union[tuple(parts)], Field(discriminator=key)]  # noqa: UP007


def experiment_model() -> type[ExperimentConfig]:
    """The model that validates an experiment file, for the parts registered now: each
    section's type a choice among its kind's parts by their tags, the robot section a key per
    source. Built again only when the registry has changed."""
    key = registry.contents()
    if key not in _built:
        robot = create_model(
            "RobotConfig", __base__=RobotConfig, __module__=__name__,
            **{s.key: (s.value_type | None, Field(None, description=s.description))  # type: ignore[call-overload]
               for s in registry.SOURCES},
        )
        fields = ExperimentConfig.model_fields
        # each task's own trajectory, a choice among the trajectories registered
        own = (_tagged("trajectories") | None, None)
        tasks = [create_model(part.__name__, __base__=part, __module__=part.__module__,
                              trajectory=own) for part in registry.TASKS]
        _built.clear()
        _built[key] = create_model(  # type: ignore[call-overload]
            "ExperimentConfig", __base__=ExperimentConfig, __module__=__name__,
            robot=(robot, ...),
            ik=(_tagged("methods"), ...),
            trajectory=(_tagged("trajectories"), ...),
            tasks=(list[Annotated[Union[tuple(tasks)], Field(discriminator="type")]] | None,  # type: ignore[misc]  # noqa: UP007
                   fields["tasks"]),
            objective=(list[_tagged("objective_terms")], fields["objective"]),  # type: ignore[misc]
            limits=(list[_tagged("limits")], fields["limits"]),  # type: ignore[misc]
        )
    return _built[key]


#: each section's kind of part, for "did you mean"
_KIND_OF = {"ik": "methods", "trajectory": "trajectories", "tasks": "tasks",
            "objective": "objective_terms", "limits": "limits"}


def _section_models(loc: tuple) -> tuple[type[BaseModel], ...]:
    """The models whose keys an unknown key at ``loc`` (its section's first) could have
    meant: the part its tag chose, else every part of its section's kind."""
    if str(loc[0]) == "robot":
        return (experiment_model().model_fields["robot"].annotation,)  # type: ignore[return-value]
    if str(loc[0]) not in _KIND_OF:
        return ()
    section = "trajectory" if "trajectory" in map(str, loc[1:-1]) else str(loc[0])  # a task's
    parts, key = registry.KINDS[_KIND_OF[section]]
    chosen = [part for part in parts if registry.tag(part, key) in map(str, loc)]
    return tuple(chosen or parts)


def _key_path(loc: tuple) -> str:
    tags = {tag for kind in _KIND_OF.values() for tag in registry.tags(kind)}
    parts = [str(p) for p in loc if p not in tags]
    text = ""
    for p in parts:
        text += f"[{p}]" if p.isdigit() else (f".{p}" if text else p)
    return text or "(top level)"


def _message(error: Any, top: type[BaseModel]) -> str:
    """One validation error of a ``top`` model as ``key.path: what is wrong (got value)``."""
    loc, kind = error["loc"], error["type"]
    if kind in ("union_tag_invalid", "union_tag_not_found"):  # the key that holds the tag
        loc = (*loc, error["ctx"]["discriminator"].strip("'"))
    if kind == "extra_forbidden":
        if len(loc) == 1:
            models: tuple[type[BaseModel], ...] = (top,)
        else:
            models = _section_models(loc) if issubclass(top, ExperimentConfig) else ()
        known = {name for model in models for name in model.model_fields}
        close = difflib.get_close_matches(str(loc[-1]), sorted(known), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        return f"{_key_path(loc)}: unknown key{hint}"
    message = error["msg"].removeprefix("Value error, ")
    value = error.get("input")
    if kind != "missing" and isinstance(value, str | int | float) and f"{value!r}" not in message:
        message += f" (got {value!r})"
    return f"{_key_path(loc)}: {message}"


class _UniqueKeys(yaml.SafeLoader):
    """YAML with every key of a mapping given once (a repeated key is an error, not the last
    value silently taken), and numbers as YAML 1.2 reads them: PyYAML's YAML 1.1 takes
    ``1e-3`` and ``1.0e12`` for strings."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key '{key}' given twice", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)


_UniqueKeys.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def parse_setting(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` (``--set``): a dotted key path into the experiment file (``ik.wt``,
    ``tasks.0.weight``) and its value, read as the files are (a YAML scalar or list). Raises
    ConfigError."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or "" in key.split("."):
        raise ConfigError(f"--set {text}: expected KEY=VALUE, KEY a dotted path such as ik.wt")
    try:
        return key, yaml.load(value, Loader=_UniqueKeys)
    except yaml.YAMLError:
        raise ConfigError(f"--set {key}: {value!r} is not a YAML value") from None


def with_settings(data: Any, settings: Mapping[str, Any]) -> Any:
    """A copy of a parsed experiment file with each dotted key of ``settings`` set to its
    value (a mapping missing on the way is created; a number indexes a list). Raises
    ConfigError where a key's parent is neither. What is set is then validated as the file
    is. Only the mappings and lists on a key's way are copied: ``data`` is left as it was,
    and shares the rest with the copy."""
    own: set[int] = set()  # the containers of the copy, made here

    def owned(node: Any) -> Any:
        if not isinstance(node, dict | list) or id(node) in own:
            return node
        node = copy.copy(node)
        own.add(id(node))
        return node

    out = owned(data)
    for key, value in settings.items():
        parts = key.split(".")
        node = out
        for depth, part in enumerate(parts):
            where = ".".join(parts[:depth]) or "the file"
            last = depth == len(parts) - 1
            if isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    if node.get(part) is None:  # absent or null: a mapping opens
                        node[part] = {}
                    node[part] = node = owned(node[part])
            elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
                if last:
                    node[int(part)] = value
                else:
                    node[int(part)] = node = owned(node[int(part)])
            else:
                kind = "a list of " + str(len(node)) if isinstance(node, list) else repr(node)
                raise ConfigError(f"--set {key}: {where} is {kind}, not a mapping")
    return out


def read_yaml(path: Path) -> tuple[Any, str]:
    """(the parsed YAML, the text) of a file read as the experiment files are. Raises
    ConfigError."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    try:
        return yaml.load(text, Loader=_UniqueKeys), text
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        raise ConfigError(f"{path}: not valid YAML{where}" + (f": {problem}" if problem else "")
                          ) from None


def load_config(path: str | Path, settings: Mapping[str, Any] | None = None
                ) -> tuple[ExperimentConfig, str]:
    """Read and validate a YAML file, with ``settings`` (dotted key -> value, ``--set``)
    applied: (config, the text that reproduces it: the file's, or with settings the YAML of
    the result, headed by where it came from). Raises ConfigError."""
    path = Path(path).expanduser()
    data, text = read_yaml(path)
    return config_of(data, path, settings), config_text(data, text, path, settings)


def config_of(data: Any, path: Path, settings: Mapping[str, Any] | None = None,
              base: ExperimentConfig | None = None) -> ExperimentConfig:
    """The config of :func:`load_config`, of an experiment file ``path`` already read and
    parsed (``data``). With ``base``, the config of ``data`` without settings: the sections
    no setting is in are taken from it as they are (validated and resolved once for a sweep's
    points), the others validated; the same config as without it. Raises ConfigError."""
    if settings:
        data = with_settings(data, settings)
    touched = None
    if base is not None and type(base) is experiment_model() and isinstance(data, dict):
        touched = {key.split(".", 1)[0] for key in settings or ()}
        fields = type(base).model_fields
        data = {name: value if name in touched or name not in fields else getattr(base, name)
                for name, value in data.items()}
    config = parse_config(data, str(path))
    update: dict[str, Any] = {"robot": config.robot, "limits": config.limits}
    if touched is None or "robot" in touched:
        source, value = config.robot.source()
        resolved = {source.key: source.resolved(value, path.parent)}
        if config.robot.srdf is not None:
            resolved["srdf"] = file_in(path.parent, config.robot.srdf)
        update["robot"] = config.robot.model_copy(update=resolved)
    if touched is None or "limits" in touched:
        update["limits"] = [options.resolved(path.parent) for options in config.limits]
    return config.model_copy(update=update)


def config_text(data: Any, text: str, path: Path, settings: Mapping[str, Any] | None = None
                ) -> str:
    """The text of :func:`load_config`: the file's ``text``, or with ``settings`` the YAML of
    ``data`` with them set, headed by where it came from."""
    if not settings:
        return text
    given = " ".join(f"--set {key}={json.dumps(value)}" for key, value in settings.items())
    return f"# {path} {given}\n" + yaml.safe_dump(with_settings(data, settings), sort_keys=False)


def parse_config(data: object, source: str) -> ExperimentConfig:
    """Validate a parsed experiment (a YAML file's, or a run's summary). A key of an earlier
    spelling is refused in one line that gives today's. Raises ConfigError."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping with robot, ik and trajectory")
    ik = data.get("ik")
    if isinstance(ik, dict):
        if "backend" in ik:
            raise ConfigError(f"{source}: ik.backend: no longer a key: every run steps in the "
                              "compiled core, parts of your own included (delete it)")
        for section, keys in _MOVED.items():
            old = [key for key in keys if key in ik]
            if old:
                new = yaml.safe_dump(respelled({"ik": ik})[section], default_flow_style=True,
                                     sort_keys=False, width=10_000).strip()
                what = "objective's terms" if section == "objective" else section
                raise ConfigError(f"{source}: ik.{old[0]}: the {what} have entries of their own "
                                  f"now: write {section}: {new} (and delete ik."
                                  f"{', ik.'.join(old)})")
    return validated(experiment_model(), data, source)


#: the ``ik`` keys of the spelling before the objective's terms and the limits had entries of
#: their own, by the list they moved to; and the methods' keys it gave every method
_MOVED = {"objective": ("metric", "wk", "wp", "posture"),
          "limits": ("qdot_min", "qdot_max", "position_limits", "limit_gain", "qddot_max",
                     "torque_limits", "torque_limit_scale")}
_METHOD_KEYS = {"scaling": "qp", "singular_tol": "analytic", "backend": None}


def respelled(data: dict[str, Any]) -> dict[str, Any]:
    """An experiment (a run's summary's) of the spelling before the objective's terms and the
    limits had entries of their own, in today's, with the same meaning; one of today's is
    returned as it is."""
    ik = data.get("ik")
    if not isinstance(ik, dict) or not any(key in ik for keys in _MOVED.values()
                                           for key in keys):
        return data
    old = {key: ik[key] for keys in _MOVED.values() for key in keys if key in ik}
    terms: list[dict[str, Any]] = [{"type": "kinetic", "metric": old.get("metric", "mass"),
                                    "wk": old.get("wk", 1.0)}]
    if old.get("wp"):
        terms.append({"type": "potential", "wp": old["wp"]})
    if old.get("posture") is not None:
        terms.append({"type": "posture", **old["posture"]})
    limits: list[dict[str, Any]] = [{"type": "velocity"} | {
        key: old[key] for key in ("qdot_min", "qdot_max") if old.get(key) is not None}]
    if old.get("position_limits", True):
        limits.append({"type": "position", "gain": old.get("limit_gain", 0.5)})
    if old.get("qddot_max") is not None:
        limits.append({"type": "acceleration", "qddot_max": old["qddot_max"]})
    if old.get("torque_limits"):
        limits.append({"type": "torque", "scale": old.get("torque_limit_scale", 1.0)})
    kept = {key: value for key, value in ik.items() if key not in old
            and _METHOD_KEYS.get(key, ik.get("method")) == ik.get("method")}
    return {**data, "ik": kept, "objective": terms, "limits": limits}


def validated(model: type[SectionT], data: dict, source: str) -> SectionT:
    """``data`` as a ``model`` (a config section); the first error as one line naming its
    key, prefixed with ``source``. Raises ConfigError."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        # an unknown key first: a misspelt key also makes the key it meant missing
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
        more = len(errors) - 1
        tail = f" (and {more} more)" if more else ""
        raise ConfigError(f"{source}: {_message(errors[0], model)}{tail}") from None
