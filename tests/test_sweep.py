"""Sweeps on Dask: the table holds what the same points give run one by one with --set, the
points run in several worker processes, an invalid point fails alone, an interrupted sweep
resumes with only the missing points, and the Pareto front is the non-dominated set."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import ROOT

from prrr_pin.app.cli import main
from prrr_pin.app.outputs import Products, prepare, run_metrics
from prrr_pin.app.results import flat_metrics, read_run
from prrr_pin.app.sweep import _checked, _not_teardown, load_sweep, run_batch
from prrr_pin.app.sweep_table import pareto_mask
from prrr_pin.config import config_of
from prrr_pin.experiment import build

GRID = {"ik.wt": [100.0, 1000.0], "objective.1.wp": [0.0, 0.25, 0.5]}


def short_base(folder: Path, duration: float = 0.3) -> Path:
    data = yaml.safe_load((ROOT / "configs" / "drift_corrected.yaml").read_text())
    data["robot"]["urdf"] = str(ROOT / "urdf" / "prrr.urdf")
    data["trajectory"]["duration"] = duration
    path = folder / "base.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def sweep_file(folder: Path, **body) -> Path:
    path = folder / "sweep.yaml"
    path.write_text(yaml.safe_dump({"base": "base.yaml", **body}))
    return path


def timeless(metrics: dict) -> dict:
    """The metrics that do not depend on how fast the machine was."""
    return {k: v for k, v in metrics.items() if "time" not in k and "_us" not in k}


def test_the_table_is_what_the_points_give_one_by_one(tmp_path, capsys) -> None:
    short_base(tmp_path)
    sweep = sweep_file(tmp_path, grid=GRID, points=[{"ik.wt": -1.0}])
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "2",
                 "--quiet"]) == 3  # one point failed
    err = capsys.readouterr().err
    assert "ik.wt: Input should be greater than 0 (got -1.0)" in err
    table = pd.read_parquet(out / "sweep.parquet")
    csv = pd.read_csv(out / "sweep.csv")
    assert list(csv.columns) == list(table.columns) and list(csv.point) == list(table.point)
    done, failed = table[table.status == "done"], table[table.status == "failed"]
    assert len(done) == 6 and len(failed) == 1
    assert failed.iloc[0]["error"].endswith("ik.wt: Input should be greater than 0 (got -1.0)")
    assert done["worker"].nunique() >= 2  # two worker processes ran points
    for _, row in done.iterrows():
        single = tmp_path / "single" / row["point"]
        wt, wp = row["ik.wt"], row["objective.1.wp"]
        assert main(["run", str(tmp_path / "base.yaml"), "--set", f"ik.wt={wt}", "--set",
                     f"objective.1.wp={wp}", "--out", str(single), "--quiet", "--no-plots",
                     "--no-replay"]) == 0
        expected = timeless(flat_metrics(read_run(single)[1]["metrics"]))
        got = {k: row[k] for k in expected}
        assert got == pytest.approx(expected, rel=0, abs=0, nan_ok=True), row["point"]
        summary = read_run(out / "runs" / row["point"])[1]
        assert summary["settings"] == {"ik.wt": wt, "objective.1.wp": wp}
        assert summary["sweep"] == {"point": row["point"], "worker": row["worker"]}
    assert (out / "pareto.png").stat().st_size > 10_000
    assert "Pareto-optimal: positive work against tracking" in (out / "sweep.md").read_text()


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_an_interrupted_sweep_resumes_with_the_missing_points(tmp_path, stop) -> None:
    """Ctrl-C, or SIGTERM from a process manager, on the whole process group: the points
    done are tabulated, the cluster stopped, exit 128 + the signal's number."""
    short_base(tmp_path, duration=30.0)  # slow enough to be interrupted
    sweep = sweep_file(tmp_path, grid={"ik.wt": [30.0, 100.0, 300.0, 1000.0, 3000.0],
                                       "objective.1.wp": [0.0, 0.5]})
    out = tmp_path / "out"
    command = [sys.executable, "-m", "prrr_pin.app.cli", "sweep", str(sweep), "--out", str(out),
               "--workers", "1"]
    # its own process group, which Ctrl-C at a terminal signals whole (workers included)
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while not list((out / "runs").glob("*/summary.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(process.pid, stop)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + stop, err
    assert "Traceback" not in err and "interrupted" in err and "leaked" not in err
    first = pd.read_parquet(out / "sweep.parquet")
    assert 1 <= len(first) < 10 and set(first.status) == {"done"}
    stamps = {p: (out / "runs" / p / "summary.json").stat().st_mtime_ns for p in first.point}
    again = subprocess.run([*command, "--quiet"], capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    table = pd.read_parquet(out / "sweep.parquet")
    assert len(table) == 10 and set(table.status) == {"done"}
    assert {p: (out / "runs" / p / "summary.json").stat().st_mtime_ns
            for p in first.point} == stamps  # the finished points did not run again
    assert not list((out / "runs").glob(".*"))  # no staging folder left


def test_points_are_the_grid_the_draws_and_the_list_each_once(tmp_path) -> None:
    short_base(tmp_path)
    sweep = sweep_file(tmp_path, grid=GRID, points=[{"ik.wt": 100.0, "objective.1.wp": 0.0}],
                       random={"n": 4, "seed": 3, "uniform": {"objective.1.wp": [0, 1]},
                               "log_uniform": {"ik.wt": [10, 1.0e4]}})
    points = load_sweep(sweep)
    assert len(points) == 6 + 4  # the explicit point is a grid point: once
    drawn = [p.settings for p in points[6:]]
    assert all(0 <= s["objective.1.wp"] <= 1 and 10 <= s["ik.wt"] <= 1e4 for s in drawn)
    assert [p.settings for p in load_sweep(sweep)] == [p.settings for p in points]  # seeded
    assert len({p.id for p in points}) == 10


def test_the_shipped_sweep_is_valid() -> None:
    points = load_sweep(ROOT / "configs" / "sweeps" / "energy_weights.yaml")
    assert len(points) == 20
    for point in points:
        prepare(point.base, Products(plots=False, replay=False), point.settings)


def test_a_sweep_folder_with_other_files_is_refused(tmp_path, capsys) -> None:
    short_base(tmp_path)
    sweep = sweep_file(tmp_path, grid=GRID)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "notes.txt, which a sweep did not write" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "base.yaml"), "--out", str(tmp_path / "o2")]) == 2
    assert "base.yaml: an experiment file, not a sweep" in capsys.readouterr().err
    sweep.write_text("base: base.yaml\ngrid: {ik.wt: 3}\n")
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o2")]) == 2
    assert "sweep.yaml: grid.ik.wt: Input should be a valid list" in capsys.readouterr().err
    sweep.write_text("base: nope.yaml\n")
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o2")]) == 2
    assert capsys.readouterr().err == (f"prrr-pin: error: {sweep}: base: nope.yaml: no such "
                                       "file (relative to the sweep file)\n")


