"""The experiment file: a YAML schema, validated on load, every default filled in.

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
from typing import Annotated, Any, Literal, TypeVar, Union, get_args

import yaml
from pydantic import BaseModel, Field, ValidationError, create_model, model_validator

from .errors import ConfigError
from .registry import (
    LIMITS,
    METHOD_OPTIONS,
    METHODS,
    OBJECTIVE_TERMS,
    SOURCES,
    TASKS,
    TRAJECTORIES,
)
from .schema import FiniteFloat, Flag, Gain, Section, TaskAxes, TaskWeight, Text
from .tasks import TaskOptions
from .tasks.frame_orientation import FrameOrientationOptions
from .tasks.frame_position import FramePositionOptions

__all__ = ["ConfigError", "ExperimentConfig", "load_config", "parse_config"]

SectionT = TypeVar("SectionT", bound=Section)


class _RobotKeys(Section):
    """Exactly one source key (:data:`prrr_pin.registry.SOURCES`), and the default task:
    ``frame``'s position on ``task_axes``, and its orientation with ``orientation``."""

    frame: Text = "ee"
    """The end-effector frame."""
    task_axes: TaskAxes = Field(default=["x", "z"])
    """The world axes of the default task's position rows, distinct."""
    orientation: Flag = False
    """A pose task: the frame's orientation too."""
    locked_joints: dict[str, FiniteFloat] = Field(default_factory=dict)
    """Joint name -> value held [rad or m]."""
    q0: list[FiniteFloat] | None = None
    """Start, one position per joint [rad or m] (an angle for a continuous joint); default: the
    source's (the SRDF's reference posture, or the neutral configuration)."""

    @model_validator(mode="after")
    def _one_source(self) -> _RobotKeys:
        given = [s.key for s in SOURCES if getattr(self, s.key) is not None]
        if len(given) != 1:
            keys = " and ".join(s.key for s in SOURCES)
            raise ValueError(f"give exactly one of {keys}")
        return self

    def source(self) -> tuple[Any, Any]:
        """(the source, its value)."""
        return next((s, getattr(self, s.key)) for s in SOURCES if getattr(self, s.key) is not None)


#: the ``robot`` section: a key per source, so the schema follows the registry
RobotConfig = create_model(
    "RobotConfig", __base__=_RobotKeys, __module__=__name__,
    **{s.key: (s.value_type | None, Field(None, description=s.description))  # type: ignore[call-overload]
       for s in SOURCES},
)


class _IKKeys(Section):
    method: Literal[tuple(m.name for m in METHODS)]  # type: ignore[valid-type]
    """How each step's joint velocity is chosen (README: "Which method")."""
    K: Gain = 0.0
    """Feedback gain [1/s] of every task without its own, or one per task row."""
    wt: TaskWeight = 300.0
    """The soft methods' task weight, for tasks without their own."""

    @model_validator(mode="before")
    @classmethod
    def _no_backend(cls, data: Any) -> Any:
        if isinstance(data, dict) and "backend" in data:
            raise ValueError("backend is no longer a key: every run steps in the compiled "
                             "core, parts of your own included (delete it)")
        return data


class IKConfig(_IKKeys, *OBJECTIVE_TERMS, *LIMITS, *METHOD_OPTIONS):  # type: ignore[misc]
    """The ``ik`` section: the method, the task defaults, and the keys of every objective term,
    limit and method option in the registry."""


#: a ``tasks`` entry, by its ``type`` tag
TaskConfig = Annotated[Union[tuple(TASKS)], Field(discriminator="type")]  # noqa: UP007
#: the ``trajectory`` section, by its ``type`` tag
TrajectoryConfig = Annotated[Union[tuple(TRAJECTORIES)], Field(discriminator="type")]  # noqa: UP007


class ExperimentConfig(Section):
    name: Text | None = None
    """A title for the run's figures and replay."""
    robot: RobotConfig  # type: ignore[valid-type]
    """The robot, its start and its default task."""
    ik: IKConfig
    """The method, its objective, its limits and the task defaults."""
    trajectory: TrajectoryConfig
    """The desired path, by its ``type``, and the run's timing."""
    tasks: list[TaskConfig] | None = Field(default=None, min_length=1)
    """The tasks, stacked in this order; default: robot.frame's position on robot.task_axes, and
    its orientation with robot.orientation."""

    def task_list(self) -> list[tuple[str, TaskOptions]]:
        """The tasks as (key path, options): ``tasks``, or the default task of ``robot``.
        Raises ConfigError where both are given."""
        if self.tasks is not None:
            defaults = _RobotKeys.model_fields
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


#: the keys each section takes, for "did you mean"
_SECTIONS: dict[str, tuple[type[BaseModel], ...]] = {
    "robot": (RobotConfig,), "ik": (IKConfig,), "trajectory": tuple(TRAJECTORIES),
    "tasks": tuple(TASKS),
}
#: the tags of the sections chosen by type, which pydantic puts in an error's key path
_TAGS = tuple(
    tag for model in (*TRAJECTORIES, *TASKS)
    for tag in get_args(model.model_fields["type"].annotation)
)


def _key_path(loc: tuple) -> str:
    parts = [str(p) for p in loc if p not in _TAGS]
    text = ""
    for p in parts:
        text += f"[{p}]" if p.isdigit() else (f".{p}" if text else p)
    return text or "(top level)"


def _message(error: Any, top: type[BaseModel]) -> str:
    """One validation error of a ``top`` model as ``key.path: what is wrong (got value)``."""
    loc, kind = error["loc"], error["type"]
    if kind == "extra_forbidden":
        if len(loc) == 1:
            models: tuple[type[BaseModel], ...] = (top,)
        else:
            models = _SECTIONS.get(str(loc[0]), ()) if top is ExperimentConfig else ()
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
    is."""
    out = copy.deepcopy(data)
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
                    node = node[part]
            elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
                if last:
                    node[int(part)] = value
                else:
                    node = node[int(part)]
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
    if settings:
        data = with_settings(data, settings)
        given = " ".join(f"--set {key}={json.dumps(value)}" for key, value in settings.items())
        text = f"# {path} {given}\n" + yaml.safe_dump(data, sort_keys=False)
    config = parse_config(data, str(path))
    source, value = config.robot.source()
    robot = config.robot.model_copy(update={source.key: source.resolved(value, path.parent)})
    return config.model_copy(update={"robot": robot}), text


def parse_config(data: object, source: str) -> ExperimentConfig:
    """Validate a parsed experiment (a YAML file's, or a run's summary). Raises ConfigError."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping with robot, ik and trajectory")
    return validated(ExperimentConfig, data, source)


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
