"""The package's public names: each resolves, importing the package stays light, and
run_experiment writes what ``prrr-pin run`` writes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

import prrr_pin
from prrr_pin.cli import main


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
