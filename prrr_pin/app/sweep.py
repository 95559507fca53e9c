"""Parameter sweeps on Dask: a sweep file names its base experiments and its points (a grid,
seeded random samples, an explicit list), each point the base with ``--set``-style settings.
Every point is checked before anything runs; the points run in batches on a Dask cluster (a
LocalCluster of worker processes, or a running scheduler) whose workers need nothing of the
client's disk: what the points read travels through Dask, once per worker, and each worker
keeps the robots it loaded, each base's config and its last point's parts, which the next
point's build takes where its settings leave them as they were. Their rows, and the files a
sweep keeps of each point (``--keep``: the row alone, the run's arrays, or its figures and
replay too), come back the same way; the client writes them to its folder or a storage URL
(``DIR/runs/<point>/``), and the sweep's table holds a row per point
(:mod:`prrr_pin.app.sweep_table`).

A point is done when its row is stored (with its run folder whole where files are kept); a
rerun into the same folder runs only the points not done, and Ctrl-C keeps every point done."""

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
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Field, Strict

from .. import interrupts
from ..config import (
    ExperimentConfig,
    RobotConfig,
    config_of,
    config_text,
    read_yaml,
    validated,
)
from ..errors import ConfigError, InputError, PrrrPinError, first_line
from ..experiment import Experiment, build, load_robot
from ..extras import EXTRAS, require
from ..robot import Robot
from ..schema import FiniteFloat, PositiveFloat, Section, Text
from . import shipped
from .bundle import Bundle, files_read, paths_in, sections_moved
from .outputs import Products, run_metrics, summarize, write_results
from .results import ResultsError, flat_metrics, run_files
from .store import Store

#: what a sweep's folder holds: the runs, the rows as they came, the table, the figure and
#: the Pareto table
WRITTEN = frozenset({"runs", "rows", "sweep.parquet", "sweep.csv", "pareto.png", "sweep.md"})
#: what a sweep keeps of each point (--keep): its row alone; its run folder's arrays,
#: summary and config; those and its figures and replay
KEEPS = ("table", "arrays", "all")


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


def row_of(point: Point, metrics: dict[str, Any] | None, error: str = "",
           worker: str = "") -> dict[str, Any]:
    """The table's row of a point: id, base, its settings (a column per dotted key),
    ``status`` (done, or failed with the one-line ``error``), ``worker`` and every metric of
    its run (its summary's ``metrics``, :func:`prrr_pin.app.results.flat_metrics`); None for
    a point that failed; :func:`run_batch` adds
    ``point_time_s``, the point's whole time on its worker [s] (check, run, files), and
    ``worker_peak_mb``, the worker's peak resident memory after it [MB]."""
    row: dict[str, Any] = {"point": point.id, "base": point.base}
    row |= {key: _cell(value) for key, value in point.settings.items()}
    row |= {"status": "failed" if metrics is None else "done", "error": error,
            "worker": worker}
    if metrics is not None:
        row |= flat_metrics(metrics)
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


@dataclass(frozen=True)
class Bases:
    """What every point of a sweep reads, sent once to each worker: each base experiment
    file's parsed content and text, and the files the points' configs read
    (:class:`~prrr_pin.app.bundle.Bundle`)."""

    read: dict[str, tuple[Any, str]]  #: base -> (its parsed YAML, its text)
    files: Bundle


#: per worker process: the robots loaded (by their ``robot`` section, its files by
#: content), a few at a time
_ROBOTS: dict[str, tuple[Robot, np.ndarray]] = {}
#: how many robots, and how many bases, a worker keeps
_KEPT = 8


@dataclass
class _Base:
    """What a worker keeps of a base experiment: its parsed file (``data``, the object the
    sweep sent), its config, whose sections a point's settings leave alone the point's config
    takes (:func:`~prrr_pin.config.config_of`), those sections placed in the worker's bundle,
    and the last point's experiment, whose parts the next point's build takes where it
    builds them from the same inputs (:func:`~prrr_pin.experiment.build`)."""

    data: Any
    config: ExperimentConfig | None  #: None where the base alone is no experiment
    placed: dict[int, Any]
    last: Experiment | None = None


#: per worker process: the bases its points came from, by their file and the parsed file the
#: sweep sent (its identity: the entry holds it), a few at a time
_BASES: dict[tuple[str, int], _Base] = {}


