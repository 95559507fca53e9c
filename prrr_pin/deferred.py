"""Modules loaded on their first attribute access, so that importing prrr_pin (and the
``prrr-pin`` commands that solve nothing, such as ``validate``) does not pay for scipy's
import. After that first access the module is an ordinary one: a step pays nothing."""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType


def deferred(name: str) -> ModuleType:
    """The module ``name``, executed on its first attribute access (its parent packages are
    imported now)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None:
        raise ModuleNotFoundError(f"no module named {name!r}", name=name)
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
