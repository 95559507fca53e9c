"""A run's metrics (summary.json) against the same figures computed sample by sample in plain
Python, on a prioritized run with LIMITED steps and bounds that bind."""

from __future__ import annotations

import io
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from prrr_pin.app.outputs import run_experiment
from prrr_pin.app.results import metrics, read_run, run_arrays, save_npz
from prrr_pin.config import load_config, parse_config
from prrr_pin.experiment import build
from prrr_pin.step.problem import Status
from prrr_pin.step.recording import PHASES


def median(values: list[float]) -> float:
    ordered, n = sorted(values), len(values)
    return ordered[n // 2] if n % 2 else 0.5 * (ordered[n // 2 - 1] + ordered[n // 2])


def percentile(values: list[float], level: float) -> float:
    """The value at ``level`` (0 to 1) of the way from the least to the largest, in order,
    interpolated between the two samples around it."""
    ordered = sorted(values)
    at = level * (len(ordered) - 1)
    k = math.floor(at)
    above = ordered[min(k + 1, len(ordered) - 1)]
    return ordered[k] + (above - ordered[k]) * (at - k)


def test_metrics_are_the_samples_figures() -> None:
    exp = build(load_config(ROOT / "configs" / "prioritized.yaml",
                            {"trajectory.duration": 1.5})[0])
    rec = exp.simulate()
    got = metrics(rec, wall_time=2.5)
    errors = [math.dist(x, x_des) for x, x_des in zip(rec.x.tolist(), rec.x_des.tolist(),
                                                       strict=True)]
    over = max(max(qd - hi, lo - qd) for row in zip(rec.qdot.tolist(), rec.qdot_min.tolist(),
                                                     rec.qdot_max.tolist(), strict=True)
               for qd, lo, hi in zip(*row, strict=True))
    totals = [sum(row) * 1e6 for row in rec.step_time.tolist()]
    statuses = rec.status.tolist()
    assert statuses.count(Status.LIMITED) >= 100  # the box binds: bounds and counts are tested
    assert got["steps"] == rec.n_steps
    assert got["tracking_error_max"] == pytest.approx(max(errors), rel=1e-12)
    assert got["tracking_error_final"] == pytest.approx(errors[-1], rel=1e-12)
    assert got["tracking_error_rms"] == pytest.approx(
        math.sqrt(sum(e * e for e in errors) / len(errors)), rel=1e-12)
    assert got["bound_violation_max"] == max(over, 0.0)
    assert got["status_counts"] == {s.name: statuses.count(s) for s in Status}
    assert got["alpha_min"] == min(rec.alpha.tolist())
    assert got["iterations_max"] == max(rec.iterations.tolist())
    assert got["step_time_median_us"] == pytest.approx(median(totals), rel=1e-12)
    assert got["step_time_p95_us"] == pytest.approx(percentile(totals, 0.95), rel=1e-12)
    for i, phase in enumerate(PHASES):
        column = [row[i] * 1e6 for row in rec.step_time.tolist()]
        assert got["phase_median_us"][phase] == pytest.approx(median(column), rel=1e-12)
    assert got["wall_time_s"] == 2.5


def test_a_bound_met_exactly_is_no_violation_of_minus_zero(tmp_path: Path) -> None:
    """qdot at a lower bound of -0.0: the violation qdot_min - qdot is -0.0, reported as 0."""
    rec, _ = run_experiment("prrr:drift_corrected", settings={"trajectory.duration": 0.01})
    rec.qdot[:] = 0.0
    rec.qdot_min[:], rec.qdot_max[:] = -0.0, 1.0
    violation = metrics(rec, 0.0)["bound_violation_max"]
    assert violation == 0.0 and math.copysign(1.0, violation) == 1.0


def test_a_folder_of_an_earlier_spelling_still_reads_replays_and_compares(tmp_path: Path) -> None:
    """A run whose summary.json holds the objective's and the limits' keys in ``ik`` (as
    folders written before they had entries of their own do) reads in today's spelling: its
    experiment rebuilds for the replay, and it takes its row in a metrics table."""
    import json

    from prrr_pin.app.outputs import recorded
    from prrr_pin.app.results import read_run, write_metrics_table

    config, _ = load_config(ROOT / "configs" / "case2_smooth.yaml")
    config = config.model_copy(update={"trajectory": config.trajectory.model_copy(
        update={"duration": 0.05})})
    run_experiment(config, out_dir=tmp_path / "old")
    summary_file = tmp_path / "old" / "summary.json"
    summary = json.loads(summary_file.read_text())
    today = dict(summary["config"])
    summary["config"] = {key: value for key, value in today.items()
                         if key not in ("objective", "limits")}
    summary["config"]["ik"] = {"method": "prioritized", "K": 10.0, "wt": 300.0,
                               "metric": "mass", "wk": 1.0, "wp": 0.5, "qddot_max": 5.0,
                               "scaling": "smooth", "singular_tol": 1e-4}
    summary_file.write_text(json.dumps(summary))
    read = read_run(tmp_path / "old")[1]
    assert parse_config(read["config"], "old").model_dump(mode="json") == today
    assert recorded(tmp_path / "old").recording.n_steps == 50
    write_metrics_table(tmp_path, [("old", read)])
    assert "| old | prioritized | mass | 0.5 |" in (tmp_path / "metrics.md").read_text()


def test_a_collision_runs_clearance_is_written_read_back_and_summarised(tmp_path: Path) -> None:
    """floor_circle over its first 4.5 s (down to the floor and along it): the clearance's
    arrays round-trip through trajectory.npz, and its summary figures are those of the arrays
    counted here one sample at a time."""
    rec, summary = run_experiment("prrr:floor_circle", tmp_path / "run", plots=False,
                                  replay=False, settings={"trajectory.duration": 4.5})
    back, _ = read_run(tmp_path / "run")
    near, read = rec.clearance, back.clearance
    for name in ("least_distance", "closest_pair", "active_rows", "pair_names"):
        assert (getattr(read, name) == getattr(near, name)).all(), name
    assert (read.safety_distance, read.influence_distance) == (0.02, 0.1)
    got = summary["metrics"]["collision"]
    least = near.least_distance.tolist()
    k = least.index(min(least))
    assert got["least_distance"] == least[k]
    assert got["closest_pair"] == near.pair_names[near.closest_pair[k]] == "link3_0 - floor"
    assert got["least_distance_time"] == rec.t[k]
    assert got["start_distance"] == least[0]
    assert got["steps_within_safety"] == sum(d < 0.02 for d in least[1:])
    assert got["steps_in_penetration"] == sum(d < 0.0 for d in least[1:]) == 0
    assert got["active_rows_max"] == max(near.active_rows.tolist()) > 0
    assert got["pairs"] == 4
    assert not any("convex hulls" in note for note in summary["notes"])  # boxes, no mesh


def test_trajectory_npz_holds_what_np_savez_writes(tmp_path: Path) -> None:
    """A collision run's arrays (floats, int8 statuses, strings, the clearance's scalars), a
    strided view and an F-ordered copy: the same zip members in the same order as np.savez
    gives them, each .npy byte for byte (the zip's own timestamps aside); the run folder's
    trajectory.npz holds its arrays so."""
    rec, summary = run_experiment("prrr:floor_circle", tmp_path / "run", plots=False,
                                  replay=False, settings={"trajectory.duration": 0.3})
    arrays = run_arrays(rec, summary)
    more = arrays | {"strided": rec.q[:, 1:3], "fortran": np.asfortranarray(rec.qdot)}

    def members(data: bytes) -> list[tuple[str, bytes]]:
        with zipfile.ZipFile(io.BytesIO(data)) as zf:
            return [(name, zf.read(name)) for name in zf.namelist()]

    for given, ours in ((more, io.BytesIO()), (arrays, None)):
        theirs = io.BytesIO()
        np.savez(theirs, **given)
        if ours is None:
            written = (tmp_path / "run" / "trajectory.npz").read_bytes()
        else:
            save_npz(ours, given)
            written = ours.getvalue()
        assert members(written) == members(theirs.getvalue())

