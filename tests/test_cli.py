"""The prrr-pin command end to end: shipped configs run, bad input exits 2 with one line and
writes nothing, results round-trip, SIGINT keeps partial results, recorded runs replay live."""

from __future__ import annotations

import argparse
import csv
import gc
import json
import select
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from subprocess import Popen

import matplotlib.figure
import numpy as np
import pytest
import yaml
from conftest import (
    ROOT,
    changed_pixels,
    listening_addresses,
    meshcat_command,
    paper_fk,
    screenshot,
)

from prrr_pin.app.cli import main, parser
from prrr_pin.app.results import read_run
from prrr_pin.config import ConfigError, parse_config
from prrr_pin.experiment import build
from prrr_pin.robot import Robot
from prrr_pin.schema import AXES

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))


def short_copy(config: Path, folder: Path, duration: float = 0.3, **sections) -> Path:
    """The config with a short duration (and sections replaced), urdf path made absolute."""
    data = yaml.safe_load(config.read_text())
    if "urdf" in data["robot"]:
        data["robot"]["urdf"] = str((config.parent / data["robot"]["urdf"]).resolve())
    data["trajectory"]["duration"] = duration
    data.update(sections)
    target = folder / config.name
    target.write_text(yaml.safe_dump(data))
    return target


def test_every_shipped_config_validates() -> None:
    assert len(CONFIGS) >= 6
    for config in CONFIGS:
        assert main(["validate", str(config)]) == 0


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_every_shipped_config_runs_and_round_trips(config: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["run", str(short_copy(config, tmp_path)), "--out", str(out), "--quiet"]) == 0
    rec, summary = read_run(out)
    n = round(0.3 / summary["config"]["trajectory"]["dt"])
    nv = len(summary["joint_names"])  # a name per velocity row
    nq = nv + 1 if "base_x" in summary["joint_names"] else nv  # 1-DoF joints, or a free flyer
    p = len(summary["task_axes"])
    assert rec.t.shape == (n + 1,) and rec.q.shape == (n + 1, nq) and rec.qdot.shape == (n, nv)
    assert rec.x.shape == rec.x_des.shape == rec.xdot_des.shape == (n + 1, p)
    assert rec.status.shape == (n,)
    tasks = summary["config"]["tasks"] or []
    pose = summary["config"]["robot"]["orientation"] or any(
        task["type"] == "frame_orientation" for task in tasks)
    assert rec.orientation_error.shape == (n + 1, 3 if pose else 0)
    # each task's block, read back from summary.json, in the config's order: a point on its
    # axes (the first one's the path's), or an angle; the blocks side by side in task_error
    listed = tasks or [{"type": "frame_position", "axes": summary["task_axes"]},
                       *[{"type": "frame_orientation"}] * pose]
    rows, expected = 0, []
    for task in listed:
        axes = [] if task["type"] == "frame_orientation" else task["axes"]
        width = len(axes) or 3
        expected.append(("m" if axes else "rad", axes, slice(rows, rows + width)))
        rows += width
    assert [(view.unit, [AXES[i] for i in view.axes], rows) for view, rows in rec.tasks] == \
        expected
    assert rec.task_error.shape == (n + 1, rows)
    assert next(axes for _, axes, _ in expected if axes) == summary["task_axes"]
    # every task but the centre of mass's marks its frame
    assert all((view.frame_id is None) == (view.name == "the centre of mass")
               for view, _ in rec.tasks)
    assert rec.alpha.shape == rec.iterations.shape == (n,)
    assert ("orientation_error_max" in summary["metrics"]) == pose
    assert summary["config"]["objective"][0]["wk"] == 1.0  # defaults are filled in
    assert [limit["type"] for limit in summary["config"]["limits"]][:2] == ["velocity",
                                                                          "position"]
    assert summary["metrics"]["steps"] == n and not summary["interrupted"]
    assert sum(summary["metrics"]["status_counts"].values()) == n
    error = np.linalg.norm(rec.x - rec.x_des, axis=1)
    assert summary["metrics"]["tracking_error_max"] == pytest.approx(error.max())
    record = rec.energy
    assert record is not None and record.torque.shape == (n, nv)
    assert record.kinetic_energy.shape == record.objective.shape == record.power.shape == (n,)
    assert record.potential_energy.shape == (n + 1,)
    energy = summary["metrics"]["energy"]
    assert energy["kinetic_integral"] == pytest.approx(record.kinetic_energy.sum() * rec.t[1])
    assert list(energy["torque_peak"]) == summary["joint_names"]
    assert energy["effort_ratio_peak"] > 0  # every shipped robot declares effort limits
    for name in ("joint_angles", "joint_velocities", "path", "tracking_error", "energy",
                 "torques"):
        assert (out / "plots" / f"{name}.png").stat().st_size > 1000
    assert (out / "config.yaml").read_text() == (tmp_path / config.name).read_text()
    assert (out / "replay.html").stat().st_size > 0.85e6  # meshcat's viewer and a scene


def test_the_paper_claims_hold_on_the_full_circle(tmp_path: Path) -> None:
    """Pseudo-inverse tracks; open-loop bounded QP drifts; drift-corrected QP converges."""
    final = {}
    for stem in ("case1_pseudoinverse", "bounded_qp", "drift_corrected"):
        out = tmp_path / stem
        config = ROOT / "configs" / f"{stem}.yaml"
        assert main(["run", str(config), "--out", str(out), "--quiet"]) == 0
        final[stem] = json.loads((out / "summary.json").read_text())["metrics"]
    assert final["case1_pseudoinverse"]["tracking_error_max"] < 5e-3
    assert final["bounded_qp"]["status_counts"]["SCALED"] > 0
    assert final["bounded_qp"]["tracking_error_final"] > 0.1
    assert final["drift_corrected"]["tracking_error_final"] < 1e-2
    for stem in ("bounded_qp", "drift_corrected"):
        assert final[stem]["bound_violation_max"] < 1e-8
        assert final[stem]["status_counts"]["FAILED"] == 0