def test_the_pareto_front_is_the_non_dominated_points() -> None:
    rng = np.random.default_rng(0)
    x, y = rng.random(300), rng.random(300)
    x[:3], y[:3] = 0.5, 0.5  # equal points: optimal together or not at all
    best = pareto_mask(x, y)
    for i in range(x.size):  # the definition, point by point
        beaten = np.any((x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i])))
        assert best[i] == (not beaten)
    assert json.dumps(best.tolist())  # a plain mask


@pytest.mark.parametrize(("address", "said"), [
    ("tcp://127.0.0.1:1", "no Dask scheduler reached within 1 s"),
    ("notanaddress", "not a scheduler's address, such as tcp://host:8786"),
])
def test_a_scheduler_not_reached_is_one_line_and_writes_nothing(tmp_path, capsys, address,
                                                                  said) -> None:
    short_base(tmp_path)
    sweep = sweep_file(tmp_path, grid=GRID)
    out = tmp_path / "new" / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--scheduler", address,
                 "--timeout", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"prrr-pin: error: --scheduler {address}: {said}")
    assert err.count("\n") == 1 and not (tmp_path / "new").exists()


def test_a_point_with_failed_steps_is_marked_and_on_no_front(tmp_path, capsys) -> None:
    """Torque limits at 1 % of the efforts cannot hold the arm up: every step of that point
    FAILED. It is done, but marked, said, and kept off the Pareto fronts; the sweep exits 3
    as a run with FAILED steps does. A setting a point does not give shows as ``-``."""
    base = short_base(tmp_path)
    data = yaml.safe_load(base.read_text())
    data["limits"] = [{"type": "velocity"}, {"type": "position"}, {"type": "torque"}]
    base.write_text(yaml.safe_dump(data))
    sweep = sweep_file(tmp_path, points=[
        {"ik.method": "qp", "limits.2.scale": 0.01}, {"ik.wt": 100.0}, {"ik.wt": 1000.0}])
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "1",
                 "--quiet"]) == 3
    assert "3 done (1 with FAILED steps, on no front)" in capsys.readouterr().err
    table = pd.read_parquet(out / "sweep.parquet")
    assert set(table.status) == {"done"}
    stuck = table[table["status_counts.FAILED"] > 0]
    assert len(stuck) == 1 and stuck.iloc[0]["status_counts.FAILED"] == stuck.iloc[0]["steps"]
    text = (out / "sweep.md").read_text()
    point = stuck.iloc[0]["point"]
    assert f"1 of them had FAILED steps (no solution within the bounds) and are on no front: " \
        f"{point}" in text
    fronts = text.split("## ")[1:]
    assert fronts and all(point not in front for front in fronts)
    assert "nan" not in text and "| - |" in text  # ik.wt unset on a point: the base's value


