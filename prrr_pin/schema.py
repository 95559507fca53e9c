"""The building blocks of the experiment schema that every part's options use: strict numbers
and flags, feedback gains and the frozen no-extra-keys base model.

A part (task, objective term, limit, trajectory, method, robot source) declares its config
keys as a model built from these, next to its code; :mod:`prrr_pin.config` assembles the
schema from the parts :mod:`prrr_pin.registry` lists.
"""

from __future__ import annotations

import ast
import inspect
import math
import textwrap
from collections.abc import Iterator
from itertools import pairwise
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, Strict

Axis = Literal["x", "y", "z"]
AXES: tuple[Axis, ...] = ("x", "y", "z")


def file_in(folder: Path, path: Path) -> Path:
    """A file an experiment file in ``folder`` names, made absolute (``~`` expanded): a run's
    recorded config then replays from anywhere."""
    return (folder / path.expanduser()).resolve()


def _distinct(axes: list[Axis]) -> list[Axis]:
    if len(set(axes)) != len(axes):
        raise ValueError(f"{axes}: pick distinct axes among x, y, z")
    return axes


#: the world axes of a position task's rows: one to three, each once
TaskAxes = Annotated[list[Axis], Field(min_length=1, max_length=3), AfterValidator(_distinct)]
# numbers are numbers: a string or a boolean is refused, an integer is taken as a float
FiniteFloat = Annotated[float, Strict(), Field(allow_inf_nan=False)]
PositiveFloat = Annotated[float, Strict(), Field(gt=0.0, allow_inf_nan=False)]
NonNegativeFloat = Annotated[float, Strict(), Field(ge=0.0, allow_inf_nan=False)]
#: a task's weight against the objective: past 1e12 the tracking term W + wt J^T J holds no
#: more than 4 of a double's 16 digits of W, and the step is the rounding's
TaskWeight = Annotated[float, Strict(), Field(gt=0.0, le=1e12, allow_inf_nan=False)]
Flag = Annotated[bool, Strict()]
Text = Annotated[str, Strict()]


def _numbers(what: str, positive: bool) -> BeforeValidator:
    """A finite number (> 0 or >= 0), or a list of them, checked before pydantic's union of
    the two so that the message names the element (``what``: the noun in it)."""
    sign = "> 0" if positive else ">= 0"

    def check(value: Any) -> Any:
        items = value if isinstance(value, list) else [value]
        for i, item in enumerate(items):
            where = f"element {i} = " if isinstance(value, list) else ""
            if isinstance(item, bool) or not isinstance(item, int | float):
                raise ValueError(f"{where}{item!r}: not a number")
            if not (math.isfinite(item) and (item > 0.0 if positive else item >= 0.0)):
                raise ValueError(f"{where}{item!r}: {what} must be finite and {sign}")
        return value

    return BeforeValidator(check)


#: a feedback gain K [1/s]: one for every row, or one per row
Gain = Annotated[float | list[float], _numbers("a gain", positive=False)]
#: a positive bound, one for every joint or one per joint
PositivePerJoint = Annotated[float | list[float], _numbers("a limit", positive=True)]


class Section(BaseModel):
    """A config section: unknown keys refused, frozen once validated. The docstring under a
    key is its description in :func:`json_schema`."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _sections(cls: type[Section] = Section) -> Iterator[type[Section]]:
    for sub in cls.__subclasses__():
        yield sub
        yield from _sections(sub)


def key_docs(cls: type) -> dict[str, str]:
    """The docstrings under the keys of a section class and of its bases (read from the
    source here, not by pydantic as it builds each class: that would read every module's
    source at import)."""
    docs: dict[str, str] = {}
    for base in reversed(cls.__mro__):
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(base)))
        except (OSError, TypeError):  # a builtin, or a class made by create_model
            continue
        body = tree.body[0].body if isinstance(tree.body[0], ast.ClassDef) else []
        for key, doc in pairwise(body):
            if (isinstance(key, ast.AnnAssign) and isinstance(key.target, ast.Name)
                    and isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant)
                    and isinstance(doc.value.value, str)):
                docs[key.target.id] = inspect.cleandoc(doc.value.value)
    return docs


def json_schema(model: type[Section]) -> dict[str, Any]:
    """The JSON Schema of ``model`` (the experiment file's, for editors), each key described
    by its docstring."""
    schema = model.model_json_schema()
    classes = {cls.__name__: cls for cls in _sections()}
    for name, body in [(model.__name__, schema), *schema.get("$defs", {}).items()]:
        docs = key_docs(classes[name]) if name in classes else {}
        for key, field in body.get("properties", {}).items():
            if key in docs:
                field.setdefault("description", docs[key])
    return schema
