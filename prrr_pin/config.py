"""The experiment file: a YAML schema, validated on load, every default filled in.

Checks that need the robot (lengths against nq and nv, frame names, limits) are made when the
experiment is built (:mod:`prrr_pin.experiment`); both raise :class:`ConfigError` with a
one-line message that names the file and the key path.
"""

from __future__ import annotations

import difflib
import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    field_validator,
    model_validator,
)

from .errors import PrrrPinError

Axis = Literal["x", "y", "z"]
# numbers are numbers: a string or a boolean is refused, an integer is taken as a float
FiniteFloat = Annotated[float, Strict(), Field(allow_inf_nan=False)]
PositiveFloat = Annotated[float, Strict(), Field(gt=0.0, allow_inf_nan=False)]
NonNegativeFloat = Annotated[float, Strict(), Field(ge=0.0, allow_inf_nan=False)]
Flag = Annotated[bool, Strict()]
Text = Annotated[str, Strict()]


class ConfigError(PrrrPinError, ValueError):
    """A configuration that cannot be run; the message is one line for the user."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RobotConfig(_Strict):
    urdf: Path | None = None  #: relative paths resolve against the config file's folder
    example_robot_data: Text | None = None  #: or a robot of example-robot-data, by name
    frame: Text = "ee"  #: the end-effector frame
    task_axes: list[Axis] = Field(default=["x", "z"], min_length=1, max_length=3)
    orientation: Flag = False  #: a pose task: the frame's orientation too
    locked_joints: dict[str, FiniteFloat] = {}  #: joint name -> value held [rad or m]
    #: start, one position per joint [rad or m] (an angle for a continuous joint); default:
    #: the SRDF's reference posture or the neutral configuration
    q0: list[FiniteFloat] | None = None

    @model_validator(mode="after")
    def _one_source(self) -> RobotConfig:
        if (self.urdf is None) == (self.example_robot_data is None):
            raise ValueError("give exactly one of urdf and example_robot_data")
        return self


class IKConfig(_Strict):
    method: Literal["analytic", "qp", "drift_qp"]
    metric: Literal["identity", "mass"] = "mass"
    wk: PositiveFloat = 1.0  #: weight of the kinetic term
    wp: NonNegativeFloat = 0.0  #: weight of the potential
    K: float | list[float] = 0.0  #: feedback gain [1/s], one or one per task row
    wt: PositiveFloat = 300.0  #: drift_qp's task weight
    qdot_min: list[FiniteFloat] | None = None  #: both omitted: minus/plus the URDF limits
    qdot_max: list[FiniteFloat] | None = None
    position_limits: Flag = True  #: narrow the box near the URDF's joint position limits
    limit_gain: Annotated[float, Strict(), Field(gt=0.0, le=1.0)] = 0.5
    singular_tol: PositiveFloat = 1e-4  #: analytic's damping threshold

    @field_validator("K", mode="before")
    @classmethod
    def _gains(cls, value: Any) -> Any:
        """A finite number >= 0, or a list of them; the message names the element."""
        gains = value if isinstance(value, list) else [value]
        for i, gain in enumerate(gains):
            where = f"element {i} = " if isinstance(value, list) else ""
            if isinstance(gain, bool) or not isinstance(gain, int | float):
                raise ValueError(f"{where}{gain!r}: not a number")
            if not (math.isfinite(gain) and gain >= 0.0):
                raise ValueError(f"{where}{gain!r}: a gain must be finite and >= 0")
        return value

    @model_validator(mode="after")
    def _bounds_pair(self) -> IKConfig:
        if (self.qdot_min is None) != (self.qdot_max is None):
            raise ValueError("give both qdot_min and qdot_max, or neither")
        if self.qdot_min is not None and self.qdot_max is not None:
            if len(self.qdot_min) != len(self.qdot_max):
                raise ValueError("qdot_min and qdot_max differ in length")
            pairs = zip(self.qdot_min, self.qdot_max, strict=True)
            bad = [i for i, (low, high) in enumerate(pairs) if low > high]
            if bad:
                raise ValueError(f"qdot_min above qdot_max at joint index {bad[0]}")
        return self


class _Timing(_Strict):
    dt: PositiveFloat = 1e-3  #: step [s]
    duration: PositiveFloat = 2 * math.pi  #: run length [s]
    #: pose tasks: a goal orientation (URDF roll, pitch, yaw [rad], world frame) reached in
    #: ``rotate_time``; default: the start orientation held
    goal_rpy: tuple[FiniteFloat, FiniteFloat, FiniteFloat] | None = None
    rotate_time: PositiveFloat = 2.0  #: [s]

    @property
    def n_steps(self) -> int:
        return max(1, round(self.duration / self.dt))


class PaperCircleConfig(_Timing):
    """xd_d(t) = (-cos t, -sin t) from the start point, in the plane of ``plane``."""

    type: Literal["paper_circle"]
    plane: tuple[Axis, Axis] | None = None  #: default: the first two task axes


class CircleConfig(_Timing):
    type: Literal["circle"]
    radius: PositiveFloat = 1.0  #: [m]
    omega: FiniteFloat = 1.0  #: angular speed [rad/s]
    phase: FiniteFloat = math.pi / 2  #: angle of the start point from the centre [rad]
    plane: tuple[Axis, Axis] | None = None


class LineConfig(_Timing):
    type: Literal["line"]
    goal: list[FiniteFloat]  #: the end point on the task axes [m]
    move_time: PositiveFloat  #: time to reach the goal [s]; the run may hold it after


TrajectoryConfig = Annotated[
    PaperCircleConfig | CircleConfig | LineConfig, Field(discriminator="type")
]


class ExperimentConfig(_Strict):
    name: Text | None = None
    robot: RobotConfig
    ik: IKConfig
    trajectory: TrajectoryConfig


#: the keys each section takes, for "did you mean"
_SECTIONS: dict[str, tuple[type[BaseModel], ...]] = {
    "robot": (RobotConfig,), "ik": (IKConfig,),
    "trajectory": (PaperCircleConfig, CircleConfig, LineConfig),
}
#: the trajectory types' tags, which pydantic puts in an error's key path
_TRAJECTORY_TAGS = tuple(
    tag for model in _SECTIONS["trajectory"]
    for tag in get_args(model.model_fields["type"].annotation)
)


def _key_path(loc: tuple) -> str:
    parts = [str(p) for p in loc if p not in _TRAJECTORY_TAGS]
    text = ""
    for p in parts:
        text += f"[{p}]" if p.isdigit() else (f".{p}" if text else p)
    return text or "(top level)"


def _message(error: Any) -> str:
    """One validation error as ``key.path: what is wrong (got value)``."""
    loc, kind = error["loc"], error["type"]
    if kind == "extra_forbidden":
        models = _SECTIONS.get(str(loc[0]), ()) if len(loc) > 1 else (ExperimentConfig,)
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


def load_config(path: str | Path) -> tuple[ExperimentConfig, str]:
    """Read and validate a YAML file: (config, the file's text). Raises ConfigError."""
    path = Path(path).expanduser()
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    try:
        data = yaml.load(text, Loader=_UniqueKeys)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        raise ConfigError(f"{path}: not valid YAML{where}" + (f": {problem}" if problem else "")
                          ) from None
    config = parse_config(data, str(path))
    urdf = config.robot.urdf
    if urdf is not None:  # recorded absolute: the run replays from anywhere
        urdf = urdf.expanduser()
        robot = config.robot.model_copy(update={"urdf": (path.parent / urdf).resolve()})
        config = config.model_copy(update={"robot": robot})
    return config, text


def parse_config(data: object, source: str) -> ExperimentConfig:
    """Validate a parsed experiment (a YAML file's, or a run's summary). Raises ConfigError."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping with robot, ik and trajectory")
    try:
        return ExperimentConfig.model_validate(data)
    except ValidationError as exc:
        # an unknown key first: a misspelt key also makes the key it meant missing
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
        more = len(errors) - 1
        tail = f" (and {more} more)" if more else ""
        raise ConfigError(f"{source}: {_message(errors[0])}{tail}") from None
