"""What a run leaves behind, as ``prrr-pin run`` writes it: the summary (the resolved config,
the versions and the metrics), the files, the figures and the replay, in one folder written as
one unit. :func:`run_experiment` is that whole pipeline for a script."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from .. import __version__, interrupts
from ..config import ExperimentConfig, load_config, parse_config, with_settings
from ..errors import ModelError
from ..experiment import Experiment, build
from ..extras import require
from ..optimum import (
    DEFAULTS,
    Optimum,
    OptimumOptions,
    check_crocoddyl,
    check_posable,
    limit_notes,
    solve_optimum,
)
from ..step.energy import energy_metrics
from ..step.recording import Recording
from . import shipped
from .results import (
    URDF_COPY,
    OutputFolder,
    ResultsError,
    metrics,
    read_run,
    task_entry,
    write_arrays,
    write_files,
)

if TYPE_CHECKING:
    from .replay import ReplayRun

#: the packages whose versions summary.json records, besides prrr_pin
RECORDED_VERSIONS = ("pin", "proxsuite", "numpy", "scipy")


@dataclass(frozen=True)
class Products:
    """What a run writes besides its arrays and summary: the figures, the browser replay."""

    plots: bool = True
    replay: bool = True

    def load(self) -> None:
        """Import the modules the products are made with (the figures', the replay's).
        Raises PrrrPinError where their extra is not installed."""
        require("viz", [("figures", "matplotlib", "--no-plots")] * self.plots
                + [("replay", "meshcat", "--no-replay")] * self.replay)
        if self.plots:
            from . import plots  # noqa: F401
        if self.replay:
            from . import replay  # noqa: F401

    def check(self, exp: Experiment) -> None:
        """Raise PrrrPinError now if a product cannot be made: its extra is not installed, or
        (the replay) the robot's visuals do not load."""
        self.load()
        if self.replay:
            try:
                exp.robot.visual_model()
            except ModelError as exc:
                raise ModelError(f"replay: {exc} (without the replay: --no-replay)") from None


#: the figures and the replay, as ``prrr-pin run`` writes them by default
EVERYTHING = Products()


def prepare(config: ExperimentConfig | str | Path, products: Products = EVERYTHING,
            settings: Mapping[str, Any] | None = None) -> tuple[Experiment, str, str]:
    """(experiment, the config's text, its label) of a file (or ``prrr:NAME``, a shipped
    one) or a config, with ``settings`` (dotted key -> value, as ``--set``) applied, every
    check made before anything runs, ``products`` included. Raises PrrrPinError."""
    if isinstance(config, ExperimentConfig):
        data = with_settings(config.model_dump(mode="json"), settings or {})
        text, label = yaml.safe_dump(data, sort_keys=False), "run"
        exp = build(parse_config(data, "config") if settings else config)
    else:
        path = shipped.config_path(config)
        parsed, text = load_config(path, settings)
        label = path.stem
        exp = build(parsed, source=str(config))
    products.check(exp)
    return exp, text, label


@cache
def versions() -> dict[str, str | None]:
    """The versions of prrr_pin and of the packages its results depend on (None: not
    installed), read once per process (the package metadata: 2 ms)."""
    found: dict[str, str | None] = {"prrr_pin": __version__}
    for package in RECORDED_VERSIONS:
        try:
            found[package] = version(package)
        except PackageNotFoundError:
            found[package] = None
    return found


def run_metrics(exp: Experiment, rec: Recording, wall_time: float) -> dict[str, Any]:
    """The ``metrics`` of a run's summary: :func:`~prrr_pin.app.results.metrics`, and its
    energy account's (:func:`~prrr_pin.step.energy.energy_metrics`, None without one)."""
    figures = metrics(rec, wall_time)
    figures["energy"] = None if rec.energy is None else energy_metrics(
        rec, exp.config.trajectory.dt, exp.robot.joint_names, exp.robot.effort_limit,
        exp.robot.actuated)
    return figures