def test_other_robots_track_their_circles(tmp_path: Path) -> None:
    """UR5 (3-D position task) and Panda (pose task, fingers locked), the full circles: within
    3 mm and, for the Panda, 1 mrad (measured: 1.4 mm, 1.5 mm and 0.24 mrad)."""
    for stem in ("ur5_circle", "panda_circle"):
        out = tmp_path / stem
        config = ROOT / "configs" / f"{stem}.yaml"
        assert main(["run", str(config), "--out", str(out), "--quiet", "--no-replay"]) == 0
        rec, summary = read_run(out)
        m = summary["metrics"]
        assert m["tracking_error_max"] < 3e-3 and m["status_counts"]["SOLVED"] == m["steps"]
        assert m["bound_violation_max"] < 1e-8
        assert np.ptp(rec.x, axis=0).max() > 0.19  # the circle was travelled, not skipped
    assert m["orientation_error_max"] < 1e-3
    assert summary["joint_names"] == [f"panda_joint{i}" for i in range(1, 8)]


def test_the_command_settles_its_modules_out_of_the_garbage_collectors_way(tmp_path) -> None:
    """The process's own command line loads its modules (a run's figures and replay among
    them) with the cyclic collector off, then freezes what they made and turns it back on;
    main called with arguments, from a script or a test, leaves the collector alone."""
    script = ("import gc, sys; from prrr_pin.app.cli import main; "
              "sys.argv = ['prrr-pin', 'run', 'prrr:drift_corrected', '--set', "
              "'trajectory.duration=0.001', '--quiet', '--out', sys.argv[1]]; code = main(); "
              "print(code, gc.isenabled(), gc.get_freeze_count(), "
              "'matplotlib.figure' in sys.modules, 'meshcat' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "run")],
                          capture_output=True, text=True, timeout=120)
    code, enabled, frozen, figures, replay = done.stdout.split()
    assert (code, enabled, figures, replay) == ("0", "True", "True", "True")
    assert int(frozen) > 100_000  # the modules' objects: pinocchio, matplotlib, meshcat, ...
    before = gc.get_freeze_count()
    assert main(["validate", str(ROOT / "configs" / "drift_corrected.yaml")]) == 0
    assert gc.get_freeze_count() == before and gc.isenabled()


