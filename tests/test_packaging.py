"""What the wheel holds: every package of prrr_pin, the shipped experiment files and URDF, the
type marker; the package-data globs miss no shipped file."""

from __future__ import annotations

import sys
from pathlib import Path

from conftest import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # the oldest Python declared
    import tomli as tomllib

SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_is_listed() -> None:
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in (ROOT / "prrr_pin").rglob("__init__.py")}
    mapped = set(SETUPTOOLS["package-dir"])
    assert set(SETUPTOOLS["packages"]) == found | mapped
    for package, folder in SETUPTOOLS["package-dir"].items():
        assert (ROOT / folder / "__init__.py").is_file(), package


def test_every_shipped_file_is_package_data() -> None:
    data = SETUPTOOLS["package-data"]
    for package, folder in SETUPTOOLS["package-dir"].items():
        files = {p for p in (ROOT / folder).rglob("*")
                 if p.is_file() and p.name != "__init__.py" and "__pycache__" not in p.parts}
        covered = {p for glob in data[package] for p in (ROOT / folder).glob(glob)}
        assert files and files == covered, package
    assert data["prrr_pin"] == ["py.typed"] and (ROOT / "prrr_pin" / "py.typed").is_file()
    assert Path(ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
