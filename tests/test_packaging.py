"""What the wheel holds: the package, the shipped experiment files and URDF beside it, the
type marker and the license (scikit-build-core copies each mapped folder whole; CMake adds
the compiled core)."""

from __future__ import annotations

import sys
from pathlib import Path

from conftest import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # the oldest Python declared
    import tomli as tomllib

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_package_and_its_data_are_mapped() -> None:
    packages = PYPROJECT["tool"]["scikit-build"]["wheel"]["packages"]
    assert packages == {"prrr_pin": "prrr_pin", "prrr_pin/configs": "configs",
                        "prrr_pin/urdf": "urdf"}
    assert (ROOT / "configs" / "drift_corrected.yaml").is_file()
    assert (ROOT / "urdf" / "prrr.urdf").is_file()
    assert (ROOT / "prrr_pin" / "py.typed").is_file()
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")


def test_the_core_is_built_against_the_pinned_pin_and_proxsuite() -> None:
    requires = PYPROJECT["build-system"]["requires"]
    assert "pin==4.1.0" in requires and "proxsuite==0.8.0" in requires


def test_the_package_path_is_the_package() -> None:
    """An editable install maps configs/ and urdf/ into the package; the checkout's root must
    not become a folder of it (prrr_pin.tests, prrr_pin.prrr_pin, every class twice)."""
    import pkgutil

    import prrr_pin

    assert all(not (Path(p) / "pyproject.toml").exists() for p in prrr_pin.__path__)
    names = {m.name for m in pkgutil.walk_packages(prrr_pin.__path__, "prrr_pin.")}
    assert "prrr_pin.errors" in names and "prrr_pin.sweep" in names
    assert not {n for n in names if n.split(".")[1] in {"prrr_pin", "tests", "scripts"}}
