"""prrr-pin inspect: what Pinocchio and yourdfpy read, and a warning for each thing a robot
file lacks (inertias, velocity limits, meshes) or where the two readers disagree."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import PRRR_URDF

from prrr_pin.app.cli import main
from prrr_pin.app.inspection import inspect
from prrr_pin.errors import ModelError


def prrr_variant(tmp_path: Path, old: str, new: str) -> Path:
    text = PRRR_URDF.read_text()
    assert old in text
    target = tmp_path / "variant.urdf"
    target.write_text(text.replace(old, new, 1))
    return target


def test_the_prrr_reads_alike_in_both_libraries() -> None:
    report = inspect(str(PRRR_URDF))
    assert report.warnings == []
    assert "nq 4, nv 4, total mass 6.500 kg" in report.lines[0]  # 2 + 2 + 1.5 + 1 kg
    rows = {line.split()[0]: line.split() for line in report.lines[2:6]}
    assert rows["q0"][1] == "PX" and rows["q0"][2:5] == ["-3", "3", "0.5"]
    assert rows["q2"][2:5] == ["-2.6", "2.6", "1"]
    assert report.lines[-1].startswith("frames: ") and "ee" in report.lines[-1]


def test_a_mimic_joint_is_flagged() -> None:
    warnings = inspect("panda").warnings
    assert any("panda_finger_joint2 mimics panda_finger_joint1" in w for w in warnings)


def test_a_moving_link_without_inertia_is_flagged(tmp_path: Path) -> None:
    text = PRRR_URDF.read_text()
    start = text.index('<link name="link3">')
    inertial = text[text.index("<inertial>", start) : text.index("</inertial>", start) + 11]
    warnings = inspect(str(prrr_variant(tmp_path, inertial, ""))).warnings
    assert any("link link3: moved by q3 but has no inertial data" in w for w in warnings)
    assert any("D(q) is singular" in w for w in warnings)  # q3 then moves no mass


def test_a_missing_velocity_limit_is_flagged_and_said_by_validate_and_run(
    tmp_path: Path, capsys
) -> None:
    urdf = prrr_variant(tmp_path, 'velocity="0.5"', 'velocity="0"')
    assert any("joint q0: no velocity limit" in w for w in inspect(str(urdf)).warnings)
    config = tmp_path / "run.yaml"
    config.write_text(
        f"robot: {{urdf: {urdf}, q0: [0.0, 0.5, -1.0, 0.8]}}\n"
        "ik: {method: drift_qp, K: 10.0}\ntrajectory: {type: paper_circle, duration: 0.1}\n")
    said = ("prrr-pin: note: limits[0]: q0 unbounded in speed (the URDF gives no velocity "
            "limit, or 0): give qdot_min and qdot_max to bound them\n")
    assert main(["validate", str(config)]) == 0 and capsys.readouterr().err == said
    assert main(["run", str(config), "--out", str(tmp_path / "out"), "--no-plots",
                 "--no-replay"]) == 0
    assert capsys.readouterr().err == said
    config.write_text(config.read_text().replace(
        "K: 10.0}", "K: 10.0}\nlimits: [{type: velocity, qdot_min: [-1, -1, -1, -1], "
        "qdot_max: [1, 1, 1, 1]}, {type: position}]"))
    assert main(["validate", str(config)]) == 0 and capsys.readouterr().err == ""


@pytest.mark.parametrize("command", ["inspect", "validate"])
def test_a_robot_that_cannot_be_read_here_is_one_line(tmp_path: Path, capsys,
                                                      command: str) -> None:
    """cassie is an SDF model, which this Pinocchio build cannot read."""
    config = tmp_path / "cassie.yaml"
    config.write_text("robot: {example_robot_data: cassie}\nik: {method: analytic}\n"
                      "trajectory: {type: paper_circle}\n")
    assert main([command, "cassie" if command == "inspect" else str(config)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "example_robot_data 'cassie': an SDF model" in err


def test_a_fixed_joint_with_a_mimic_tag_is_no_mimic_joint(tmp_path: Path, capsys) -> None:
    """talos_arm's gripper base is fixed and carries a <mimic> tag, which means nothing."""
    config = tmp_path / "talos.yaml"
    config.write_text("robot: {example_robot_data: talos_arm, frame: wrist_left_ft_tool_link}"
                      "\nik: {method: drift_qp, K: 10.0}\n"
                      "trajectory: {type: line, goal: [0.1, 0.1], move_time: 0.1, duration: 0.1}\n")
    assert main(["validate", str(config)]) == 0, capsys.readouterr().err
    assert main(["inspect", "talos_arm"]) == 0


def test_a_folder_named_like_a_robot_is_not_a_urdf(tmp_path: Path, monkeypatch,
                                                   capsys) -> None:
    (tmp_path / "ur5").mkdir()
    monkeypatch.chdir(tmp_path)
    assert main(["inspect", "ur5"]) == 0
    assert "example_robot_data 'ur5'" in capsys.readouterr().out


def test_a_missing_mesh_is_flagged_and_a_run_that_would_replay_it_refused(
    tmp_path: Path, capsys
) -> None:
    text = PRRR_URDF.read_text()
    start = text.index('<link name="link1">')
    box = text[text.index("<box", start) : text.index("/>", text.index("<box", start)) + 2]
    urdf = prrr_variant(tmp_path, box, '<mesh filename="package://nowhere/link1.stl"/>')
    assert any("no replay meshes" in w for w in inspect(str(urdf)).warnings)
    config = tmp_path / "run.yaml"
    config.write_text(
        f"robot: {{urdf: {urdf}, q0: [0.0, 0.5, -1.0, 0.8]}}\n"
        "ik: {method: analytic}\ntrajectory: {type: paper_circle, duration: 0.1}\n"
    )
    assert main(["validate", str(config)]) == 0  # ok, and it says what run will need
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "note: replay: " in err and "run with --no-replay" in err
    out = tmp_path / "out"
    assert main(["run", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "visuals not loadable" in err and "--no-replay" in err
    assert not out.exists()  # refused before anything was written
    assert main(["run", str(config), "--out", str(out), "--no-replay", "--quiet"]) == 0


def test_a_typo_in_the_file_is_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    urdf = prrr_variant(tmp_path, '<joint name="q1"', '<joint name="q1"<')
    assert main(["inspect", str(urdf)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "variant.urdf" in err


def test_a_free_flyer_below_the_root_is_refused(tmp_path: Path) -> None:
    urdf = prrr_variant(tmp_path, 'type="revolute"', 'type="floating"')
    with pytest.raises(ModelError, match="is a free flyer below the root; prrr_pin handles"):
        inspect(str(urdf))


def test_a_free_flyer_base_is_described_and_its_mass_agrees() -> None:
    report = inspect("solo12")
    assert report.warnings == []  # the base link's mass counted by both readers
    assert any(line.startswith("base: free flyer 'root_joint'") for line in report.lines)
    assert "root_joint" not in "".join(report.lines[2:-2])  # not a row of the joints' table


def test_the_command_prints_the_table(capsys) -> None:
    assert main(["inspect", "ur5"]) == 0
    out = capsys.readouterr().out
    assert "example_robot_data 'ur5'" in out and "shoulder_pan_joint" in out
    assert "tool0" in out and "warning" not in out
