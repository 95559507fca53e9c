"""The package's public names: each resolves, importing the package stays light, its modules'
imports form no circle, and run_experiment writes what ``prrr-pin run`` writes."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

import prrr_pin
from prrr_pin.app.cli import main


def test_every_public_name_resolves_to_what_its_module_defines() -> None:
    for name in prrr_pin.__all__[1:]:
        value = getattr(prrr_pin, name)
        assert value.__name__ == name and value.__module__.startswith("prrr_pin.")
    assert prrr_pin.__version__ and issubclass(prrr_pin.ConfigError, prrr_pin.PrrrPinError)


def test_importing_the_package_loads_no_heavy_library() -> None:
    code = ("import sys, prrr_pin; print(sorted({'pinocchio', 'matplotlib', 'meshcat', "
            "'proxsuite'} & set(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_run_experiment_writes_what_the_command_writes(tmp_path: Path) -> None:
    config = ROOT / "configs" / "line_point_to_point.yaml"
    rec, summary = prrr_pin.run_experiment(config, out_dir=tmp_path / "api")
    assert main(["run", str(config), "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    files = {p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*")}
    assert {p.relative_to(tmp_path / "api") for p in (tmp_path / "api").rglob("*")} == files
    cli_rec, cli_summary = prrr_pin.read_run(tmp_path / "cli")
    assert (rec.q == cli_rec.q).all() and summary["metrics"]["energy"] == cli_summary[
        "metrics"]["energy"]
    assert prrr_pin.run_experiment(config)[1]["metrics"]["steps"] == rec.n_steps  # no files


def test_the_command_tells_its_version(capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out == f"prrr-pin {prrr_pin.__version__}\n"


def _imports_of(path: Path, module: str) -> set[str]:
    """The package's modules that ``module`` (at ``path``) imports, anywhere in its text:
    at the top, under TYPE_CHECKING, or inside a function."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module or ""
            found.add(target)
            found.update(f"{target}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return found


def test_the_packages_imports_form_no_circle() -> None:
    """Data flows one way (docs/architecture.md): no module imports one that imports it back,
    however far round."""
    root = Path(prrr_pin.__file__).parent
    modules = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {name: sorted((_imports_of(path, name) & set(modules)) - {name})
             for name, path in modules.items()}
    on_path, done, circles = [], set(), []

    def visit(name: str) -> None:
        if name in on_path:
            circles.append([*on_path[on_path.index(name):], name])
            return
        if name in done:
            return
        on_path.append(name)
        for target in graph[name]:
            visit(target)
        on_path.pop()
        done.add(name)

    for name in sorted(graph):
        visit(name)
    assert not circles, "\n".join(" -> ".join(c) for c in circles)
