"""The wheel's pin, proxsuite and coal requirements (a scikit-build-core dynamic-metadata
provider): exactly the releases of the build environment, whose headers and libraries the core
is compiled and linked against. Their shared libraries carry no version in their names, so a
core beside other releases would load and misbehave; pip keeps them together instead."""

from __future__ import annotations

from collections.abc import Mapping
from importlib.metadata import version
from typing import Any

LINKED = ("pin", "proxsuite", "coal")


def dynamic_metadata(settings: Mapping[str, Any], project: Mapping[str, Any]) -> dict[str, Any]:
    return {"dependencies": [f"{name}=={version(name)}" for name in LINKED]}


def dynamic_wheel(settings: Mapping[str, Any]) -> dict[str, bool]:
    """A wheel built from the sdist elsewhere may find other releases."""
    return {"dependencies": True}
