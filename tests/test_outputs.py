"""A run folder is portable: it records the versions it ran with, names its joints and step
statuses, and replays after it is moved (its own copy of the URDF) or when it was built in
Python."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest
import yaml

import prrr_pin
from prrr_pin.app import results, shipped
from prrr_pin.app.cli import main
from prrr_pin.app.outputs import recorded, run_experiment
from prrr_pin.app.replay import write_html
from prrr_pin.app.results import ResultsError, read_run
from prrr_pin.config import parse_config
from prrr_pin.errors import ModelError
from prrr_pin.step.problem import Status

SHORT = {"duration": 0.2}


def short_config(folder: Path, name: str = "drift_corrected") -> Path:
    """A shipped file and the URDF copied into ``folder`` (configs/, urdf/), made short."""
    shipped.init(folder)
    path = folder / "configs" / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    data["trajectory"].update(SHORT)
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_run_records_versions_joint_and_status_names(tmp_path: Path) -> None:
    config = short_config(tmp_path / "mine")
    prrr_pin.run_experiment(config, tmp_path / "run", plots=False, replay=False)
    summary = read_run(tmp_path / "run")[1]
    assert summary["versions"] == {
        "prrr_pin": prrr_pin.__version__, "pin": version("pin"),
        "proxsuite": version("proxsuite"), "numpy": np.__version__, "scipy": version("scipy")}
    with np.load(tmp_path / "run" / "trajectory.npz") as data:  # no pickle needed
        assert list(data["joint_names"]) == summary["joint_names"] == ["q0", "q1", "q2", "q3"]
        names = data["status_names"]
        assert all(names[s.value] == s.name for s in Status)
        assert set(names[data["status"]]) <= {"SOLVED", "SCALED"}
    assert (tmp_path / "run" / "robot.urdf").read_bytes() == (
        tmp_path / "mine" / "urdf" / "prrr.urdf").read_bytes()


def test_a_moved_run_replays_from_its_copy_of_the_urdf(tmp_path: Path) -> None:
    config = short_config(tmp_path / "mine")
    prrr_pin.run_experiment(config, tmp_path / "run", plots=False, replay=False)
    assert recorded(tmp_path / "run").robot.urdf == tmp_path / "mine" / "urdf" / "prrr.urdf"
    shutil.move(tmp_path / "run", tmp_path / "sent")
    shutil.rmtree(tmp_path / "mine")  # the colleague's machine has no such file
    run = recorded(tmp_path / "sent")
    assert run.robot.urdf == (tmp_path / "sent" / "robot.urdf").resolve()
    assert run.label == "sent" and run.recording.n_steps == 200
    assert write_html(tmp_path / "replay.html", [run], "moved") > 0


def test_a_changed_urdf_does_not_change_the_replayed_robot(tmp_path: Path) -> None:
    config = short_config(tmp_path / "mine")
    prrr_pin.run_experiment(config, tmp_path / "run", plots=False, replay=False)
    urdf = tmp_path / "mine" / "urdf" / "prrr.urdf"
    urdf.write_text(urdf.read_text().replace('size="0.3 0.2 0.1"', 'size="3 2 1"'))
    assert recorded(tmp_path / "run").robot.urdf == (tmp_path / "run" / "robot.urdf").resolve()


def test_a_run_built_in_python_replays_like_a_cli_run(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    shipped.init(tmp_path / "mine")
    data = yaml.safe_load(shipped.config_path("prrr:case2_energy").read_text())
    data["robot"]["urdf"] = "mine/urdf/prrr.urdf"  # relative to the script's folder
    data["trajectory"].update(SHORT)
    config = parse_config(data, "script")
    rec, _ = prrr_pin.run_experiment(config, tmp_path / "run", replay=False)
    monkeypatch.chdir(tmp_path / "mine")  # elsewhere: the relative path names nothing
    run = recorded(tmp_path / "run")
    assert (run.recording.q == rec.q).all()
    assert run.robot.urdf == (tmp_path / "run" / "robot.urdf").resolve()


def test_meshes_left_behind_are_reported_in_one_line(tmp_path: Path) -> None:
    robot = tmp_path / "robot"
    (robot / "meshes").mkdir(parents=True)
    shutil.copy(Path(__file__).parent / "data" / "cube.stl", robot / "meshes" / "cube.stl")
    text = shipped.prrr_urdf().read_text().replace(
        '<box size="0.3 0.2 0.1"/>', '<mesh filename="meshes/cube.stl"/>', 1)
    (robot / "arm.urdf").write_text(text)
    data = yaml.safe_load(shipped.config_path("prrr:drift_corrected").read_text())
    data["robot"]["urdf"] = str(robot / "arm.urdf")
    data["trajectory"].update(SHORT)
    prrr_pin.run_experiment(parse_config(data, "test"), tmp_path / "run", plots=False)
    assert recorded(tmp_path / "run").robot.visual_model().ngeoms == 6
    shutil.rmtree(robot)
    run = recorded(tmp_path / "run")  # the arrays and the kinematics still read
    with pytest.raises(ModelError) as error:
        run.robot.visual_model()
    message = str(error.value)
    assert "\n" not in message and message.startswith(str(tmp_path / "run" / "robot.urdf"))


@contextmanager
def mounted(folder: Path, *options: str) -> Iterator[Path]:
    """``folder`` as the mount point of a fresh tmpfs (root only; skipped elsewhere)."""
    folder.mkdir(parents=True, exist_ok=True)
    mount = shutil.which("mount")
    done = mount and os.geteuid() == 0 and subprocess.run(
        [mount, "-t", "tmpfs", "-o", ",".join(("size=64m", *options)), "tmpfs", str(folder)],
        capture_output=True).returncode == 0
    if not done:
        pytest.skip("mounting a tmpfs needs root and mount(8)")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def test_a_mount_point_takes_the_results_in_place(tmp_path: Path, capsys, monkeypatch) -> None:
    """A mount point (an empty volume) cannot be renamed: the run is written into it, file
    by file, and says so; a rerun replaces its files, and an interrupted rerun leaves the
    complete run and goes beside it."""
    config = short_config(tmp_path / "mine")
    with mounted(tmp_path / "volume") as volume:
        assert main(["run", str(config), "--out", str(volume), "--no-replay"]) == 0
        err = capsys.readouterr().err
        assert "cannot be swapped whole (a mount point" in err
        first = read_run(volume)[0]
        assert not first.interrupted and (volume / "plots" / "path.png").is_file()
        assert sorted(p.name for p in volume.iterdir()) == [
            "config.yaml", "plots", "robot.urdf", "summary.json", "trajectory.npz"]
        assert main(["run", str(config), "--out", str(volume), "--quiet", "--no-plots",
                     "--no-replay"]) == 0
        assert not (volume / "plots").exists()  # the rerun's own files, nothing of the first

        def interrupted(*_args: object) -> None:
            raise KeyboardInterrupt

        monkeypatch.setattr("prrr_pin.experiment.account", interrupted)
        assert main(["run", str(config), "--out", str(volume), "--quiet", "--no-replay"]) == 130
        assert "holds a complete run, kept" in capsys.readouterr().err
        assert not read_run(volume)[0].interrupted
        assert read_run(tmp_path / "volume-interrupted")[0].interrupted


def test_a_read_only_mount_point_is_refused_before_the_run(tmp_path: Path, capsys) -> None:
    config = short_config(tmp_path / "mine")
    with mounted(tmp_path / "volume", "ro") as volume:
        assert main(["run", str(config), "--out", str(volume), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert err == (f"prrr-pin: error: {volume}: cannot write results here (Read-only file "
                       "system)\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "volume"]


def test_arrays_that_cannot_be_written_leave_nothing(tmp_path: Path, monkeypatch) -> None:
    """The arrays are written in a thread while the figures are drawn: a full disk there is
    the run's error, naming the file, and nothing of the run is left (no folder without its
    arrays, no summary)."""
    def full(f, arrays) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(results, "save_npz", full)
    out = tmp_path / "run"
    with pytest.raises(ResultsError, match=r"trajectory\.npz: cannot write \(No space left"):
        run_experiment("prrr:drift_corrected", out, settings={"trajectory.duration": 0.2})
    assert not out.exists() and list(tmp_path.iterdir()) == []  # nothing left behind
