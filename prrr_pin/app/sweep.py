"""Parameter sweeps on Dask: a sweep file names its base experiments and its points (a grid,
seeded random samples, an explicit list), each point the base with ``--set``-style settings.
Every point is checked before anything runs; each runs as a normal experiment into
``DIR/runs/<point>/`` on a Dask cluster (a LocalCluster of worker processes, or a running
scheduler), and the sweep's table holds a row per point (:mod:`prrr_pin.app.sweep_table`).

A point is done when its summary is written and the run was not interrupted; a rerun into the
same folder runs only the points not done, and Ctrl-C keeps every point done."""

from __future__ import annotations

import asyncio
import contextlib
import hashlib
import itertools
import json
import logging
import math
import os
import resource
import shutil
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Field, Strict

from ..config import read_yaml, validated
from ..errors import ConfigError, PrrrPinError, first_line
from ..extras import EXTRAS, require
from ..schema import FiniteFloat, PositiveFloat, Section, Text
from . import shipped
from .outputs import Products, prepare, run_experiment
from .results import ResultsError, flat_metrics

#: what a sweep's folder holds: the runs, the table, the figure and the Pareto table
WRITTEN = frozenset({"runs", "sweep.parquet", "sweep.csv", "pareto.png", "sweep.md"})


class RandomPoints(Section):
    n: Annotated[int, Strict(), Field(ge=1)]
    """How many points to draw."""
    seed: Annotated[int, Strict()] = 0
    """The generator's seed: the same seed draws the same points."""
    uniform: dict[Text, tuple[FiniteFloat, FiniteFloat]] = Field(default_factory=dict)
    """Keys drawn uniformly between two bounds."""
    log_uniform: dict[Text, tuple[PositiveFloat, PositiveFloat]] = Field(default_factory=dict)
    """Keys drawn uniformly in their logarithm between two positive bounds (weights, gains)."""


class SweepConfig(Section):
    base: Text | list[Text]
    """The experiment file (relative to the sweep file, or prrr:NAME), or a list of them:
    every point is run on each."""
    grid: dict[Text, Annotated[list[Any], Field(min_length=1)]] = Field(default_factory=dict)
    """Dotted keys and their values: every combination is a point."""
    random: RandomPoints | None = None
    """Seeded random points."""
    points: list[dict[Text, Any]] = Field(default_factory=list)
    """Explicit points, each a mapping of dotted keys to values."""


@dataclass(frozen=True)
class Point:
    """One run of a sweep: a base experiment with ``settings`` (dotted key -> value)."""

    id: str  #: its folder's name under ``DIR/runs``: the base's name and a digest
    base: str  #: the experiment file (absolute; a shipped one for prrr:NAME)
    settings: dict[str, Any]


def load_sweep(path: Path) -> list[Point]:
    """The points of a sweep file, each once, in order: per base, the grid, the random
    points, the explicit ones. Raises ConfigError."""
    data, _ = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping with base and grid, random or points")
    if "base" not in data and {"robot", "ik"} <= set(data):
        raise ConfigError(f"{path}: an experiment file, not a sweep (name it in a sweep's "
                          "base, or run it: prrr-pin run)")
    sweep = validated(SweepConfig, data, str(path))
    bases = [sweep.base] if isinstance(sweep.base, str) else sweep.base
    settings = [dict(zip(sweep.grid, values, strict=True))
                for values in itertools.product(*sweep.grid.values())] if sweep.grid else []
    if sweep.random is not None:
        settings += _draw(sweep.random)
    settings += [dict(point) for point in sweep.points]
    if not settings:
        settings = [{}]  # the base as it is
    points: dict[str, Point] = {}
    for base in bases:
        where = shipped.config_path(base if base.startswith(shipped.PREFIX)
                                    else path.parent / base)
        if not where.is_file():
            raise ConfigError(f"{path}: base: {base}: no such file (relative to the sweep file)")
        for values in settings:
            point = _point(base, str(where.resolve()), values)
            points.setdefault(point.id, point)
    return list(points.values())


def _draw(spec: RandomPoints) -> list[dict[str, Any]]:
    rng = np.random.default_rng(spec.seed)
    drawn = []
    for _ in range(spec.n):
        point = {key: float(rng.uniform(lo, hi)) for key, (lo, hi) in spec.uniform.items()}
        point |= {key: float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
                  for key, (lo, hi) in spec.log_uniform.items()}
        drawn.append(point)
    return drawn


def _point(written: str, base: str, settings: dict[str, Any]) -> Point:
    # the id depends on what the point is (its base as the sweep file names it, its
    # settings), not on its place in the file or the folder the sweep runs from: a rerun of
    # an edited sweep still finds the points it has done
    digest = hashlib.sha1(json.dumps([written, settings], sort_keys=True).encode()).hexdigest()
    return Point(f"{Path(base).stem}-{digest[:10]}", base, settings)


