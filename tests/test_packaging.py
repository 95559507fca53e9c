"""What the wheel holds: the package, the shipped experiment files and URDF beside it, the
type marker and the license (scikit-build-core copies each mapped folder whole; CMake adds
the compiled core)."""

from __future__ import annotations

import ast
import sys
from importlib.metadata import version
from pathlib import Path

from conftest import ROOT
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

if sys.version_info >= (3, 11):
    import tomllib
else:  # the oldest Python declared
    import tomli as tomllib

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
LINKED = ("pin", "proxsuite", "coal")  # the core's headers and libraries


def test_the_package_and_its_data_are_mapped() -> None:
    packages = PYPROJECT["tool"]["scikit-build"]["wheel"]["packages"]
    assert packages == {"prrr_pin": "prrr_pin", "prrr_pin/configs": "configs",
                        "prrr_pin/urdf": "urdf"}
    assert (ROOT / "configs" / "drift_corrected.yaml").is_file()
    assert (ROOT / "urdf" / "prrr.urdf").is_file()
    assert (ROOT / "prrr_pin" / "py.typed").is_file()
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")


def test_every_build_requirement_is_pinned_within_its_range() -> None:
    """requirements/build.txt pins what [build-system] requires, but pin and proxsuite: those
    come from the Python's lock file, the releases the core is built against."""
    pinned = {}
    for line in (ROOT / "requirements" / "build.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            requirement = Requirement(line)
            pinned[canonicalize_name(requirement.name)] = requirement.specifier
    for text in PYPROJECT["build-system"]["requires"]:
        wanted = Requirement(text)
        name = canonicalize_name(wanted.name)
        if name in LINKED:
            assert not pinned[name], f"{name}: the lock file's, not build.txt's"
            continue
        (version,) = [spec.version for spec in pinned[name] if spec.operator == "=="]
        assert wanted.specifier.contains(version), (name, version)


def test_the_core_is_built_against_the_installed_pin_and_proxsuite() -> None:
    """The core loads beside the releases it links (on the oldest Python, pin 4.0.0), and a
    wheel requires exactly those (the build's dynamic metadata)."""
    from prrr_pin import native

    installed = {name: version(name) for name in LINKED}
    assert native.built_for() == installed
    sys.path.insert(0, str(ROOT / "cpp"))
    try:
        import built_against
    finally:
        sys.path.remove(str(ROOT / "cpp"))
    assert built_against.dynamic_metadata({}, PYPROJECT["project"]) == {
        "dependencies": [f"{name}=={release}" for name, release in installed.items()]}
    assert "dependencies" in PYPROJECT["project"]["dynamic"]


def test_the_package_path_is_the_package() -> None:
    """An editable install maps configs/ and urdf/ into the package; the checkout's root must
    not become a folder of it (prrr_pin.tests, prrr_pin.prrr_pin, every class twice)."""
    import pkgutil

    import prrr_pin

    assert all(not (Path(p) / "pyproject.toml").exists() for p in prrr_pin.__path__)
    names = {m.name for m in pkgutil.walk_packages(prrr_pin.__path__, "prrr_pin.")}
    assert "prrr_pin.errors" in names and "prrr_pin.app.sweep" in names
    assert not {n for n in names if n.split(".")[1] in {"prrr_pin", "tests", "scripts"}}


def test_the_core_has_type_stubs() -> None:
    """nanobind's stub generator writes the core's signatures beside it at build time, so
    py.typed holds for the bound classes too: every class the core binds is in the stub."""
    from prrr_pin import native

    stub = Path(native.core.__file__).with_name("_core.pyi")
    classes = {node.name for node in ast.parse(stub.read_text()).body
               if isinstance(node, ast.ClassDef)}
    bound = {name for name, value in vars(native.core).items() if isinstance(value, type)}
    assert bound and bound <= classes
    assert {"StepProblem", "DriftQP", "FramePosition", "KinematicState", "Pipeline"} <= classes