def test_failed_steps_are_said_and_exit_3(tmp_path: Path, capsys) -> None:
    """A box that is one point away from zero: no alpha has a solution, every step FAILED."""
    config = short_copy(ROOT / "configs" / "bounded_qp.yaml", tmp_path, limits=[
        {"type": "velocity", "qdot_min": [0.1] * 4, "qdot_max": [0.1] * 4}])
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(["run", str(config), "--out", str(out), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "300 of 300 steps FAILED" in err, err
    rec, summary = read_run(out)  # written all the same
    assert summary["metrics"]["status_counts"]["FAILED"] == 300
    np.testing.assert_array_equal(rec.qdot, 0.0)


def test_compare_overlays_runs(tmp_path: Path) -> None:
    a = short_copy(ROOT / "configs" / "bounded_qp.yaml", tmp_path)
    b = short_copy(ROOT / "configs" / "drift_corrected.yaml", tmp_path)
    out = tmp_path / "cmp"
    assert main(["compare", str(a), str(b), "--out", str(out), "--quiet"]) == 0
    assert (out / "plots" / "path.png").is_file()
    read_run(out / "bounded_qp")
    read_run(out / "drift_corrected")
    both = (out / "replay.html").read_text()
    assert "bounded_qp: end-effector trace" in both and "drift_corrected: end-effector" in both


def test_compare_writes_the_metrics_table(tmp_path: Path, capsys) -> None:
    """metrics.csv reads back with the csv module to every run's summary.json, number for
    number; metrics.md has a row per run."""
    stems = ("case1_pseudoinverse", "case2_energy", "bounded_qp")
    configs = [str(short_copy(ROOT / "configs" / f"{stem}.yaml", tmp_path)) for stem in stems]
    out = tmp_path / "cmp"
    assert main(["compare", *configs, "--out", str(out), "--no-replay"]) == 0
    printed = capsys.readouterr().out
    assert printed.count("kinetic integral") == 3 and "positive work" in printed
    with open(out / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["run"] for row in rows] == list(stems)
    for stem, row in zip(stems, rows, strict=True):
        summary = json.loads((out / stem / "summary.json").read_text())
        assert row["method"] == summary["config"]["ik"]["method"]

        def check(prefix: str, node: object, row: dict = row) -> None:
            if isinstance(node, dict):
                for key, value in node.items():
                    check(f"{prefix}.{key}" if prefix else key, value)
            elif node is None:
                assert row.pop(prefix) == "", prefix
            else:
                assert type(node)(row.pop(prefix)) == node, prefix

        check("", summary["metrics"])
        assert set(row) == {"run", "method", "metric", "wp"}  # nothing left unchecked
    table = (out / "metrics.md").read_text().splitlines()
    assert len(table) == 2 + len(stems) and "kinetic integral [J s]" in table[0]
    assert all(f"| {stem} |" in line for stem, line in zip(stems, table[2:], strict=True))
    for name in ("energy", "torques"):
        assert (out / "plots" / f"{name}.png").stat().st_size > 1000


def test_ctrl_c_during_the_energy_account_keeps_the_run(tmp_path: Path, monkeypatch) -> None:
    config = short_copy(ROOT / "configs" / "drift_corrected.yaml", tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-replay"]) == 0
    assert (out / "plots" / "energy.png").is_file()

    def interrupted(*_args: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr("prrr_pin.experiment.account", interrupted)
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-replay"]) == 130
    # the complete run stays; the interrupted one is kept beside it
    assert not read_run(out)[0].interrupted and (out / "plots" / "energy.png").is_file()
    rec, summary = read_run(tmp_path / "out-interrupted")
    assert rec.interrupted and summary["interrupted"] and rec.energy is None
    assert summary["metrics"]["energy"] is None and rec.n_steps == summary["metrics"]["steps"]
    assert not (tmp_path / "out-interrupted" / "plots" / "energy.png").exists()
    assert (tmp_path / "out-interrupted" / "plots" / "path.png").is_file()
    # into a folder that holds no complete run, the interrupted run goes where it was asked
    again = tmp_path / "again"
    assert main(["run", str(config), "--out", str(again), "--quiet", "--no-replay"]) == 130
    assert read_run(again)[0].interrupted and not (tmp_path / "again-interrupted").exists()


def test_no_replay_flag_writes_none_and_removes_a_stale_one(tmp_path: Path) -> None:
    config = short_copy(ROOT / "configs" / "case1_pseudoinverse.yaml", tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet"]) == 0
    assert (out / "replay.html").is_file()
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-replay"]) == 0
    assert not (out / "replay.html").exists()


def without_inertia(folder: Path, link: str) -> Path:
    """The PRRR's URDF with ``link``'s <inertial> removed."""
    text = (ROOT / "urdf" / "prrr.urdf").read_text()
    start = text.index(f'<link name="{link}">')
    a = text.index("<inertial>", start)
    b = text.index("</inertial>", a) + len("</inertial>")
    urdf = folder / f"no_inertia_{link}.urdf"
    urdf.write_text(text[:a] + text[b:])
    return urdf


def edited_prrr(folder: Path, name: str, *edits: tuple[str, str]) -> Path:
    """The PRRR's URDF with text replaced."""
    text = (ROOT / "urdf" / "prrr.urdf").read_text()
    for old, new in edits:
        assert old in text
        text = text.replace(old, new)
    urdf = folder / f"{name}.urdf"
    urdf.write_text(text)
    return urdf


Q3_LIMIT = '<limit lower="-2.6" upper="2.6" velocity="1.0" effort="30"/>'


def srdf(folder: Path, link1: str, link2: str) -> Path:
    """An SRDF file that disables the collisions of two links."""
    path = folder / f"{link1}_{link2}.srdf"
    path.write_text(f'<robot name="prrr"><disable_collisions link1="{link1}" link2="{link2}" '
                    'reason="Never"/></robot>')
    return path


def bad_configs(tmp: Path) -> dict[str, tuple[dict, str]]:
    base = yaml.safe_load((ROOT / "configs" / "bounded_qp.yaml").read_text())
    base["robot"]["urdf"] = str(ROOT / "urdf" / "prrr.urdf")

    def variant(path: list[str], value) -> dict:
        data = json.loads(json.dumps(base))
        node = data
        for key in path[:-1]:
            node = node[key]
        if value is KeyError:
            del node[path[-1]]
        else:
            node[path[-1]] = value
        return data

    def urdf(name: str, *edits: tuple[str, str]) -> dict:
        """The base on the PRRR's URDF with text replaced."""
        return variant(["robot", "urdf"], str(edited_prrr(tmp, name, *edits)))

    def limited(entry: dict) -> dict:
        """The base with a limit after its velocity and position limits."""
        return variant(["limits"], [{"type": "velocity"}, {"type": "position"}, entry])

    def termed(entry: dict) -> dict:
        """The base with a term after its kinetic and potential terms."""
        return variant(["objective"], [*base["objective"], entry])

    def floating(data: dict) -> dict:
        """``data`` with its URDF on a free-flyer root, the base at the origin (the PRRR's
        base link has no mass: the identity metric)."""
        data["robot"]["floating_base"] = True
        data["robot"]["q0"] = [0.0] * 6 + data["robot"]["q0"]
        data["objective"] = [{"type": "kinetic", "metric": "identity"}]
        return data

    def with_tasks(data: dict, tasks: list[dict]) -> dict:
        data["tasks"] = tasks
        for key in ("frame", "task_axes"):
            data["robot"].pop(key, None)
        return data

    return {
        "misspelled key": (variant(["ik", "methd"], "qp"), "ik.methd"),
        "unknown method": (variant(["ik", "method"], "newton"), "ik.method"),
        "wrong type": (variant(["objective", 0, "wk"], "heavy"), "objective[0].wk"),
        "negative wk": (variant(["objective", 0, "wk"], -1.0), "objective[0].wk"),
        "q0 length": (variant(["robot", "q0"], [0.0, 0.5, -1.0]), "robot.q0"),
        "bounds length": (
            variant(["limits"], [{"type": "velocity", "qdot_min": [-1.0] * 3,
                                  "qdot_max": [1.0] * 3}]),
            "limits[0].qdot_min: 3 values, the robot needs 4",
        ),
        "min above max": (
            variant(["limits"], [{"type": "velocity", "qdot_min": [-1.0, 2.0, -1.0, -1.0],
                                  "qdot_max": [1.0] * 4}]),
            "limits[0]: qdot_min above qdot_max at joint index 1",
        ),
        "dt not positive": (variant(["trajectory", "dt"], 0.0), "trajectory.dt"),
        "duration not positive": (variant(["trajectory", "duration"], -1.0), "trajectory.duration"),
        "missing urdf": (variant(["robot", "urdf"], str(tmp / "none.urdf")), "none.urdf"),
        "unknown frame": (variant(["robot", "frame"], "gripper"), "frames: "),
        "q0 outside limits": (variant(["robot", "q0"], [0.0, 0.5, 2.9, 0.0]), "robot.q0"),
        "missing section": (variant(["ik"], KeyError), "ik"),
        "two robot sources": (variant(["robot", "example_robot_data"], "ur5"), "exactly one"),
        "unknown locked joint": (
            variant(["robot", "locked_joints"], {"gripper": 0.0}), "no joint 'gripper' to lock"
        ),
        "locked outside its limits": (
            variant(["robot", "locked_joints"], {"q0": 5.0}), "'q0' locked at 5.0, outside"
        ),
        "orientation goal without a pose task": (
            variant(["trajectory", "goal_rpy"], [0.0, 0.0, 1.0]), "trajectory.goal_rpy"
        ),
        "K length": (variant(["ik", "K"], [1.0, 1.0, 1.0]), "ik.K"),
        "K element negative": (variant(["ik", "K"], [10.0, -5.0]), "ik.K: element 1 = -5.0"),
        "K infinite": (variant(["ik", "K"], float("inf")), "ik.K: inf: a gain must be finite"),
        "misspelt key named": (variant(["ik", "methd"], "qp"), "did you mean 'method'?"),
        "bad value echoed": (variant(["ik", "method"], "magic"), "ik.method: Input tag 'magic'"),
        "number as a string": (variant(["trajectory", "dt"], "0.001"), "(got '0.001')"),
        "q0 element not a number": (
            variant(["robot", "q0"], [0.0, True, -1.0, 0.8]), "robot.q0[1]"
        ),
        "flag as a string": (variant(["robot", "orientation"], "yes"), "robot.orientation"),
        "a fixed frame": (variant(["robot", "frame"], "world"),
                          "robot: no joint moves the position of frame 'world'"),
        "mass metric, link without inertia": (
            variant(["robot", "urdf"], str(without_inertia(tmp, "link3"))),
            "links without inertia: link3)",
        ),
        "more steps than memory": (
            variant(["trajectory", "duration"], 1e9), "trajectory.duration: 1000000000000 steps"
        ),
        "q0 length names the joints": (
            variant(["robot", "q0"], [0.0, 0.5]),
            "the robot needs 4 (one per joint: q0, q1, q2, q3)",
        ),
        "a mimic joint that moves": (
            urdf("mimic", (Q3_LIMIT, Q3_LIMIT + '<mimic joint="q2"/>')),
            "joint 'q3' mimics 'q2', a coupling prrr_pin cannot keep: lock both",
        ),
        "every joint locked": (
            variant(["robot", "locked_joints"], {"q0": 0.0, "q1": 0.5, "q2": -1.0, "q3": 0.8}),
            "no joint to move (every joint is locked)",
        ),
        "unknown task type": (
            variant(["tasks"], [{"type": "centre_of_mass"}]),
            "tasks[0].type: Input tag 'centre_of_mass' found using 'type' does not match any of "
            "the expected tags: 'frame_position', 'frame_orientation'"
        ),
        "misspelt task key": (
            variant(["tasks"], [{"type": "frame_position", "axis": ["x"]}]),
            "tasks[0].axis: unknown key (did you mean 'axes'?)",
        ),
        "unknown task frame": (
            variant(["tasks"], [{"type": "frame_position"},
                                {"type": "frame_orientation", "frame": "tip"}]),
            "tasks[1].frame: ",
        ),
        "task gain length": (
            variant(["tasks"], [{"type": "frame_position", "K": [1.0]}]),
            "tasks[0].K: 1 values, the robot needs 2 (one per task row)",
        ),
        "task weight not positive": (
            variant(["tasks"], [{"type": "frame_position", "weight": 0.0}]), "tasks[0].weight"
        ),
        "repeated axes": (
            variant(["tasks"], [{"type": "frame_position", "axes": ["x", "x"]}]),
            "pick distinct axes",
        ),
        "tasks and robot.frame": (
            variant(["tasks"], [{"type": "frame_position"}]) | {
                "robot": base["robot"] | {"frame": "link3"}},
            "robot.frame: the tasks name their frames and axes",
        ),
        "no task": (variant(["tasks"], []), "tasks: List should have at least 1 item"),
        "negative acceleration limit": (
            limited({"type": "acceleration", "qddot_max": -1.0}),
            "limits[2].qddot_max: -1.0: a limit must be finite and > 0"
        ),
        "acceleration limit element": (
            limited({"type": "acceleration", "qddot_max": [5.0, 0.0, 5.0, 5.0]}),
            "limits[2].qddot_max: element 1 = 0.0"
        ),
        "acceleration limits length": (
            limited({"type": "acceleration", "qddot_max": [5.0, 5.0]}),
            "limits[2].qddot_max: 2 values, the robot needs 4"
        ),
        "acceleration limits on analytic": (
            limited({"type": "acceleration", "qddot_max": 5.0}) | {"ik": {"method": "analytic"}},
            "limits[2]: analytic knows no limits (give acceleration limits to a QP method",
        ),
        "a method's key on another method": (
            variant(["ik", "scaling"], "exact") | {"ik": {"method": "drift_qp",
                                                          "scaling": "exact"}},
            "ik.scaling: unknown key",
        ),
        "posture reference length": (
            termed({"type": "posture", "weight": 1.0, "q_ref": [0.0, 0.5]}),
            "objective[2].q_ref: 2 values, the robot needs 4 (one per joint: q0, q1, q2, q3)",
        ),
        "torque limits on analytic": (
            limited({"type": "torque"}) | {"ik": {"method": "analytic"}},
            "limits[2]: analytic knows no limits",
        ),
        "torque limits without efforts": (
            limited({"type": "torque"}) | {"robot": base["robot"] | {
                "urdf": str(edited_prrr(tmp, "no_effort", *(
                    (f'effort="{e}"', 'effort="0"') for e in (200, 100, 60, 30))))}},
            "limits[2]: " + str(tmp / "no_effort.urdf") + " declares no effort limit for any "
            "joint",
        ),
        "torque limit scale above 1": (
            limited({"type": "torque", "scale": 1.5}), "limits[2].scale"
        ),
        "posture without a weight": (
            termed({"type": "posture", "gain": 1.0}), "objective[2].weight: Field required"
        ),
        "an unknown limit": (
            limited({"type": "jerk"}), "limits[2].type: Input tag 'jerk' found using 'type' does "
            "not match any of the expected tags: 'velocity', 'position', 'acceleration', 'torque'"
        ),
        "no limits": (variant(["limits"], []), "limits: List should have at least 1 item"),
        "a negative safety distance": (
            limited({"type": "collision", "safety": -0.01,
                     "obstacles": [{"type": "sphere", "radius": 0.1}]}), "limits[2].safety"
        ),
        "a mesh obstacle's file missing": (
            limited({"type": "collision",
                     "obstacles": [{"type": "mesh", "file": str(tmp / "none.stl")}]}),
            f"limits[2].obstacles[0].file: {tmp / 'none.stl'}: no such mesh file"
        ),
        "two collision limits": (
            variant(["limits"], [{"type": "velocity"}, *[{"type": "collision", "obstacles": [
                {"type": "sphere", "radius": 0.1}]}] * 2]),
            "limits[2]: a second collision limit"
        ),
        "an srdf missing": (variant(["robot", "srdf"], str(tmp / "none.srdf")),
                            f"robot.srdf: {tmp / 'none.srdf'}: no such file"),
        "an srdf naming a link the robot lacks": (
            variant(["robot", "srdf"], str(srdf(tmp, "link1", "gripper"))),
            "disable_collisions names link 'gripper', which the robot lacks"
        ),
        "no box limit": (variant(["limits"], [{"type": "torque"}]),
                         "limits: give at least one box limit (the velocity limits)"),
        "no quadratic term": (variant(["objective"], [{"type": "potential", "wp": 0.5}]),
                              "objective: an objective needs a term with a quadratic part (W > 0)"
                              " (kinetic or posture)"),
        "a limit of an earlier spelling": (
            variant(["ik", "qddot_max"], 5.0),
            "ik.qddot_max: the limits have entries of their own now: write limits: [{type: "
            "velocity}, {type: position, gain: 0.5}, {type: acceleration, qddot_max: 5.0}] (and "
            "delete ik.qddot_max)"
        ),
        "a term of an earlier spelling": (
            variant(["ik", "wp"], 0.5) | {"ik": {"method": "qp", "metric": "identity",
                                                 "wp": 0.5}},
            "ik.metric: the objective's terms have entries of their own now: write objective: "
            "[{type: kinetic, metric: identity, wk: 1.0}, {type: potential, wp: 0.5}] (and "
            "delete ik.metric, ik.wp)"
        ),
        "repeated default task axes": (
            variant(["robot", "task_axes"], ["x", "x"]),
            "robot.task_axes: ['x', 'x']: pick distinct axes",
        ),
        "a task weight past any meaning": (
            variant(["ik", "wt"], 1e300),
            "ik.wt: Input should be less than or equal to 1000000000000 (got 1e+300)",
        ),
        "a task's own weight past any meaning": (
            variant(["tasks"], [{"type": "frame_position", "weight": 1e16}]),
            "tasks[0].weight: Input should be less than or equal to 1000000000000",
        ),
        "a gain the step cannot follow": (
            variant(["ik", "K"], 5000.0),
            "ik.K: 5000 with trajectory.dt 0.001: K dt = 5, and the error grows each step",
        ),
        "a task's gain the step cannot follow": (
            variant(["tasks"], [{"type": "frame_position", "K": 2000.0}]), "tasks[0].K: 2000"
        ),
        "a step longer than the run": (
            variant(["trajectory", "dt"], 10.0), "trajectory.dt: 10 s is longer than the run"
        ),
        "a second task with one axis on a circle": (
            variant(["tasks"], [{"type": "frame_position"},
                                {"type": "frame_position", "frame": "link2", "axes": ["z"]}]),
            "tasks[1]: on axes z: trajectory.plane: a circle needs two distinct task axes (or "
            "give the task reference: start",
        ),
        "a mass that is not a number": (
            urdf("nan_mass", ('<mass value="1.5"/>', '<mass value="nan"/>')),
            "link 'link2': <mass value>: 'nan' is not a finite number",
        ),
        "a negative mass": (
            urdf("negative_mass", ('<mass value="1.5"/>', '<mass value="-1.5"/>')),
            "link 'link2': <mass value>: '-1.5' is negative",
        ),
        "an inertia no body has": (
            urdf("negative_inertia", ('ixx="0.000625"', 'ixx="-0.5"')),
            "the body moved by joint 'q2' has a negative principal moment of inertia",
        ),
        "limits the wrong way round": (
            urdf("reversed", (Q3_LIMIT, Q3_LIMIT.replace('lower="-2.6" upper="2.6"',
                                                         'lower="2.6" upper="-2.6"'))),
            "joint 'q3': <limit> lower 2.6 above upper -2.6",
        ),
        "a joint without an axis": (
            urdf("no_axis", ('<joint name="q3" type="revolute">',
                             '<joint name="q3" type="revolute"><axis xyz="0 0 0"/>')),
            "joint 'q3': <axis xyz>: '0 0 0' has length zero",
        ),
        "a speed that is infinite": (
            urdf("inf_speed", (Q3_LIMIT, Q3_LIMIT.replace('velocity="1.0"', 'velocity="inf"'))),
            "joint 'q3': <limit velocity>: 'inf' is not a finite number",
        ),
        "a base velocity limit on a fixed base": (
            limited({"type": "base_velocity"}), "limits[2]: " + str(ROOT / "urdf" / "prrr.urdf")
            + " has a fixed base"),
        "a base velocity limit of two entries": (
            floating(limited({"type": "base_velocity", "linear": [1.0, 1.0]})),
            "limits[2].linear: 2 values, give one or three"),
        "a held frame that does not exist": (
            floating(limited({"type": "contact", "frames": ["ee", "toe"]})),
            "limits[2].frames[1]: " + str(ROOT / "urdf" / "prrr.urdf") + ": no frame 'toe'"),
        "a torque limit on a free-flyer base": (
            floating(limited({"type": "torque"})),
            "limits[2]: a torque limit reads the joints' torques, which on a free-flyer base"),
        "a free-flyer flag for a robot of example-robot-data": (
            variant(["robot"], {"example_robot_data": "ur5", "floating_base": True}),
            "robot.floating_base: only with a URDF file"),
        "a misspelt key in a task's own trajectory": (
            with_tasks(json.loads(json.dumps(base)), [
                {"type": "frame_position", "frame": "ee", "axes": ["x", "z"],
                 "trajectory": {"type": "sine", "amplitude": [0.1, 0.0], "periode": 1.0}}]),
            "tasks[0].trajectory.periode: unknown key (did you mean 'period'?)"),
        "a centre of mass with no mass": (
            with_tasks(urdf("massless", *((f'<mass value="{m}"/>', '<mass value="0.0"/>')
                                          for m in ("2.0", "1.5", "1.0"))),
                       [{"type": "center_of_mass", "axes": ["x", "z"]}]),
            "tasks[0]: " + str(tmp / "massless.urdf") + " has no moving mass (0 kg)"),
        "only fixed joints": (
            urdf("all_fixed", *(
                (f'<joint name="{j}" type="{kind}">', f'<joint name="{j}" type="fixed">')
                for j, kind in (("q0", "prismatic"), ("q1", "revolute"), ("q2", "revolute"),
                                ("q3", "revolute")))),
            "no joint to move (its joints are all fixed)",
        ),
    }


def test_a_continuous_joint_is_an_angle(tmp_path: Path) -> None:
    """q3 made continuous: its start, its locked value and its plotted position are angles,
    and the run is the revolute arm's run (position limits off in both)."""
    urdf = edited_prrr(tmp_path, "continuous", ('name="q3" type="revolute"',
                                                 'name="q3" type="continuous"'),
                       (Q3_LIMIT, '<limit velocity="1.0" effort="30"/>'))
    runs = {}
    for name, path in (("revolute", ROOT / "urdf" / "prrr.urdf"), ("continuous", urdf)):
        data = yaml.safe_load((ROOT / "configs" / "drift_corrected.yaml").read_text())
        data["robot"]["urdf"] = str(path)
        data["limits"] = [{"type": "velocity"}]
        data["trajectory"]["duration"] = 0.5
        config = tmp_path / f"{name}.yaml"
        config.write_text(yaml.safe_dump(data))
        assert main(["run", str(config), "--out", str(tmp_path / name), "--quiet",
                     "--no-replay"]) == 0
        runs[name] = read_run(tmp_path / name)[0]
    revolute, continuous = runs["revolute"], runs["continuous"]
    assert continuous.q.shape[1] == 5
    np.testing.assert_allclose(continuous.q[0, 3:], [np.cos(0.8), np.sin(0.8)], atol=1e-15)
    np.testing.assert_allclose(continuous.qdot, revolute.qdot, atol=1e-9)
    model = Robot.from_urdf(urdf)
    np.testing.assert_allclose(model.positions(continuous.q), revolute.q, atol=1e-9)
    locked = Robot.from_urdf(urdf, locked_joints={"q3": 0.8})
    pose = locked.frame_pose(np.array([0.0, 0.5, -1.0]), locked.frame_id("ee"))
    np.testing.assert_allclose(pose[[0, 2], 3], paper_fk(np.array([0.0, 0.5, -1.0, 0.8])),
                               atol=1e-12)


def test_an_srdf_posture_outside_the_limits_names_the_joint(capsys) -> None:
    config = parse_config({
        "robot": {"example_robot_data": "kinova", "frame": "j2s6s200_end_effector",
                  "task_axes": ["x", "y", "z"]},
        "ik": {"method": "drift_qp"}, "trajectory": {"type": "circle", "radius": 0.05},
    }, "kinova")
    with pytest.raises(ConfigError, match=r"robot.q0: no q0 given, and the SRDF's reference "
                       r"posture of example_robot_data 'kinova' has j2s6s200_joint_3 = -1.571 "
                       r"outside \[0.3316, 5.952\] .*; give robot.q0"):
        build(config)


def test_bad_input_exits_2_with_one_line_and_keeps_existing_results(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    good = short_copy(ROOT / "configs" / "bounded_qp.yaml", tmp_path)
    assert main(["run", str(good), "--out", str(out), "--quiet"]) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    capsys.readouterr()
    for case, (data, expected) in bad_configs(tmp_path).items():
        config = tmp_path / f"bad_{case.replace(' ', '_')}.yaml"
        config.write_text(yaml.safe_dump(data))
        for argv in (["run", str(config), "--out", str(out)], ["validate", str(config)]):
            assert main(argv) == 2, case
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and err.startswith("prrr-pin: error: "), (case, err)
            assert str(config) in err and expected in err, (case, err)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def snapshot(folder: Path) -> dict[Path, bytes]:
    return {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_output_that_cannot_be_written_is_refused_before_the_run(tmp_path, capsys) -> None:
    config = short_copy(ROOT / "configs" / "bounded_qp.yaml", tmp_path)
    a_file = tmp_path / "notes.txt"
    a_file.write_text("mine")
    other = tmp_path / "documents"
    other.mkdir()
    (other / "thesis.tex").write_text("mine too")
    annotated = tmp_path / "annotated"  # a run, and a note the user put beside its files
    assert main(["run", str(config), "--out", str(annotated), "--quiet", "--no-replay"]) == 0
    (annotated / "notes.md").write_text("wk = 1 looked best")
    compared = tmp_path / "compared"  # a comparison, with a note inside one of its runs
    assert main(["compare", str(config), "--out", str(compared), "--quiet", "--no-replay"]) == 0
    (compared / "bounded_qp" / "notes.md").write_text("mine")
    cases = {
        "a file": (a_file, "is a file"),
        "a folder under a file": (a_file / "run", "cannot write results here"),
        "a folder of other files": (other, "thesis.tex, which prrr_pin did not write"),
        "a run with a note": (annotated, "notes.md, which prrr_pin did not write"),
        "a comparison with a note": (compared, "notes.md, which prrr_pin did not write"),
    }
    before = snapshot(tmp_path)
    for case, (out, expected) in cases.items():
        for command in (["run", str(config)], ["compare", str(config)]):
            capsys.readouterr()
            assert main([*command, "--out", str(out), "--quiet"]) == 2, case
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and expected in err and str(out) in err, (case, err)
    assert snapshot(tmp_path) == before  # nothing written, nothing removed
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


def test_a_failed_write_keeps_the_previous_run_whole(tmp_path, capsys, monkeypatch) -> None:
    """A full disk while the figures are written: one line naming the file, exit 2, the
    previous run as it was and no temporary file left."""
    config = short_copy(ROOT / "configs" / "bounded_qp.yaml", tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet"]) == 0
    before = snapshot(out)

    def disk_full(*_args: object, **_kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("matplotlib.figure.Figure.savefig", disk_full)
    capsys.readouterr()
    assert main(["run", str(config), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err, err
    assert str(out / "plots" / "joint_angles.png") in err, err
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bounded_qp.yaml", "out"]


def test_ctrl_c_while_writing_keeps_the_complete_run_apart(tmp_path, monkeypatch) -> None:
    first = short_copy(ROOT / "configs" / "case1_pseudoinverse.yaml", tmp_path)
    second = short_copy(ROOT / "configs" / "drift_corrected.yaml", tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(first), "--out", str(out), "--quiet"]) == 0
    assert (out / "replay.html").is_file()
    savefig = matplotlib.figure.Figure.savefig
    figures = []

    def interrupted_at_the_third(self, *args, **kwargs):
        figures.append(self)
        if len(figures) == 3:
            raise KeyboardInterrupt
        return savefig(self, *args, **kwargs)

    monkeypatch.setattr("matplotlib.figure.Figure.savefig", interrupted_at_the_third)
    assert main(["run", str(second), "--out", str(out), "--quiet"]) == 130
    first_rec, first_summary = read_run(out)  # the complete first run, whole
    assert not first_rec.interrupted and first_summary["config"]["ik"]["method"] == "analytic"
    assert (out / "replay.html").is_file() and (out / "config.yaml").read_text() == (
        first.read_text())
    kept = tmp_path / "out-interrupted"
    rec, summary = read_run(kept)
    assert rec.interrupted and summary["config"]["ik"]["method"] == "drift_qp"
    assert (kept / "config.yaml").read_text() == second.read_text()
    assert sorted(p.name for p in (kept / "plots").iterdir()) == [
        "joint_angles.png", "joint_velocities.png"
    ]
    assert not (kept / "replay.html").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "case1_pseudoinverse.yaml", "drift_corrected.yaml", "out", "out-interrupted"
    ]


def test_compare_gives_configs_of_the_same_name_their_own_folders(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a = short_copy(ROOT / "configs" / "bounded_qp.yaml", tmp_path / "a")
    b = short_copy(ROOT / "configs" / "drift_corrected.yaml", tmp_path / "b")
    b = b.rename(b.with_name(a.name))
    out = tmp_path / "cmp"
    assert main(["compare", str(a), str(b), "--out", str(out), "--quiet", "--no-replay"]) == 0
    assert read_run(out / "bounded_qp")[1]["config"]["ik"]["method"] == "qp"
    assert read_run(out / "bounded_qp-2")[1]["config"]["ik"]["method"] == "drift_qp"


def test_unreadable_and_non_yaml_files(tmp_path, capsys) -> None:
    text = (ROOT / "configs" / "bounded_qp.yaml").read_text()
    files = {
        "broken.yaml": (b"robot: [unclosed\n", "not valid YAML at line 2"),
        "latin1.yaml": ("name: 'Müller'\n".encode("latin-1") + text.encode(),
                        "not UTF-8 text (byte 8)"),
        "twice.yaml": (text.replace("K: 0.0", "K: 0.0\n  K: 2.0").encode(),
                       "key 'K' given twice"),
    }
    for name, (content, expected) in files.items():
        (tmp_path / name).write_bytes(content)
        assert main(["validate", str(tmp_path / name)]) == 2, name
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and expected in err, (name, err)
    assert main(["validate", str(tmp_path / "absent.yaml")]) == 2
    assert "absent.yaml" in capsys.readouterr().err


def test_a_tilde_in_a_path_is_the_home_folder(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("HOME", str(tmp_path))
    config = short_copy(ROOT / "configs" / "case1_pseudoinverse.yaml", tmp_path)
    data = yaml.safe_load(config.read_text())
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "prrr.urdf").write_text((ROOT / "urdf" / "prrr.urdf").read_text())
    data["robot"]["urdf"] = "~/robots/prrr.urdf"
    config.write_text(yaml.safe_dump(data))
    assert main(["run", f"~/{config.name}", "--out", "~/out", "--quiet", "--no-replay"]) == 0
    assert read_run(tmp_path / "out")[1]["config"]["robot"]["urdf"] == str(
        tmp_path / "robots" / "prrr.urdf")


def test_ctrl_c_during_start_up_prints_no_traceback() -> None:
    """SIGINT while the command still imports matplotlib, Pinocchio and meshcat (they take
    about a second here, then the UR5 loads): one line, exit 130. The signal goes once numpy's
    libraries are mapped, so Python is past its start and into the commands' imports."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "prrr_pin.app.cli", "validate",
         str(ROOT / "configs" / "ur5_circle.yaml")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 30.0
    while "numpy" not in Path(f"/proc/{proc.pid}/maps").read_text():
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err == "prrr-pin: interrupted\n", err


def test_the_installed_command_reports_without_traceback(tmp_path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "prrr_pin.app.cli", "run", str(tmp_path / "absent.yaml")],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


def resident_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_a_stop_in_the_compiled_loop_keeps_the_finished_steps(tmp_path: Path, stop) -> None:
    """A 3 x 10^6-step compiled run stopped in its loop: its arrays, about 700 MB, fill as it
    goes, so a resident size past 600 MB is a run under way. The finished steps are written,
    marked interrupted; the exit code is 128 + the signal's number."""
    config = short_copy(ROOT / "configs" / "case2_energy.yaml", tmp_path, duration=300.0)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "prrr_pin.app.cli", "run", str(config), "--out", str(out),
         "--set", "trajectory.dt=1e-4", "--no-plots", "--no-replay"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 120.0
    while resident_mb(proc.pid) < 600.0:
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.05)
    proc.send_signal(stop)
    report, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + stop, err
    assert "Traceback" not in err
    rec, summary = read_run(out)
    assert summary["interrupted"] is True and rec.interrupted
    n = rec.n_steps
    assert 0 < n < 3_000_000 and summary["metrics"]["steps"] == n
    assert rec.q.shape == (n + 1, 4) and rec.t.shape == (n + 1,)
    assert f"{n} steps of 3000000, interrupted" in report
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def read_line(stream, timeout_s: float) -> str:
    ready, _, _ = select.select([stream], [], [], timeout_s)
    assert ready, f"no output within {timeout_s} s"
    return stream.readline()


def running(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie (one that exited and waits to be
    reaped by its parent, which for an orphan is whatever reaps orphans here)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def listening(port: int) -> bool:
    """Whether something accepts connections on the loopback ``port``. A server whose main
    thread shows as a zombie may still be closing its sockets: the kernel ends its other
    threads, which share them, a moment later."""
    with socket.socket() as probe:
        return probe.connect_ex(("127.0.0.1", port)) == 0


def children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # a process that ended meanwhile
        if int(fields[1]) == pid:  # the field after the state: the parent's pid
            found.append(int(stat.parent.name))
    return found


@contextmanager
def replaying(tmp_path: Path, stem: str, duration: float) -> Iterator[tuple[Popen, str, int]]:
    """``prrr-pin replay`` of a short run of a shipped config: (the command's process, the
    URL it printed, the server's pid); the command is killed at the end whatever happened.
    It serves on a port the system picked, not the first free one from 7000: another replay
    on this machine (a user's, or a second test run's) could take that one as soon as this
    server lets it go, and a test of the port closing would see it open."""
    config = short_copy(ROOT / "configs" / f"{stem}.yaml", tmp_path, duration=duration)
    out = tmp_path / stem.split("_")[0]
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-replay"]) == 0
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "prrr_pin.app.cli", "replay", str(out), "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        line = read_line(proc.stdout, 60.0)
        assert line.startswith("replay at http://127.0.0.1:"), line
        (server,) = children(proc.pid)
        yield proc, line.split()[2], server
    finally:
        proc.kill()
        proc.wait()


def test_replay_serves_a_run_on_loopback_until_ctrl_c(browser, tmp_path: Path) -> None:
    with replaying(tmp_path, "drift_corrected", 2.0) as (proc, url, server):
        assert {ip for ip, _ in listening_addresses(server)} == {"127.0.0.1"}
        page = browser.new_page(viewport={"width": 800, "height": 600})
        page.goto(url)
        page.wait_for_function(  # the websocket delivered the animation and all six visuals
            "window.viewer && viewer.animator.duration > 0 && Object.keys(viewer.scene_tree"
            ".find(['meshcat', 'drift', 'robot', 'visuals']).children).length === 6",
            timeout=30_000,
        )
        page.evaluate("viewer.animator.pause(); viewer.animator.seek(0)")
        with_arm = screenshot(page)
        meshcat_command(page, "/meshcat/drift/robot", "visible", False)
        # measured 13953 changed pixels here, every run; a third of it as the threshold
        assert changed_pixels(with_arm, screenshot(page)) > 4600
        page.close()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
        assert proc.returncode == 0 and "replay stopped" in err, err
        assert not Path(f"/proc/{server}").exists()


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGHUP, signal.SIGKILL],
                         ids=lambda s: s.name)
def test_the_replay_server_dies_with_its_command(tmp_path: Path, stop: signal.Signals) -> None:
    """Terminated, hung up on (a closed terminal) or killed outright: within two seconds the
    server process is gone and its port closed."""
    with replaying(tmp_path, "case1_pseudoinverse", 0.2) as (proc, url, server):
        port = int(url.split(":")[2].split("/")[0])
        proc.send_signal(stop)
        proc.wait(timeout=20)
        deadline = time.monotonic() + 2.0
        while (running(server) or listening(port)) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not running(server)
        assert not listening(port)  # nothing listens any more


def test_replay_bad_input_exits_2_with_one_line(tmp_path: Path, capsys) -> None:
    config = short_copy(ROOT / "configs" / "case1_pseudoinverse.yaml", tmp_path)
    run_dir = tmp_path / "run"
    assert main(["run", str(config), "--out", str(run_dir), "--quiet", "--no-replay"]) == 0
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "summary.json").write_bytes((run_dir / "summary.json").read_bytes())
    (corrupt / "trajectory.npz").write_bytes(b"PK\x03\x04 not really a zip archive")
    capsys.readouterr()
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = str(taken.getsockname()[1])
        cases = {
            "no run": ([str(tmp_path)], "no run here"),
            "corrupt arrays": ([str(corrupt)], "trajectory.npz: not a readable numpy archive"),
            "port in use": ([str(run_dir), "--port", port], f"port {port} on 127.0.0.1"),
        }
        for case, (argv, expected) in cases.items():
            assert main(["replay", *argv]) == 2, case
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and err.startswith("prrr-pin: error: "), (case, err)
            assert expected in err, (case, err)
    for port in ("0", "99999", "http"):
        with pytest.raises(SystemExit) as stop:
            main(["replay", str(run_dir), "--port", port])
        assert stop.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "is not a TCP port (1 to 65535)" in err, err


def test_every_command_and_flag_says_what_it_does() -> None:
    commands = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    helped = {c.dest for c in commands._choices_actions if c.help}
    assert helped == set(commands.choices)
    for name, command in commands.choices.items():
        for action in command._actions:
            assert action.help, f"{name} {action.option_strings or action.dest}"


def test_help_and_validate_import_no_optional_part() -> None:
    code = ("import sys\nfrom prrr_pin.app.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('pinocchio', 'proxsuite', 'scipy', 'matplotlib', 'meshcat')"
            " if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.splitlines()[-1] == "[]"


def test_set_changes_a_key_as_the_file_would(tmp_path: Path) -> None:
    config = short_copy(ROOT / "configs" / "drift_corrected.yaml", tmp_path)
    edited = tmp_path / "edited.yaml"
    data = yaml.safe_load(config.read_text())
    data["ik"]["wt"], data["trajectory"]["dt"] = 1000.0, 0.002
    edited.write_text(yaml.safe_dump(data))
    assert main(["run", str(config), "--set", "ik.wt=1000", "--set", "trajectory.dt=2e-3",
                 "--out", str(tmp_path / "set"), "--quiet", "--no-plots", "--no-replay"]) == 0
    assert main(["run", str(edited), "--out", str(tmp_path / "file"), "--quiet", "--no-plots",
                 "--no-replay"]) == 0
    by_set, by_file = read_run(tmp_path / "set"), read_run(tmp_path / "file")
    assert (by_set[0].q == by_file[0].q).all() and by_set[0].n_steps == 150
    assert by_set[1]["settings"] == {"ik.wt": 1000, "trajectory.dt": 0.002}
    assert by_set[1]["config"] == by_file[1]["config"]
    text = (tmp_path / "set" / "config.yaml").read_text()
    assert text.startswith(f"# {config} --set ik.wt=1000 --set trajectory.dt=0.002\n")
    assert parse_config(yaml.safe_load(text), "copy").ik.wt == 1000.0  # it reproduces the run


@pytest.mark.parametrize(("setting", "message"), [
    ("ik.wtt=1", "ik.wtt: unknown key (did you mean 'wt'?)"),
    ("ik.wt=heavy", "ik.wt: Input should be a valid number (got 'heavy')"),
    ("ik.K.x=1", "--set ik.K.x: ik.K is 10.0, not a mapping"),
    ("ik.wt", "--set ik.wt: expected KEY=VALUE, KEY a dotted path such as ik.wt"),
    ("ik.wt=[1,", "--set ik.wt: '[1,' is not a YAML value"),
    ("ik.backend=python", "ik.backend: no longer a key: every run steps in the compiled "
                          "core, parts of your own included (delete it)"),
    ("ik.wp=0.5", "ik.wp: the objective's terms have entries of their own now: write objective: "
                  "[{type: kinetic, metric: mass, wk: 1.0}, {type: potential, wp: 0.5}] (and "
                  "delete ik.wp)"),
])
def test_a_bad_set_is_one_line_and_exit_2(tmp_path, capsys, setting, message) -> None:
    for command in (["validate"], ["run", "--out", str(tmp_path / "out")],
                    ["compare", "--out", str(tmp_path / "out")]):
        argv = [*command, "prrr:drift_corrected", "--set", setting]
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.endswith(f"{message}\n") and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_a_goal_the_run_ends_before_is_said(capsys) -> None:
    """Each key valid, not together: a move or a turn longer than the run."""
    line = str(ROOT / "configs" / "line_point_to_point.yaml")
    assert main(["validate", line, "--set", "trajectory.duration=0.5"]) == 0
    assert capsys.readouterr().err == ("prrr-pin: note: trajectory.move_time: 4 s, longer than "
                                       "the run (0.5 s): it ends before the goal\n")
    turn = ["--set", "trajectory.goal_rpy=[0, 0, 0.5]", "--set", "trajectory.rotate_time=2",
            "--set", "trajectory.duration=1", "--set", "robot.orientation=true"]
    assert main(["validate", str(ROOT / "configs" / "ur5_circle.yaml"), *turn]) == 0
    assert "note: trajectory.rotate_time: 2 s, longer than the run (1 s)" in (
        capsys.readouterr().err)
    assert main(["validate", line]) == 0 and capsys.readouterr().err == ""