def row_of(point: Point, summary: dict[str, Any] | None, error: str = "",
           worker: str = "") -> dict[str, Any]:
    """The table's row of a point: id, base, its settings (a column per dotted key),
    ``status`` (done, or failed with the one-line ``error``), ``worker`` and every metric of
    its summary (:func:`prrr_pin.app.results.flat_metrics`); :func:`run_point` adds
    ``point_time_s``, the point's whole time on its worker [s] (check, run, files), and
    ``worker_peak_mb``, the worker's peak resident memory after it [MB]."""
    row: dict[str, Any] = {"point": point.id, "base": point.base}
    row |= {key: _cell(value) for key, value in point.settings.items()}
    row |= {"status": "failed" if summary is None else "done", "error": error,
            "worker": worker}
    if summary is not None:
        row |= flat_metrics(summary)
    return row


def _cell(value: Any) -> Any:
    """A setting as a table cell: a number or a string as it is, anything else as JSON."""
    return value if isinstance(value, int | float | str | bool) else json.dumps(value)


def _worker() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):  # not on a Dask worker
        return f"local-{os.getpid()}"


def run_point(point: Point, run_dir: str, products: Products) -> dict[str, Any]:
    """Run one point into ``run_dir`` (on a Dask worker): its table row. A run that cannot
    be made is a failed row, never an exception."""
    worker, start = _worker(), time.perf_counter()
    try:
        _, summary = run_experiment(
            point.base, run_dir, plots=products.plots, replay=products.replay,
            settings=point.settings, extra={"sweep": {"point": point.id, "worker": worker}})
    except PrrrPinError as exc:
        return row_of(point, None, str(exc), worker)
    return row_of(point, summary, worker=worker) | {"point_time_s": time.perf_counter() - start,
                                                    "worker_peak_mb": _peak_mb()}


def _peak_mb() -> float:
    """The largest resident memory of this process so far [MB] (a worker's growth, point by
    point)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1e6 if sys.platform == "darwin" else peak / 1e3  # bytes there, KiB else


def finished(run_dir: Path) -> dict[str, Any] | None:
    """The summary of a point's folder if the point is done: its summary written, the run
    not interrupted."""
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    return None if summary.get("interrupted", True) else summary


def check_folder(out: Path) -> None:
    """Refuse a sweep folder that is a file or holds what prrr_pin does not write there.
    Raises ResultsError."""
    if out.exists() and not out.is_dir():
        raise ResultsError(f"{out}: is a file, not a folder for a sweep")
    entries = list(out.iterdir()) if out.is_dir() else []
    foreign = [p for p in entries if p.name not in WRITTEN
               and not (p.name.startswith(".") and p.name.endswith(".tmp"))]
    if foreign:
        raise ResultsError(f"{out}: holds {foreign[0]}, which a sweep did not write "
                           "(pick a new folder, or the folder of the same sweep to resume)")
    new = [folder for folder in (out / "runs", out, *out.parents) if not folder.exists()]
    try:
        (out / "runs").mkdir(parents=True, exist_ok=True)
        probe = out / "runs" / ".probe"
        probe.write_bytes(b"prrr_pin")
        probe.unlink()
    except OSError as exc:
        raise ResultsError(f"{out}: cannot write a sweep here ({exc.strerror or exc})"
                           ) from None
    finally:  # the folders the probe made go: the runs make them again
        for folder in new:
            with contextlib.suppress(OSError):
                folder.rmdir()
    for stale in (out / "runs").glob(".*.partial-*"):  # a run cut off by an earlier stop
        shutil.rmtree(stale, ignore_errors=True)


#: how long a sweep waits for a scheduler given by its address [s], by default
CONNECT_TIMEOUT = 10.0


@contextmanager
def cluster(workers: int | None, scheduler: str | None,
            timeout: float | None = None) -> Iterator[Any]:
    """A Dask client: on the scheduler at ``scheduler`` (reached within ``timeout`` seconds,
    default :data:`CONNECT_TIMEOUT`),
    or on a LocalCluster of ``workers`` processes (default: one per core), one thread each (a
    step is single-threaded). Raises PrrrPinError where the scheduler cannot be reached."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        timeout = CONNECT_TIMEOUT if timeout is None else timeout
        try:
            client = Client(scheduler, timeout=timeout)
        except (ValueError, TypeError) as exc:
            raise PrrrPinError(f"--scheduler {scheduler}: not a scheduler's address, such as "
                               f"tcp://host:8786 ({first_line(exc)})") from None
        except OSError as exc:  # refused, timed out
            raise PrrrPinError(f"--scheduler {scheduler}: no Dask scheduler reached within "
                               f"{timeout:g} s ({first_line(exc)})") from None
        with client:
            yield client
        return
    import dask

    n = workers or os.cpu_count() or 1
    # no statistical profiler in the workers (the dashboard's Profile page): it samples every
    # thread's stack each 10 ms and keeps the samples, 1.3 MB a point of a sweep with figures
    # (docs/benchmarks.md)
    nanny = logging.getLogger("distributed.nanny")  # the nannies run in the client's process
    nanny.addFilter(_not_teardown)
    try:
        with dask.config.set({"distributed.worker.profile.enabled": False}), LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR, preload=[__name__],
        ) as local, Client(local) as client:
            yield client
    finally:
        nanny.removeFilter(_not_teardown)