def summarize(exp: Experiment, rec: Recording, wall_time: float,
              settings: Mapping[str, Any] | None = None,
              config: ExperimentConfig | None = None) -> dict[str, Any]:
    """summary.json: the resolved config (``config``, default the experiment's: a sweep's
    point gives its files as the client names them) and the ``settings`` it was made with,
    the joints and task axes, the build's notes (a mesh replaced by its hull, ...), and the
    metrics (energy among them) of a run that took ``wall_time`` seconds. A stop signal
    meanwhile is held off until they are computed, and marks the summary interrupted
    (:func:`write_results` then writes the run without its figures)."""
    with interrupts.deferred() as stop:
        figures = run_metrics(exp, rec, wall_time)
    return {
        "name": exp.config.name,
        "config": (exp.config if config is None else config).model_dump(mode="json"),
        "settings": dict(settings or {}),
        "joint_names": exp.robot.joint_names,
        "task_axes": exp.task_axes,
        "tasks": [task_entry(block) for block in rec.tasks],
        "notes": list(exp.notes),  # what the run did that its config does not say
        "interrupted": rec.interrupted or stop.requested,
        "steps_planned": exp.config.trajectory.n_steps,
        "versions": dict(versions()),
        "metrics": figures,
    }


def write_results(
    folder: Path, exp: Experiment, rec: Recording, summary: dict[str, Any], config_text: str,
    label: str, products: Products = EVERYTHING,
) -> int:
    """A run's files into ``folder``: arrays, summary, the robot's URDF, and the ``products``
    (the replay's size [bytes] returned; 0 without). The arrays go to the disk in a thread of
    their own while the products are made (the kernel's copy and the disk's wait run without
    the GIL); the summary is written last, once the arrays are whole. A stop signal while the
    products are made, or while the arrays and summary are written (held off until they are
    whole), marks the run interrupted (figures or replay missing) and raises
    KeyboardInterrupt, as does a summary marked interrupted after the loop."""
    folder.mkdir(parents=True, exist_ok=True)
    stopped = summary["interrupted"] and not rec.interrupted  # the stop came after the loop
    size = 0
    with ThreadPoolExecutor(1, thread_name_prefix="prrr_pin-arrays") as pool:
        arrays = pool.submit(write_arrays, folder, rec, summary)
        try:
            if not stopped:
                size = _products(folder, exp, rec, label, products)
        except KeyboardInterrupt:
            stopped = True
        with interrupts.deferred() as stop:
            arrays.result()
            stopped |= stop.requested
            summary["interrupted"] |= stopped
            write_files(folder, summary, config_text, exp.robot.urdf)
    if stopped:
        raise KeyboardInterrupt
    return size


def _products(folder: Path, exp: Experiment, rec: Recording, label: str,
              products: Products) -> int:
    """The figures and the replay, as ``products`` asks (the replay's size [bytes]; 0
    without)."""
    if products.plots:
        save_plots(folder / "plots", exp, [(label, rec)])
    if not products.replay:
        return 0
    from .replay import write_html

    return write_html(folder / "replay.html", [replay_run(label, exp, rec)],
                      exp.config.name or label)


def save_plots(folder: Path, exp: Experiment, runs: list[tuple[str, Recording]]) -> None:
    """The figures of labelled runs of ``exp``'s robot into ``folder``."""
    from ..step.paths import poses_along
    from . import plots

    robot = exp.robot  # where nq = nv, every joint's position is its configuration: no copy
    plots.save_all(runs, robot.joint_names, robot.effort_limit, folder,
                   robot.positions if robot.nq != robot.nv else None, poses_along(robot))


def replay_run(label: str, exp: Experiment, rec: Recording) -> ReplayRun:
    """A run to replay: its robot, arrays (its tasks' views among them) and marked frame."""
    from .replay import ReplayRun

    return ReplayRun(label, exp.robot, rec, exp.marker_frame, exp.collision)


def recorded(run_dir: str | Path) -> ReplayRun:
    """A run folder, to replay (:func:`recorded_run`)."""
    return recorded_run(run_dir)[0]


def recorded_run(run_dir: str | Path) -> tuple[ReplayRun, Experiment, dict[str, Any]]:
    """A run folder: its replay (its recording and its experiment rebuilt from the summary's
    config), that experiment and the summary. The robot is its URDF as recorded; where that
    file is gone or changed since (a folder moved to another machine), the run's own copy,
    ``robot.urdf``. Raises PrrrPinError."""
    run_dir = Path(run_dir)
    rec, summary = read_run(run_dir)
    source = str(run_dir / "summary.json")
    config = parse_config(summary.get("config"), source)
    original, copy = config.robot.urdf, run_dir / URDF_COPY
    if original is not None and copy.is_file() and not _same_file(original, copy):
        config = config.model_copy(
            update={"robot": config.robot.model_copy(update={"urdf": copy.resolve()})})
    exp = build(config, source)
    if not rec.tasks:  # a folder written before summary.json listed them
        rec.tasks = exp.blocks
    return replay_run(run_dir.resolve().name, exp, rec), exp, summary


