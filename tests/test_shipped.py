"""The shipped experiment files: named prrr:NAME from any folder, listed, and copied by init
into a folder whose copies run as they are."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ROOT

from prrr_pin.app import shipped
from prrr_pin.app.cli import main
from prrr_pin.config import ConfigError


def test_the_shipped_files_are_the_checkouts() -> None:
    assert shipped.names() == sorted(p.stem for p in (ROOT / "configs").glob("*.yaml"))
    assert shipped.prrr_urdf().read_bytes() == (ROOT / "urdf" / "prrr.urdf").read_bytes()
    assert shipped.config_path("prrr:drift_corrected").read_bytes() == (
        ROOT / "configs" / "drift_corrected.yaml").read_bytes()
    assert shipped.config_path("~/x.yaml") == Path.home() / "x.yaml"


def test_an_unknown_name_lists_the_shipped_ones(tmp_path, monkeypatch, capsys) -> None:
    with pytest.raises(ConfigError, match=r"prrr:nope: no shipped experiment .*drift_corrected"):
        shipped.config_path("prrr:nope")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "prrr:nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "prrr-pin examples" in err
    assert list(tmp_path.iterdir()) == []


def test_examples_lists_every_name_with_its_title(capsys) -> None:
    assert main(["examples"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == [f"prrr:{n}" for n in shipped.names()]
    assert "Drift-corrected QP (K = 10, wt = 300)" in lines[shipped.names().index(
        "drift_corrected")]


def test_a_shipped_name_runs_from_any_folder(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "prrr:case2_energy"]) == 0
    assert capsys.readouterr().out.startswith("prrr:case2_energy: ok (analytic, 4-DoF")


def test_init_copies_files_that_run_and_never_overwrites(tmp_path, capsys) -> None:
    target = tmp_path / "mine"
    assert main(["init", str(target)]) == 0
    assert sorted(p.name for p in (target / "configs").glob("*.yaml")) == [
        f"{n}.yaml" for n in shipped.names()]
    assert (target / "configs" / "sweeps" / "energy_weights.yaml").is_file()
    assert (target / "urdf" / "prrr.urdf").read_bytes() == shipped.prrr_urdf().read_bytes()
    for name in shipped.names():
        assert main(["validate", str(target / "configs" / f"{name}.yaml")]) == 0
    out = capsys.readouterr().out
    assert str(target / "urdf" / "prrr.urdf") in out  # the copies use the copied URDF
    edited = target / "configs" / "case2_energy.yaml"
    edited.write_text(edited.read_text() + "\n# mine\n")
    assert main(["init", str(target)]) == 2
    assert "exists already" in capsys.readouterr().err
    assert edited.read_text().endswith("# mine\n")


def test_init_into_a_file_is_refused(tmp_path, capsys) -> None:
    (tmp_path / "f").write_text("x")
    assert main(["init", str(tmp_path / "f")]) == 2
    err = capsys.readouterr().err
    assert err == f"prrr-pin: error: {tmp_path / 'f'}: is a file, not a folder\n"