def dask_setup(worker: Any) -> None:
    """Dask's preload hook, run in each worker process of the local cluster as it starts:
    Ctrl-C at a terminal reaches every process of the group, and the client alone stops a
    sweep (a worker's KeyboardInterrupt would print a traceback and cut its run short)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging.getLogger("distributed.worker").addFilter(_not_teardown)


def _not_teardown(record: logging.LogRecord) -> bool:
    """False for a local cluster's report, logged with its traceback, of the cluster being
    torn down: a worker's OSError (the scheduler, in the client's process, is gone only while
    the client stops the sweep), or a nanny's CancelledError (a worker ended by SIGTERM or
    SIGHUP on the process group, whose nanny was still unregistering it as the cluster
    closed)."""
    error = record.exc_info[1] if record.exc_info else None
    return not isinstance(error, OSError | asyncio.CancelledError)


@dataclass
class SweepRun:
    """What a sweep did: a row per point done or failed (none for the points that an
    interruption left unrun)."""

    rows: list[dict[str, Any]]
    skipped: int  #: points done by an earlier run of the same sweep
    interrupted: bool


def run_sweep(
    points: list[Point], out: Path, products: Products, workers: int | None = None,
    scheduler: str | None = None, say: Callable[[str], None] = print,
    on_done: Callable[[int, int], None] | None = None, timeout: float | None = None,
) -> SweepRun:
    """Check every point, then run those not done on a Dask cluster; ``say`` reports the
    invalid points and the dashboard, ``on_done(finished, total)`` counts the points as they
    end; ``timeout`` [s] bounds the wait for ``scheduler``. Raises PrrrPinError before
    anything runs (a folder that cannot take the sweep, a missing extra, a scheduler not
    reached)."""
    require("sweep", [("sweep", module, "") for module in EXTRAS["sweep"]])
    check_folder(out)
    rows, pending, skipped = [], [], 0
    for point in points:
        row = _done_row(point, out)
        if row is not None:
            rows.append(row)
            skipped += 1
            continue
        try:
            prepare(point.base, products, point.settings)
        except PrrrPinError as exc:
            say(f"point {point.id}: {exc}")
            rows.append(row_of(point, None, str(exc)))
            continue
        pending.append(point)
    if not pending:
        return SweepRun(rows, skipped, False)
    from distributed import as_completed

    interrupted = False
    with cluster(workers, scheduler, timeout) as client:
        say(f"dask: {len(client.scheduler_info()['workers'])} workers, dashboard at "
            f"{client.dashboard_link}")
        futures = {client.submit(run_point, point, str(out / "runs" / point.id), products,
                                 key=f"point-{point.id}", pure=False): point
                   for point in pending}
        done = 0
        try:
            for future in as_completed(futures):
                point = futures[future]  # pending until its row is in: a stop while its
                try:  # result comes back leaves it to the folder's summary below
                    row = future.result()
                except Exception as exc:  # a bug in a run: a failed point, not a stop
                    row = row_of(point, None, f"{type(exc).__name__}: {first_line(exc)}")
                rows.append(row)
                del futures[future]
                future.release()
                done += 1
                if on_done is not None:
                    on_done(done, len(pending))
        except KeyboardInterrupt:
            interrupted = True
            client.cancel(list(futures))
    # a point whose run was written as the sweep stopped is done all the same (once: a stop
    # between its row and its removal from the pending ones leaves it in both)
    tabulated = {row["point"] for row in rows}
    rows += [row for point in futures.values() if point.id not in tabulated
             and (row := _done_row(point, out)) is not None]
    return SweepRun(rows, skipped, interrupted)


def _done_row(point: Point, out: Path) -> dict[str, Any] | None:
    """The row of a point done in ``out``, from its summary; None if it is not done."""
    summary = finished(out / "runs" / point.id)
    if summary is None:
        return None
    return row_of(point, summary, worker=summary.get("sweep", {}).get("worker", ""))

