"""What a run leaves behind, as ``prrr-pin run`` writes it: the summary (the resolved config and
the metrics), the files, the figures and the replay, in one folder written as one unit.
:func:`run_experiment` is that whole pipeline for a script."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import yaml

from . import plots
from .config import ExperimentConfig, load_config
from .energy import energy_metrics
from .experiment import Experiment, build
from .loop import Recording
from .replay import ReplayRun, write_html
from .results import OutputFolder, ResultsError, metrics, write_run, write_summary


def prepare(config: ExperimentConfig | str | Path, replay: bool = True
            ) -> tuple[Experiment, str, str]:
    """(experiment, the config's text, its label) of a file or a config, every check made
    before anything runs: with ``replay``, the robot's visuals too. Raises PrrrPinError."""
    if isinstance(config, ExperimentConfig):
        text, label = yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False), "run"
        exp = build(config)
    else:
        parsed, text = load_config(config)
        label = Path(config).stem
        exp = build(parsed, source=str(config))
    if replay:
        exp.robot.visual_model()
    return exp, text, label


def summarize(exp: Experiment, rec: Recording, wall_time: float) -> dict[str, Any]:
    """summary.json: the resolved config, the joints and task axes, and the metrics (energy
    among them) of a run that took ``wall_time`` seconds."""
    figures = metrics(rec, wall_time)
    names, dt = exp.robot.joint_names, exp.config.trajectory.dt
    figures["energy"] = (
        None if rec.energy is None else energy_metrics(rec, dt, names, exp.robot.effort_limit)
    )
    return {
        "name": exp.config.name,
        "config": exp.config.model_dump(mode="json"),
        "joint_names": names,
        "task_axes": exp.task_axes,
        "interrupted": rec.interrupted,
        "metrics": figures,
    }


def write_results(
    folder: Path, exp: Experiment, rec: Recording, summary: dict[str, Any], config_text: str,
    label: str, replay: bool = True,
) -> int:
    """A run's files into ``folder``: arrays and summary, figures, and the replay (its size
    [bytes] returned; 0 without). Ctrl-C after the summary marks the run interrupted (figures
    or replay missing)."""
    write_run(folder, rec, summary, config_text)
    try:
        plots.save_all(
            [(label, rec)], summary["joint_names"], summary["task_axes"], exp.robot.effort_limit,
            folder / "plots", exp.robot.positions,
        )
        if not replay:
            return 0
        return write_html(folder / "replay.html", [replay_run(label, exp, rec)],
                          exp.config.name or label)
    except KeyboardInterrupt:
        summary["interrupted"] = True
        write_summary(folder, summary)
        raise


def replay_run(label: str, exp: Experiment, rec: Recording) -> ReplayRun:
    """A run to replay: its robot, arrays, marked frame and path axes."""
    return ReplayRun(label, exp.robot, rec, exp.marker_frame, exp.task_axes)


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
    replay: bool = True, on_progress: Callable[[int], None] | None = None,
) -> tuple[Recording, dict[str, Any]]:
    """Run an experiment (a YAML file or a config) and, given ``out_dir``, write exactly what
    ``prrr-pin run`` writes there; returns (recording, summary). The output folder is checked
    before the run. Raises PrrrPinError (bad input, a folder that cannot take the results)."""
    exp, text, label = prepare(config, replay and out_dir is not None)
    output = None if out_dir is None else OutputFolder(Path(out_dir).expanduser())
    if output is not None:
        output.check()
    start = time.perf_counter()
    rec = exp.run(on_progress)
    summary = summarize(exp, rec, time.perf_counter() - start)
    if output is not None:
        with staged(output) as folder:
            write_results(folder, exp, rec, summary, text, label, replay)
    return rec, summary