def _same_file(a: Path, b: Path) -> bool:
    return a.is_file() and a.read_bytes() == b.read_bytes()


@contextmanager
def staged(output: OutputFolder) -> Iterator[Path]:
    """The staging folder of ``output``, swapped in when the block ends. Ctrl-C keeps what was
    written whole; a failed write leaves the old content as it was and raises ResultsError
    naming the file where it would have been."""
    folder = output.open()
    try:
        yield folder
    except KeyboardInterrupt:
        output.salvage()
        raise
    except ResultsError as exc:
        output.discard()
        raise ResultsError(output.shown(str(exc))) from None
    except OSError as exc:
        output.discard()
        where = output.shown(str(exc.filename or output.target))
        raise ResultsError(f"{where}: cannot write ({exc.strerror or exc})") from None
    except BaseException:
        output.discard()
        raise
    output.commit()


def run_experiment(
    config: ExperimentConfig | str | Path, out_dir: str | Path | None = None,
    plots: bool = True, replay: bool = True, on_progress: Callable[[int], None] | None = None,
    settings: Mapping[str, Any] | None = None, extra: Mapping[str, Any] | None = None,
) -> tuple[Recording, dict[str, Any]]:
    """Run an experiment (a YAML file, ``prrr:NAME`` or a config, with ``settings`` applied:
    dotted key -> value, as ``--set``) and, given ``out_dir``, write exactly what
    ``prrr-pin run`` writes there (figures and replay unless turned off), ``extra`` keys added
    to the summary; returns (recording, summary). The output folder is checked before the
    run. Raises PrrrPinError (bad input, a folder that cannot take the results, a missing
    extra)."""
    writes = out_dir is not None
    products = Products(plots and writes, replay and writes)
    exp, text, label = prepare(config, products, settings)
    output = None if out_dir is None else OutputFolder(Path(out_dir).expanduser())
    if output is not None:
        output.check()
    start = time.perf_counter()
    rec = exp.run(on_progress)
    summary = summarize(exp, rec, time.perf_counter() - start, settings) | dict(extra or {})
    if output is not None:
        with staged(output) as folder:
            write_results(folder, exp, rec, summary, text, label, products)
    return rec, summary


def summarize_optimum(exp: Experiment, optimum: Optimum, wall_time: float,
                      settings: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """summary.json of the least-energy motion of ``exp``'s path (:func:`summarize`), with
    ``optimal``: how its solve ended, the options it was posed with."""
    summary = summarize(exp, optimum.recording, wall_time, settings)
    summary["name"] = (f"Least-energy motion, {optimum.convergence.options['energy']} "
                       f"(the path of {exp.config.name or 'run'})")
    summary["notes"] += limit_notes(exp)
    summary["optimal"] = asdict(optimum.convergence)
    return summary


def run_optimum(
    config: ExperimentConfig | str | Path, out_dir: str | Path | None = None,
    options: OptimumOptions = DEFAULTS, plots: bool = True, replay: bool = True,
    settings: Mapping[str, Any] | None = None,
    on_iteration: Callable[[int], None] | None = None,
    on_notes: Callable[[list[str]], None] | None = None,
) -> tuple[Optimum, dict[str, Any]]:
    """The least-energy motion of an experiment's path (:mod:`prrr_pin.optimum`) and, given
    ``out_dir``, its run folder as ``prrr-pin run`` writes one; returns (optimum, summary).
    Everything is checked before the solve (crocoddyl beside this pin included), and
    ``on_notes`` hears what the optimum does that the config does not say. Raises
    PrrrPinError. Ctrl-C during the solve raises KeyboardInterrupt with nothing written."""
    writes = out_dir is not None
    products = Products(plots and writes, replay and writes)
    exp, text, label = prepare(config, products, settings)
    check_posable(exp, options)
    check_crocoddyl()
    if on_notes is not None:
        on_notes([*exp.notes, *limit_notes(exp)])
    output = None if out_dir is None else OutputFolder(Path(out_dir).expanduser())
    if output is not None:
        output.check()
    start = time.perf_counter()
    optimum = solve_optimum(exp, options, on_iteration)
    exp.accounted(optimum.recording)
    summary = summarize_optimum(exp, optimum, time.perf_counter() - start, settings)
    if output is not None:
        with staged(output) as folder:
            write_results(folder, exp, optimum.recording, summary, text, label, products)
    return optimum, summary