def test_a_worker_s_memory_stays_flat_from_point_to_point(tmp_path) -> None:
    """60 points with their figures on one worker: its peak resident memory grows by less
    than 20 MB from the 20th point to the last (Dask's profiler, on, grew it 1.3 MB a point:
    50 MB here; benchmarks/sweep_bench.py measures 1000 points)."""
    short_base(tmp_path, duration=0.2)
    sweep = sweep_file(tmp_path, points=[{"ik.wt": 100.0 + i} for i in range(60)])
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "1", "--keep", "all",
                 "--quiet"]) == 0
    peaks = np.sort(pd.read_parquet(out / "sweep.parquet")["worker_peak_mb"].to_numpy())
    assert len(peaks) == 60 and peaks[-1] - peaks[19] < 20.0, peaks[[0, 19, -1]]


def test_a_small_sweep_s_figure_keeps_its_labels_inside(tmp_path) -> None:
    """Two points with long labels: the layout applies (matplotlib warns where it cannot),
    and each label lies inside the figure (the right one used to run off its edge)."""
    import warnings

    from prrr_pin.app.sweep_table import pareto

    settings = ["ik.wt", "objective.1.wp", "ik.K", "trajectory.dt"]
    frame = pd.DataFrame({
        "point": ["a", "b"], "base": ["base.yaml"] * 2, "ik.wt": [100.0, 1000.0],
        "objective.1.wp": [0.25, 0.5], "ik.K": [5.0, np.nan], "trajectory.dt": [0.002, np.nan],
        "status": ["done"] * 2, "tracking_error_rms": [0.011, 0.0014],
        "tracking_error_final": [0.016, 0.0017], "energy.positive_work": [3.65, 4.57],
        "energy.kinetic_integral": [0.42, 0.45]})
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*layout")  # "constrained_layout not applied"
        fig, _, done = pareto(frame, settings)
        canvas = FigureCanvasAgg(fig)
        canvas.draw()  # the layout, applied
    assert done == 2
    renderer, box = canvas.get_renderer(), fig.bbox
    texts = [t for ax in fig.axes for t in ax.texts]
    assert len(texts) == 4 and "wt=100, wp=0.25, K=5, dt=0.002" in {t.get_text() for t in texts}
    for text in texts:
        extent = text.get_window_extent(renderer)
        assert box.x0 <= extent.x0 and extent.x1 <= box.x1, text.get_text()