def products_kept(keep: str) -> Products:
    """What a point makes besides its arrays where a sweep keeps ``keep``: the figures and
    the replay for ``all`` alone."""
    return Products(plots=keep == "all", replay=keep == "all")


def _kept_in(cache: dict[Any, Any], key: Any, make: Callable[[], Any]) -> Any:
    """``cache[key]``, made by ``make()`` where it is missing, the oldest entry dropped where
    the cache holds :data:`_KEPT` already."""
    if key not in cache:
        if len(cache) >= _KEPT:
            cache.pop(next(iter(cache)))
        cache[key] = make()
    return cache[key]


def _robot(section: RobotConfig) -> tuple[Robot, np.ndarray]:
    """The robot of a ``robot`` section and its default start, loaded once per worker."""
    robot, start = _kept_in(_ROBOTS, section.model_dump_json(), lambda: load_robot(section))
    return robot, start.copy()


def run_batch(points: list[Point], bases: Bases, keep: str) -> list[tuple[dict[str, Any],
                                                                        dict[str, bytes]]]:
    """Run points on a worker that needs no file of the client's: for each, its table row
    and the files it keeps (none for ``table``; a run folder's, by name, for ``arrays`` and
    ``all``). A point that cannot be made is a failed row, never an exception."""
    worker, root, products = _worker(), bases.files.unpacked(), products_kept(keep)
    out = []
    for point in points:
        start = time.perf_counter()
        try:
            row, files = _run_point(point, bases, root, products, keep, worker)
        except PrrrPinError as exc:
            out.append((row_of(point, None, str(exc), worker), {}))
            continue
        out.append((row | {"point_time_s": time.perf_counter() - start,
                           "worker_peak_mb": _peak_mb()}, files))
    return out


def _base(point: Point, bases: Bases, root: Path) -> _Base:
    """The worker's :class:`_Base` of a point's base, made at its first point of a sweep."""
    data, _ = bases.read[point.base]

    def made() -> _Base:
        try:
            config: ExperimentConfig | None = config_of(data, Path(point.base))
        except ConfigError:  # each point's settings complete it: validated whole
            config = None
        placed = {} if config is None else sections_moved(config,
                                                          bases.files.placed(config, root))
        return _Base(data, config, placed)

    return _kept_in(_BASES, (point.base, id(data)), made)


def _run_point(point: Point, bases: Bases, root: Path, products: Products, keep: str,
               worker: str) -> tuple[dict[str, Any], dict[str, bytes]]:
    data, text = bases.read[point.base]
    base = _base(point, bases, root)
    config = config_of(data, Path(point.base), point.settings, base=base.config)
    exp = build(bases.files.placed(config, root, base.placed), point.base, robots=_robot,
                reusing=base.last)
    base.last = exp
    products.check(exp)
    start = time.perf_counter()
    rec = exp.run()
    wall_time = time.perf_counter() - start
    if keep == "table":  # the row alone: no summary made
        return row_of(point, run_metrics(exp, rec, wall_time), worker=worker), {}
    summary = summarize(exp, rec, wall_time, point.settings,
                        config)  # its files as the client names them
    summary["sweep"] = {"point": point.id, "worker": worker}
    row = row_of(point, summary["metrics"], worker=worker)
    text = config_text(data, text, Path(point.base), point.settings)
    if not products.plots and not products.replay:
        return row, run_files(rec, summary, text, exp.robot.urdf)
    with tempfile.TemporaryDirectory(prefix="prrr_pin-point-") as scratch:
        folder = Path(scratch)
        write_results(folder, exp, rec, summary, text, Path(point.base).stem, products)
        files = {str(path.relative_to(folder)): path.read_bytes()
                 for path in sorted(folder.rglob("*")) if path.is_file()}
    files["summary.json"] = files.pop("summary.json")  # last: a folder with it is whole
    return row, files


