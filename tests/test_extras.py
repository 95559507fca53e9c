"""A part whose extra is not installed says which extra, in one line, before anything runs;
the solver core runs without any extra."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from prrr_pin import extras
from prrr_pin.app import shipped
from prrr_pin.app.cli import main


@pytest.fixture
def uninstalled(monkeypatch: pytest.MonkeyPatch):
    """Make the given modules look uninstalled to prrr_pin's checks."""

    def hide(*modules: str) -> None:
        real = importlib.util.find_spec
        monkeypatch.setattr(extras, "find_spec",
                            lambda name: None if name in modules else real(name))

    return hide


def test_every_extra_module_is_one_pyproject_installs() -> None:
    text = (Path(__file__).parents[1] / "pyproject.toml").read_text()
    for extra, modules in extras.EXTRAS.items():
        assert f"\n{extra} = [" in text
        for module in modules:  # the distribution of each is installed here
            assert importlib.util.find_spec(module) is not None


def test_a_run_without_viz_names_the_extra_and_writes_nothing(tmp_path, uninstalled,
                                                               capsys) -> None:
    uninstalled("matplotlib", "meshcat")
    out = tmp_path / "run"
    assert main(["run", "prrr:case2_energy", "--out", str(out), "--quiet"]) == 2
    assert capsys.readouterr().err == (
        "prrr-pin: error: figures and replay: matplotlib and meshcat not installed "
        "(pip install 'prrr_pin[viz]', or without: --no-plots --no-replay)\n")
    assert not out.exists()
    assert main(["run", "prrr:case2_energy", "--out", str(out), "--quiet", "--no-replay"]) == 2
    assert "figures: matplotlib not installed" in capsys.readouterr().err
    assert main(["run", "prrr:case2_energy", "--out", str(out), "--quiet", "--no-plots",
                 "--no-replay"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "config.yaml", "robot.urdf", "summary.json", "trajectory.npz"]


def test_the_other_extras_are_named_where_needed(tmp_path, uninstalled, capsys) -> None:
    uninstalled("example_robot_data", "yourdfpy", "meshcat", "distributed", "pyarrow",
                "crocoddyl")
    sweep = Path(__file__).parents[1] / "configs" / "sweeps" / "energy_weights.yaml"
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "sweep")]) == 2
    assert capsys.readouterr().err == ("prrr-pin: error: sweep: distributed and pyarrow not "
                                       "installed (pip install 'prrr_pin[sweep]')\n")
    assert not (tmp_path / "sweep").exists()
    assert main(["validate", "prrr:ur5_circle"]) == 2
    assert capsys.readouterr().err == (
        "prrr-pin: error: robot.example_robot_data 'ur5': example_robot_data not installed "
        "(pip install 'prrr_pin[robots]')\n")
    assert main(["inspect", "ur5"]) == 2
    assert "yourdfpy not installed (pip install 'prrr_pin[inspect]')" in capsys.readouterr().err
    assert main(["replay", str(tmp_path)]) == 2
    assert "replay: meshcat not installed (pip install 'prrr_pin[viz]')" in capsys.readouterr(
        ).err
    assert main(["optimal", "prrr:drift_corrected", "--out", str(tmp_path / "optimum"),
                 "--no-replay"]) == 2
    assert capsys.readouterr().err == ("prrr-pin: error: optimal: crocoddyl not installed "
                                       "(pip install 'prrr_pin[optimal]')\n")
    assert not (tmp_path / "optimum").exists()


def test_the_core_solves_with_no_optional_package_imported(tmp_path) -> None:
    code = (
        "import sys, prrr_pin\n"
        "rec, summary = prrr_pin.run_experiment('prrr:drift_corrected', sys.argv[1],"
        " plots=False, replay=False)\n"
        "print(summary['metrics']['status_counts']['FAILED'],"
        " sorted({'matplotlib', 'meshcat', 'yourdfpy', 'trimesh', 'example_robot_data'}"
        " & set(sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "run")],
                         capture_output=True, text=True, check=True).stdout
    assert out == "0 []\n"


def test_validate_loads_neither_scipy_nor_an_extra() -> None:
    """What keeps ``prrr-pin validate`` quick: scipy's solvers load on a method's first use."""
    code = ("import sys\nfrom prrr_pin.app.cli import main\n"
            "main(['validate', 'prrr:prioritized'])\n"
            "print([m for m in ('scipy.linalg', 'scipy.optimize', 'scipy.spatial', 'matplotlib',"
            " 'meshcat', 'yourdfpy') if type(sys.modules.get(m)).__name__ == 'module'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.splitlines() == ["prrr:prioritized: ok (prioritized, 4-DoF "
                                f"{shipped.prrr_urdf()}, tasks on the position of frame 'ee', "
                                f"paper_circle, 6283 steps)", "[]"]