def test_a_local_cluster_keeps_quiet_about_its_own_teardown() -> None:
    """A worker's heartbeat to a scheduler already gone (the client stopping), and a nanny's
    unregistering cancelled or cut off as the cluster closes (its connection pool closed), are
    dropped from the terminal; their other records are kept."""
    import asyncio

    from distributed.comm.core import CommClosedError

    def record(exc: BaseException | None) -> logging.LogRecord:
        info = (type(exc), exc, None) if exc is not None else None
        return logging.LogRecord("distributed.worker", logging.ERROR, __file__, 1,
                                 "heartbeat", None, info)

    assert not _not_teardown(record(CommClosedError("Stream is closed")))
    assert not _not_teardown(record(asyncio.CancelledError()))
    assert not _not_teardown(record(RuntimeError("ConnectionPool is closed")))
    assert _not_teardown(record(RuntimeError("a bug")))
    assert _not_teardown(record(ValueError("a bug")))
    assert _not_teardown(record(None))


def _can_hide_folders() -> bool:
    """Whether this machine lets a process see a folder as empty (a mount namespace: root,
    or a user namespace)."""
    try:
        return subprocess.run(["unshare", "-m", "true"], capture_output=True,
                              timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def _apart(command: list[str], hidden: Path, cwd: Path, log: Path) -> subprocess.Popen:
    """``command`` started in a mount namespace of its own where ``hidden`` is an empty
    folder, in ``cwd``, its temporary files there too."""
    script = f'mount -t tmpfs none "{hidden}" && test ! -e "{hidden}/base.yaml" && exec "$@"'
    return subprocess.Popen(["unshare", "-m", "sh", "-c", script, "sh", *command], cwd=cwd,
                            env={**os.environ, "TMPDIR": str(cwd)}, stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True)


@pytest.mark.skipif(not _can_hide_folders(), reason="no mount namespace for the workers")
def test_workers_that_cannot_see_the_client_s_folder_run_the_whole_sweep(tmp_path) -> None:
    """A scheduler and two workers started apart from the client, each in a folder of its
    own and a mount namespace where the client's folder (the base, its URDF, the output) is
    empty: the table is complete and equal to the same points run one by one, the arrays are
    kept in the client's folder, and a rerun after a point's row and folder are gone runs
    that point alone."""
    client = tmp_path / "client"
    (client / "robot").mkdir(parents=True)
    (client / "robot" / "arm.urdf").write_bytes((ROOT / "urdf" / "prrr.urdf").read_bytes())
    data = yaml.safe_load(short_base(client).read_text())
    data["robot"]["urdf"] = "robot/arm.urdf"  # relative to the base, in the hidden folder
    (client / "base.yaml").write_text(yaml.safe_dump(data))
    sweep = sweep_file(client, grid=GRID)
    address_file = tmp_path / "scheduler.json"
    started = []
    try:
        for name, module in [("scheduler", "dask_scheduler"), ("worker", "dask_worker")]:
            own = tmp_path / name
            own.mkdir()
            extra = (["--host", "127.0.0.1", "--port", "0"] if name == "scheduler"
                     else ["--nworkers", "2", "--nthreads", "1"])
            started.append(_apart([sys.executable, "-m", f"distributed.cli.{module}",
                                   "--scheduler-file", str(address_file), "--no-dashboard",
                                   *extra],
                                  client, own, tmp_path / f"{name}.log"))
            deadline = time.monotonic() + 60
            while name == "scheduler" and not address_file.exists():
                assert time.monotonic() < deadline, (tmp_path / "scheduler.log").read_text()
                time.sleep(0.1)
        address = json.loads(address_file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=30) as probe:
            probe.wait_for_workers(2, timeout=60)
        out = client / "out"
        command = ["sweep", str(sweep), "--out", str(out), "--scheduler", address, "--quiet"]
        assert main(command) == 0
        table = pd.read_parquet(out / "sweep.parquet")
        assert len(table) == 6 and set(table.status) == {"done"}
        assert table["worker"].nunique() == 2
        for _, row in table.iterrows():
            single = tmp_path / "single" / row["point"]
            assert main(["run", str(client / "base.yaml"), "--set", f"ik.wt={row['ik.wt']}",
                         "--set", f"objective.1.wp={row['objective.1.wp']}", "--out",
                         str(single), "--quiet", "--no-plots", "--no-replay"]) == 0
            expected = timeless(flat_metrics(read_run(single)[1]["metrics"]))
            assert {k: row[k] for k in expected} == pytest.approx(expected, rel=0, abs=0)
            rec, summary = read_run(out / "runs" / row["point"])
            assert np.array_equal(rec.q, read_run(single)[0].q)
            assert summary["config"]["robot"]["urdf"] == str(client / "robot" / "arm.urdf")
        gone = table.iloc[0]["point"]
        kept = {p: (out / "runs" / p / "summary.json").stat().st_mtime_ns for p in table.point}
        for rows in (out / "rows").glob(f"{gone}-*.json"):
            rows.unlink()
        for path in sorted((out / "runs" / gone).iterdir()):
            path.unlink()
        assert main(command) == 0
        assert len(pd.read_parquet(out / "sweep.parquet")) == 6
        again = {p: (out / "runs" / p / "summary.json").stat().st_mtime_ns for p in table.point}
        assert [p for p in kept if again[p] != kept[p]] == [gone]
    finally:
        for process in started:
            os.killpg(process.pid, signal.SIGTERM)
        for process in started:
            process.wait(timeout=30)


def test_a_sweep_to_a_storage_url_keeps_its_table_and_resumes_from_it(tmp_path, capsys) -> None:
    """``--out memory://...`` (an fsspec URL: the client writes everything) with ``--keep
    table``: the table and the stored rows, no run folder; a rerun runs nothing."""
    import fsspec

    short_base(tmp_path)
    sweep = sweep_file(tmp_path, grid=GRID)
    url = f"memory://{tmp_path.name}/out"
    command = ["sweep", str(sweep), "--out", url, "--keep", "table", "--workers", "1"]
    assert main(command) == 0
    fs = fsspec.filesystem("memory")
    root = f"/{tmp_path.name}/out"
    names = {path.rsplit("/", 1)[-1] for path in fs.ls(root, detail=False)}
    assert names == {"rows", "sweep.parquet", "sweep.csv", "pareto.png", "sweep.md"}
    table = pd.read_csv(fs.open(f"{root}/sweep.csv"))
    assert len(table) == 6 and set(table.status) == {"done"}
    capsys.readouterr()
    assert main(command) == 0
    assert "6 points, 6 done, 6 of them from an earlier run" in capsys.readouterr().out
    again = pd.read_csv(fs.open(f"{root}/sweep.csv"))
    assert again["energy.positive_work"].tolist() == table["energy.positive_work"].tolist()
    assert main([*command[:-4], "--keep", "everything"]) == 2
    assert "--keep everything: one of table, arrays, all" in capsys.readouterr().err


def test_keep_all_brings_each_point_s_figures_and_replay(tmp_path) -> None:
    short_base(tmp_path)
    sweep = sweep_file(tmp_path, points=[{"ik.wt": 100.0}])
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--keep", "all", "--workers", "1",
                 "--quiet"]) == 0
    (run,) = (out / "runs").iterdir()
    assert (run / "replay.html").stat().st_size > 10_000
    assert (run / "plots" / "joint_velocities.png").is_file()
    assert read_run(run)[1]["sweep"]["point"] == run.name


def test_points_whose_settings_complete_their_base_run(tmp_path) -> None:
    """A base that is no experiment alone (its task weight below zero), each point's setting
    making it one: a worker validates such points whole, and runs them as they run alone."""
    base = yaml.safe_load(short_base(tmp_path, duration=0.05).read_text())
    base["ik"]["wt"] = -1.0
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    points = load_sweep(sweep_file(tmp_path, points=[{"ik.wt": 30.0}, {"ik.wt": 300.0}]))
    rows, pending = [], []
    bases = _checked(points, {}, "table", print, rows, pending)
    assert not rows and len(pending) == 2
    table = [row for row, _ in run_batch(pending, bases, "table")]
    assert [row["status"] for row in table] == ["done", "done"]
    for point, row in zip(pending, table, strict=True):
        exp = build(config_of(bases.read[point.base][0], Path(point.base), point.settings))
        expected = timeless(flat_metrics(run_metrics(exp, exp.run(), 0.0)))
        assert {key: row[key] for key in expected} == pytest.approx(expected, rel=0, abs=0)
