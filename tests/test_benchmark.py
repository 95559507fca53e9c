"""The benchmark's code (benchmarks/bench.py) on tiny problems: it measures what it says (the
floor solves the same QP as drift_qp, the chains are the robots they claim), and its report is
complete. No assertion here is on a time."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from prrr_pin.app.cli import BENCH, main
from prrr_pin.experiment import build
from prrr_pin.robot import Robot
from prrr_pin.step.recording import PHASES
from prrr_pin.step.state import KinematicState

_spec = importlib.util.spec_from_file_location("bench", BENCH)
benchmark = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(benchmark)


@pytest.mark.parametrize("robot", ["prrr", "panda"])
def test_floor_solves_the_same_problems_as_drift_qp(robot: str) -> None:
    timed, exp, rec = benchmark.time_method(robot, "drift_qp", 40)
    assert len(timed["phases_us"]) == len(PHASES) and timed["median_us"] > 0
    floors = benchmark.time_floor(exp, rec)
    assert floors["floor"]["max_qdot_difference"] < 1e-6  # bare proxsuite, same answers
    for floor in floors.values():
        assert len(floor["phases_us"]) == 3 and all(np.isfinite(floor["phases_us"]))


def test_pink_solves_the_same_path() -> None:
    pytest.importorskip("pink", reason="pin-pink is optional: pip install -e '.[bench]'")
    _, exp, _ = benchmark.time_method("prrr", "drift_qp", 20)
    for solver in benchmark.PINK_SOLVERS:
        timed = benchmark.time_pink(exp, 20, solver)
        assert timed is not None and len(timed["phases_us"]) == 3 and timed["median_us"] > 0


@pytest.mark.parametrize("robot", ["solo12", "talos"])
def test_pink_moves_the_whole_body_on_the_same_tasks(robot: str) -> None:
    """pink on the squat and the sway: its feet held within 1e-6 m (the squat's point feet by
    their cost, the sway's flat ones as its constraints), its centre of mass on the
    reference, as prrr_pin's are."""
    pytest.importorskip("pink", reason="pin-pink is optional: pip install -e '.[bench]'")
    exp = build(benchmark.whole_body_config(robot, 200))
    for solver in benchmark.PINK_SOLVERS:
        timed = benchmark.time_pink_whole_body(exp, 200, solver)
        assert timed is not None and timed["median_us"] > 0
        assert timed["foot_drift_max"] < 1e-6 and timed["com_error_max"] < 1e-3
    ours = benchmark.time_whole_body(robot, 200)
    assert ours["drift_qp"]["median_us"] > 0 and ours["floor"]["median_us"] > 0


@pytest.mark.parametrize("robot", ["prrr", "panda"])
def test_the_compiled_step_called_from_python_retraces_the_run(robot: str) -> None:
    _, exp, rec = benchmark.time_method(robot, "drift_qp", 40)
    timed = benchmark.time_compiled_step(exp, rec)
    assert timed["max_q_difference"] < 1e-12 and timed["median_us"] > 0


@pytest.mark.parametrize("n_dof", [4, 9])
def test_chains_have_the_joints_and_mass_they_claim(tmp_path: Path, n_dof: int) -> None:
    urdf = tmp_path / "chain.urdf"
    urdf.write_text(benchmark.chain_urdf(n_dof))
    model = Robot.from_urdf(urdf)
    assert model.nv == n_dof and model.total_mass() == pytest.approx(2.0 + (n_dof - 1))
    parsed = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_collision_scene_graph=False)
    assert len(parsed.actuated_joint_names) == n_dof


def test_the_chains_tight_box_is_active_and_their_slack_one_is_not() -> None:
    rows = {r["box"]: r for r in benchmark.time_dofs([9], n_steps=200, reps=1)}
    assert set(rows) == set(benchmark.CHAIN_BOXES)
    assert rows["tight"]["active_box_share"] > 0.9 and rows["slack"]["active_box_share"] < 0.1


def test_length_child_reports_memory_against_the_recorded_arrays() -> None:
    row = benchmark.length_child(300)
    assert row["steps"] == 300 and row["arrays_mb"] > 0
    assert row["peak_rss_mb"] >= row["rss_before_mb"] > 0


def test_the_command_writes_the_report(tmp_path: Path, capsys) -> None:
    out = tmp_path / "bench.json"
    argv = ["bench", "--steps", "30", "--reps", "1", "--lengths", "200", "--dofs", "4",
            "--shipped", "line_point_to_point", "--json", str(out)]
    assert main(argv) == 0
    report = json.loads(out.read_text())
    assert set(report["robots"]) == {"prrr", "ur5", "panda"}
    for row in report["robots"].values():
        assert {"analytic", "qp", "drift_qp", "pink", "pink/daqp", "floor", "floor_no_box"} <= set(
            row)
        assert {"prioritized", "drift_qp step", "drift_qp+py"} <= set(row)
    assert report["machine"]["cpu"] and report["lengths"][0]["steps"] == 200
    assert set(report["limits"]) == {"qp", "drift_qp", "prioritized"}
    assert all(set(row) == set(benchmark.LIMIT_SETS) for row in report["limits"].values())
    assert report["dofs"][0]["dof"] == 4 and report["command"].startswith("prrr-pin bench")
    (shipped,) = report["shipped"]
    assert shipped["config"] == "line_point_to_point" and shipped["steps"] == 5000
    assert 0 < shipped["account_s"] < shipped["command_s"]
    for row in report["robots"].values():
        assert all(row[method]["account_us"] > 0 for method in benchmark.METHODS)
    assert set(report["whole_body"]) == {"solo12", "talos"}
    assert all(set(row) == {"drift_qp", "floor", "pink", "pink/daqp"}
               for row in report["whole_body"].values())
    printed = capsys.readouterr().out
    assert "targets (PRRR, drift_qp)" in printed and "x the floor" in printed
    assert "solo12 (solo12_squat.yaml)" in printed and "talos (talos_sway.yaml)" in printed


def test_bench_outside_a_checkout_is_one_line(monkeypatch, tmp_path: Path, capsys) -> None:
    monkeypatch.setattr("prrr_pin.app.cli.BENCH", tmp_path / "benchmarks" / "bench.py")
    assert main(["bench", "--steps", "10"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bench runs from a prrr_pin checkout" in err, err


def test_pinks_collision_geometry_is_the_limits_bodies_and_pairs() -> None:
    """The bodies and pairs pink's barrier is given: Pinocchio's computeDistances on them
    gives the limit's distances at sampled configurations."""
    exp = build(benchmark.collision_config(10))
    geometry, model = benchmark.pink_geometry(exp), exp.robot.model
    data, geometry_data = model.createData(), geometry.createData()
    state, rng = KinematicState(exp.robot), np.random.default_rng(8)
    assert len(geometry.collisionPairs) == len(exp.collision.pairs) == 92
    for _ in range(3):
        q = exp.q0 + rng.normal(scale=0.3, size=exp.q0.size)
        pin.computeDistances(model, data, geometry, geometry_data, q)
        theirs = [result.min_distance for result in geometry_data.distanceResults]
        np.testing.assert_allclose(exp.collision.witnesses(state.update(q))[0], theirs,
                                   atol=1e-6)
