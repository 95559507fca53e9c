"""The compiled core, ``prrr_pin._core`` (``cpp/``, built with the package), loaded once: the
C++ parts and step loop, and the constants, statuses and solver settings they are defined with
(Python reads them from here). The pin, proxsuite and coal releases it was built against are
checked first: their shared libraries carry no version in their names, so beside other
releases the core would load and misbehave."""

from __future__ import annotations

from importlib.metadata import version
from importlib.util import find_spec
from pathlib import Path
from types import ModuleType

REINSTALL = "pip install --force-reinstall --no-deps --no-build-isolation prrr_pin"


def built_for() -> dict[str, str] | None:
    """The pin, proxsuite and coal releases the core was built against, read beside it without
    loading it (None: no core built)."""
    spec = find_spec(f"{__package__}._core")
    if spec is None or spec.origin is None:
        return None
    try:
        text = (Path(spec.origin).parent / "_core_build.txt").read_text()
    except OSError:
        return None
    return dict(line.split(" ", 1) for line in text.splitlines() if " " in line)


def mismatch(releases: dict[str, str] | None) -> str | None:
    """Why a core built for ``releases`` cannot load here (None: it can)."""
    if releases is None:
        return "prrr_pin's compiled core is not built"
    for package, release in releases.items():
        if version(package) != release:
            return (f"prrr_pin's compiled core was built against {package} {release}, and "
                    f"{package} {version(package)} is installed")
    return None


def _load() -> ModuleType:
    why = mismatch(built_for())
    if why is not None:
        raise ImportError(f"{why}: build it against the installed ones ({REINSTALL})")
    from . import _core  # type: ignore[attr-defined]

    return _core


core = _load()