def _peak_mb() -> float:
    """The largest resident memory of this process so far [MB] (a worker's growth, point by
    point)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1e6 if sys.platform == "darwin" else peak / 1e3  # bytes there, KiB else


def finished(text: bytes | None) -> dict[str, Any] | None:
    """A point's summary (its text, None where there is none) if the point is done: the
    run not interrupted."""
    try:
        summary = json.loads(text) if text is not None else None
    except ValueError:
        return None
    return None if not isinstance(summary, dict) or summary.get("interrupted", True) else summary


def check_folder(store: Store) -> None:
    """Refuse a sweep folder that is a file or holds what prrr_pin does not write there, or
    (a local one) cannot be written. Raises ResultsError."""
    if store.root is None:
        foreign = [name for name in store.names() if name not in WRITTEN]
        if foreign:
            raise ResultsError(f"{store}: holds {foreign[0]}, which a sweep did not write "
                               "(pick a new location, or the same sweep's to resume)")
        return
    out = store.root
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
    # the nannies run in the client's process; asyncio reports a nanny's task when the task
    # is collected, which may be after the cluster closed: its filter stays
    reporting = [logging.getLogger(name) for name in ("distributed.nanny", "distributed.utils")]
    for logger in (*reporting, logging.getLogger("asyncio")):
        logger.addFilter(_not_teardown)
    try:
        with dask.config.set({"distributed.worker.profile.enabled": False}), LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR, preload=[__name__],
        ) as local, Client(local) as client:
            yield client
    finally:
        for logger in reporting:
            logger.removeFilter(_not_teardown)


def dask_setup(worker: Any) -> None:
    """Dask's preload hook, run in each worker process of the local cluster as it starts:
    Ctrl-C at a terminal reaches every process of the group, and the client alone stops a
    sweep (a worker's KeyboardInterrupt would print a traceback and cut its run short)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging.getLogger("distributed.worker").addFilter(_not_teardown)


def _not_teardown(record: logging.LogRecord) -> bool:
    """False for a local cluster's report, logged with its traceback, of the cluster being
    torn down: a worker's OSError (the scheduler, in the client's process, is gone only while
    the client stops the sweep), or a nanny's CancelledError or "ConnectionPool is closed"
    (a worker ended by SIGTERM or SIGHUP on the process group, whose nanny was still
    unregistering it as the cluster closed)."""
    error = record.exc_info[1] if record.exc_info else None
    closed = isinstance(error, RuntimeError) and str(error) == "ConnectionPool is closed"
    return not (closed or isinstance(error, OSError | asyncio.CancelledError))


@dataclass
class SweepRun:
    """What a sweep did: a row per point done or failed (none for the points that an
    interruption left unrun)."""

    rows: list[dict[str, Any]]
    skipped: int  #: points done by an earlier run of the same sweep
    interrupted: bool


#: the most points a worker is handed at once, and how many hand-outs each worker gets at
#: least (a batch is about a sixth of a second of 500-step points: a hand-out costs the
#: client's process some 10 ms of a core, which the workers' cores share, and Ctrl-C waits
#: for nothing longer)
BATCH = 100
HANDOUTS_PER_WORKER = 4


def run_sweep(
    points: list[Point], out: str | Path, keep: str = "arrays", workers: int | None = None,
    scheduler: str | None = None, say: Callable[[str], None] = print,
    on_done: Callable[[int, int], None] | None = None, timeout: float | None = None,
) -> SweepRun:
    """Check every point, then run those not done on a Dask cluster, in batches; ``out`` is
    a folder or a storage URL (:class:`~prrr_pin.app.store.Store`), written by this process
    alone: the workers get what the points read through Dask and send back their rows and
    the files ``keep`` asks for (:data:`KEEPS`). ``say`` reports the invalid points and the
    dashboard, ``on_done(finished, total)`` counts the points as they end; ``timeout`` [s]
    bounds the wait for ``scheduler``. Raises PrrrPinError before anything runs (a folder
    that cannot take the sweep, a missing extra, a scheduler not reached)."""
    require("sweep", [("sweep", module, "") for module in EXTRAS["sweep"]])
    if keep not in KEEPS:
        raise InputError(f"--keep {keep}: one of {', '.join(KEEPS)}")
    store = Store(out)
    check_folder(store)
    done_before = _done_rows(store, keep, points)
    rows, pending = list(done_before.values()), []
    bases = _checked(points, done_before, keep, say, rows, pending)
    skipped = len(done_before)
    if not pending:
        return SweepRun(rows, skipped, False)
    from distributed import as_completed

    interrupted = False
    with cluster(workers, scheduler, timeout) as client:
        n_workers = len(client.scheduler_info()["workers"])
        say(f"dask: {n_workers} workers, dashboard at {client.dashboard_link}")
        sent = client.scatter(bases, broadcast=True, hash=True)
        size = max(1, min(BATCH, math.ceil(len(pending) / (HANDOUTS_PER_WORKER * n_workers))))
        futures = {}
        for i in range(0, len(pending), size):
            batch = pending[i : i + size]
            futures[client.submit(run_batch, batch, sent, keep, pure=False,
                                  key=f"points-{batch[0].id}-{len(batch)}")] = batch
        done = 0
        try:
            for future in as_completed(futures):
                batch = futures.pop(future)
                try:
                    outcomes = future.result()
                except Exception as exc:  # a bug in a run: failed points, not a stop
                    error = f"{type(exc).__name__}: {first_line(exc)}"
                    outcomes = [(row_of(point, None, error), {}) for point in batch]
                future.release()
                with interrupts.deferred() as stop:  # a stop waits for the batch's files
                    rows += _kept(store, outcomes)
                done += len(batch)
                if on_done is not None:
                    on_done(done, len(pending))
                if stop.requested:
                    raise KeyboardInterrupt
        except KeyboardInterrupt:
            interrupted = True
            client.cancel(list(futures))
    return SweepRun(rows, skipped, interrupted)


def _checked(points: list[Point], done: dict[str, dict[str, Any]], keep: str,
             say: Callable[[str], None], rows: list[dict[str, Any]], pending: list[Point]
             ) -> Bases:
    """Check the points not ``done`` (each one's config, and a whole build of each base's
    first, products included): the valid ones into ``pending``, a failed row for each other
    into ``rows``; what the valid ones read."""
    products = products_kept(keep)
    read: dict[str, tuple[Any, str]] = {}
    files: dict[Path, None] = {}
    built: set[str] = set()
    read_by: dict[tuple[Path, ...], list[Path]] = {}
    for point in points:
        if point.id in done:
            continue
        try:
            if point.base not in read:
                read[point.base] = read_yaml(Path(point.base))
            config = config_of(read[point.base][0], Path(point.base), point.settings)
            if point.base not in built:
                products.check(build(config, point.base))
                built.add(point.base)
            named = tuple(paths_in(config))
            if named not in read_by:  # the files read, once per set of files named
                read_by[named] = files_read(config)
            files |= dict.fromkeys(read_by[named])
        except PrrrPinError as exc:
            say(f"point {point.id}: {exc}")
            rows.append(row_of(point, None, str(exc)))
            continue
        pending.append(point)
    return Bases(read, Bundle.of(files))


def _kept(store: Store, outcomes: list[tuple[dict[str, Any], dict[str, bytes]]]
          ) -> list[dict[str, Any]]:
    """The rows of a batch, its points' files stored first (each run's summary last), then
    its rows (what a resume reads)."""
    rows = []
    for row, files in outcomes:
        for name, data in files.items():
            store.put(f"runs/{row['point']}/{name}", data)
        rows.append(row)
    text = json.dumps(rows, default=str)
    store.put(f"rows/{rows[0]['point']}-{len(rows)}.json", text.encode())
    return rows


def _done_rows(store: Store, keep: str, points: list[Point]) -> dict[str, dict[str, Any]]:
    """The rows of the points an earlier run of the sweep into ``store`` did, by point: its
    stored rows, and where ``keep`` asks for files, only those whose run folder is whole (a
    whole folder alone, of a sweep from before the rows were stored, counts too)."""
    found: dict[str, dict[str, Any]] = {}
    for name in store.names("rows"):
        try:
            stored = json.loads(store.read(f"rows/{name}") or b"[]")
        except ValueError:  # cut off by a crash: its points run again
            continue
        found |= {row["point"]: row for row in stored if row.get("status") == "done"}
    if keep == "table":
        return {point.id: found[point.id] for point in points if point.id in found}
    done = {}
    folders = set(store.names("runs"))
    for point in points:
        if point.id not in folders:
            continue
        summary = finished(store.read(f"runs/{point.id}/summary.json"))
        if summary is not None:
            done[point.id] = found.get(point.id) or row_of(
                point, summary["metrics"], worker=summary.get("sweep", {}).get("worker", ""))
    return done
