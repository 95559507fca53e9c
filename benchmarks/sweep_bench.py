"""The sweep benchmark of docs/benchmarks.md, ``python benchmarks/sweep_bench.py``: how many
points a second a sweep runs with 1 and 2 Dask workers against the same points run one after
another in one process (``run_experiment``, what ``prrr-pin run`` does, without its start-up),
the engine's cost per point, and the client's and each worker's resident memory through a
long sweep of short runs with their figures.

Every point is the paper's drift-corrected circle (``configs/drift_corrected.yaml``) cut to
``--steps`` steps, with its own task weight, written without figures or replay (the figures
cost about a second a point, which would hide the engine). Wall times include the cluster's
start and stop.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import yaml

from prrr_pin.app.outputs import Products, run_experiment
from prrr_pin.app.sweep import Point, cluster, load_sweep, run_sweep

ROOT = Path(__file__).resolve().parents[1]
PRODUCTS = Products(plots=False, replay=False)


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


def plain(points: list[Point], out: Path) -> float:
    start = time.perf_counter()
    for point in points:
        run_experiment(point.base, out / point.id, plots=False, replay=False,
                       settings=point.settings)
    return time.perf_counter() - start


def swept(points: list[Point], out: Path, workers: int,
          samples: list[tuple[int, float]] | None = None,
          products: Products = PRODUCTS) -> list[dict]:
    def on_done(done: int, total: int) -> None:
        if samples is not None and (done % max(1, total // 10) == 0 or done == total):
            samples.append((done, rss_mb()))

    start = time.perf_counter()
    result = run_sweep(points, out, products, workers=workers, say=lambda text: None,
                       on_done=on_done)
    assert all(row["status"] == "done" for row in result.rows), "a point failed"
    on_workers.append(sum(row["point_time_s"] for row in result.rows) / len(result.rows))
    walls.append(time.perf_counter() - start)
    return result.rows


on_workers: list[float] = []  #: each sweep's mean time of a point on its worker [s]
walls: list[float] = []  #: each sweep's wall time [s]


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    args.add_argument("--points", type=int, default=40, help="points of the throughput runs")
    args.add_argument("--steps", type=int, default=500, help="steps of each point")
    args.add_argument("--memory-points", type=int, default=1000,
                      help="points of the memory run (0: skip it)")
    options = args.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        points = sweep_points(folder, options.points, options.steps)
        run_experiment(points[0].base, folder / "warm", plots=False, replay=False)
        times = {"plain, one process": plain(points, folder / "plain")}
        for workers in (1, 2):
            swept(points, folder / f"sweep{workers}", workers)
            times[f"sweep, {workers} worker{'s' * (workers > 1)}"] = walls[-1]
        n = len(points)
        print(f"{n} points of {options.steps} steps (drift_qp on the PRRR), no figures\n")
        print("| run | wall [s] | points/s | per point [ms] | a point on its worker [ms] |")
        print("|---|---|---|---|---|")
        inside = ["-", *(f"{1e3 * t:.0f}" for t in on_workers)]
        for (name, wall), mean in zip(times.items(), inside, strict=True):
            print(f"| {name} | {wall:.2f} | {n / wall:.2f} | {1e3 * wall / n:.0f} | {mean} |")
        start = time.perf_counter()
        with cluster(1, None):
            pass
        startup = time.perf_counter() - start
        per_point = 1e3 * times["sweep, 1 worker"] / n
        rest = per_point - 1e3 * startup / n - 1e3 * on_workers[0]
        print(f"\nof a point's {per_point:.0f} ms with 1 worker: {1e3 * on_workers[0]:.0f} on the "
              f"worker (the same point took {1e3 * times['plain, one process'] / n:.0f} in one "
              f"process), {1e3 * startup / n:.0f} the cluster's start and stop "
              f"({startup:.2f} s), {rest:.0f} the client's check of the point and Dask's "
              "dispatch")
        if options.memory_points:
            (folder / "many").mkdir()
            many = sweep_points(folder / "many", options.memory_points, 100)
            samples: list[tuple[int, float]] = []
            before = rss_mb()
            rows = swept(many, folder / "many" / "out", 2, samples,
                         Products(plots=True, replay=False))
            wall = walls[-1]
            print(f"\n{len(many)} points of 100 steps with their figures, 2 workers: {wall:.1f} "
                  f"s, {len(many) / wall:.1f} points/s; client resident memory [MB]:\n")
            print("| points done | " + " | ".join(str(d) for d, _ in samples) + " |")
            print("|---|" + "---|" * len(samples))
            print(f"| before: {before:.0f} | " + " | ".join(f"{m:.0f}" for _, m in samples)
                  + " |")
            print("\neach worker's peak resident memory [MB] (it only grows: sorted, its n-th "
                  "value is the peak after its n-th point):\n")
            print("| worker | points | after 10 | after 100 | after the last | growth from the "
                  "100th |")
            print("|---|---|---|---|---|---|")
            for worker in sorted({row["worker"] for row in rows}):
                peaks = sorted(row["worker_peak_mb"] for row in rows if row["worker"] == worker)
                at = peaks[min(99, len(peaks) - 1)]
                print(f"| {worker} | {len(peaks)} | {peaks[min(9, len(peaks) - 1)]:.0f} | "
                      f"{at:.0f} | {peaks[-1]:.0f} | {peaks[-1] - at:.1f} |")


if __name__ == "__main__":
    main()
