"""The sweep benchmark of docs/benchmarks.md, ``python benchmarks/sweep_bench.py``: how many
points a second a sweep runs on two Dask workers keeping the table only and keeping the arrays,
against the same points in one process (``simulate_many`` on one and two threads, and the
whole of it there: build, runs, rows), the cluster's start, and the client's resident memory
through a long sweep.

Every point is the paper's drift-corrected circle (``configs/drift_corrected.yaml``) cut to
``--steps`` steps, with its own task weight. Sweep rates are over the points, from the cluster
up to the last row stored (the wall time of the whole call, start and stop included, is given
beside them).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import yaml

from prrr_pin.app.outputs import run_metrics
from prrr_pin.app.sweep import Point, cluster, load_sweep, row_of, run_sweep
from prrr_pin.config import RobotConfig, config_of, read_yaml
from prrr_pin.experiment import Experiment, build, load_robot, simulate_many

ROOT = Path(__file__).resolve().parents[1]


def rss_mb() -> float:
    """This process's resident memory [MB] (Linux)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def sweep_points(folder: Path, n: int, steps: int) -> list[Point]:
    data = yaml.safe_load((ROOT / "configs" / "drift_corrected.yaml").read_text())
    data["robot"]["urdf"] = str(ROOT / "urdf" / "prrr.urdf")
    data["trajectory"]["duration"] = steps * data["trajectory"]["dt"]
    (folder / "base.yaml").write_text(yaml.safe_dump(data))
    weights = [10.0 + 10.0 * k for k in range(n)]
    (folder / "sweep.yaml").write_text(yaml.safe_dump(
        {"base": "base.yaml", "grid": {"ik.wt": weights}}))
    return load_sweep(folder / "sweep.yaml")


def in_one_process(points: list[Point], threads: int) -> tuple[float, float]:
    """(simulate_many's wall time alone, the best of two; the wall time of build, runs and
    rows) [s], each base read and validated once, its robot loaded once, and each point built
    reusing the parts of the one before it, as on a sweep's worker."""
    start = time.perf_counter()
    read = {base: read_yaml(Path(base)) for base in {p.base for p in points}}
    bases = {base: config_of(data, Path(base)) for base, (data, _) in read.items()}
    robots: dict[str, tuple] = {}

    def robot(section: RobotConfig) -> tuple:
        key = section.model_dump_json()
        if key not in robots:
            robots[key] = load_robot(section)
        return robots[key][0], robots[key][1].copy()

    exps: list[Experiment] = []
    for p in points:
        config = config_of(read[p.base][0], Path(p.base), p.settings, base=bases[p.base])
        exps.append(build(config, robots=robot, reusing=exps[-1] if exps else None))
    built = time.perf_counter()
    recs = simulate_many(exps, threads)
    ran = time.perf_counter()
    for point, exp, rec in zip(points, exps, recs, strict=True):
        row_of(point, run_metrics(exp, rec, 0.0))
    whole = time.perf_counter() - start
    again = time.perf_counter()  # simulate_many again: the best of two (the machine's noise)
    simulate_many(exps, threads)
    return min(ran - built, time.perf_counter() - again), whole


def swept(points: list[Point], out: Path, keep: str, workers: int,
          samples: list[tuple[int, float]] | None = None
          ) -> tuple[float, float, list[dict]]:
    """(wall time [s] of the whole call, of its points: from the cluster up to the last row
    stored, the rows)."""
    up, last = [0.0], [0.0]

    def on_done(done: int, total: int) -> None:
        last[0] = time.perf_counter()
        if samples is not None and (done % max(1, total // 10) < 50 or done == total):
            samples.append((done, rss_mb()))

    def said(text: str) -> None:
        if text.startswith("dask:"):  # the cluster is up
            up[0] = time.perf_counter()

    start = time.perf_counter()
    result = run_sweep(points, out, keep, workers=workers, say=said, on_done=on_done)
    assert len(result.rows) == len(points), "a point is missing"
    assert all(row["status"] == "done" for row in result.rows), "a point failed"
    return time.perf_counter() - start, last[0] - up[0], result.rows


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    args.add_argument("--points", type=int, default=2000, help="points of the throughput runs")
    args.add_argument("--steps", type=int, default=500, help="steps of each point")
    args.add_argument("--memory-points", type=int, default=10000,
                      help="points of the memory run, the table kept (0: skip it)")
    options = args.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        points = sweep_points(folder, options.points, options.steps)
        n = len(points)
        in_one_process(points[:20], 1)  # warm
        start = time.perf_counter()
        with cluster(2, None):
            pass
        startup = time.perf_counter() - start
        rows = []
        for steps in (5000,):  # the threads' gain on longer runs
            longer = sweep_points(folder, 200, steps)
            one, two = (in_one_process(longer, threads)[0] for threads in (1, 2))
            scaling = f"{steps} steps: simulate_many on 2 threads {one / two:.2f}x one thread"
        points = sweep_points(folder, options.points, options.steps)
        for threads in (1, 2):
            alone, whole = in_one_process(points, threads)
            rows.append((f"one process, simulate_many, {threads} thread{'s' * (threads > 1)}",
                         alone, n / alone, "-"))
            rows.append((f"one process, build + simulate_many({threads}) + rows", whole,
                         n / whole, "-"))
        on_worker = {}
        for keep in ("table", "arrays"):
            wall, running, table = swept(points, folder / f"sweep-{keep}", keep, 2)
            rows.append((f"sweep, 2 workers, --keep {keep}", running, n / running,
                         f"{wall:.2f}"))
            on_worker[keep] = sum(row["point_time_s"] for row in table) / n
        print(f"{n} points of {options.steps} steps (drift_qp on the PRRR); the local "
              f"cluster's start and stop: {startup:.2f} s\n")
        print("| run | wall [s] | points/s | whole call [s] |")
        print("|---|---|---|---|")
        for name, wall, rate, call in rows:
            print(f"| {name} | {wall:.2f} | {rate:.0f} | {call} |")
        print(f"\n{scaling}; {options.steps} steps: {rows[0][1] / rows[2][1]:.2f}x")
        print(f"\na point on its worker, from its settings to its row: "
              f"{1e3 * on_worker['table']:.2f} ms with --keep table, "
              f"{1e3 * on_worker['arrays']:.2f} ms with its files made; in one process, "
              f"build, run and row: {1e3 * rows[1][1] / n:.2f} ms")
        if options.memory_points:
            (folder / "many").mkdir()
            many = sweep_points(folder / "many", options.memory_points, options.steps)
            samples: list[tuple[int, float]] = []
            before = rss_mb()
            wall, _, table = swept(many, folder / "many" / "out", "table", 2, samples)
            print(f"\n{len(table)} points of {options.steps} steps, --keep table, 2 workers: "
                  f"{wall:.1f} s, {len(many) / wall:.0f} points/s; every point in the table; "
                  "client resident memory [MB]:\n")
            print("| points done | before | " + " | ".join(str(d) for d, _ in samples) + " |")
            print("|---|---|" + "---|" * len(samples))
            print(f"| MB | {before:.0f} | " + " | ".join(f"{m:.0f}" for _, m in samples) + " |")
            after_100 = next(m for d, m in samples if d >= 100)
            print(f"\nfrom the 100th point to the last: {samples[-1][1] - after_100:+.1f} MB")


if __name__ == "__main__":
    main()
