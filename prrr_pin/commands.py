"""What each ``prrr-pin`` command does: run, compare and validate experiment files; replay
recorded runs; inspect a robot. :mod:`prrr_pin.cli` parses the command line and calls these."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from typing import Any

from tqdm import tqdm

from . import plots
from .config import ConfigError, parse_config
from .errors import EXIT_FAILED_STEPS, EXIT_INTERRUPTED
from .experiment import Experiment, build
from .inspection import inspect
from .loop import Recording
from .outputs import prepare, replay_run, staged, summarize, write_results
from .replay import ReplayRun, show, write_html
from .results import OutputFolder, read_run, write_metrics_table
from .server import MeshcatServer, ServerError


def _execute(exp: Experiment, label: str, quiet: bool) -> tuple[Recording, float]:
    n_steps = exp.config.trajectory.n_steps
    visible = not quiet and sys.stderr.isatty()
    with tqdm(total=n_steps, desc=label, unit="step", delay=1.0, disable=not visible,
              leave=False) as bar:
        start = time.perf_counter()
        rec = exp.run(on_progress=lambda k: bar.update(k - bar.n))
        return rec, time.perf_counter() - start


def _report(out_dir: Path, summary: dict[str, Any]) -> str:
    m, e = summary["metrics"], summary["metrics"]["energy"]
    counts = ", ".join(f"{k.lower()} {v}" for k, v in m["status_counts"].items() if v)
    energy = "" if e is None else (
        f" kinetic integral {e['kinetic_integral']:.3g} J s,"
        f" positive work {e['positive_work']:.3g} J;"
    )
    return (
        f"{out_dir}: {m['steps']} steps ({counts}); tracking error"
        f" max {m['tracking_error_max']:.3g} m, final {m['tracking_error_final']:.3g} m;"
        f"{energy} step median {m['step_time_median_us']:.1f} us"
        f" (solver {m['phase_median_us']['solver']:.1f} us);"
        f" bound violation {m['bound_violation_max']:.2g}"
    )


def _failed(out_dir: Path, summary: dict[str, Any]) -> int:
    """The run's FAILED steps, said on stderr (also with --quiet) when there are any."""
    failed = summary["metrics"]["status_counts"]["FAILED"]
    if failed:
        print(f"prrr-pin: {out_dir}: {failed} of {summary['metrics']['steps']} steps FAILED "
              "(no solution within the bounds: zero velocity applied)",
              file=sys.stderr)
    return failed


def _exit_code(interrupted: bool, failed: int) -> int:
    if interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED_STEPS if failed else 0


def cmd_run(args: argparse.Namespace) -> int:
    exp, text, label = prepare(args.config, not args.no_replay)
    output = OutputFolder(Path(args.out) if args.out else Path("results") / label)
    output.check()
    rec, wall = _execute(exp, label, args.quiet)
    summary = summarize(exp, rec, wall)
    with staged(output) as folder:
        size = write_results(folder, exp, rec, summary, text, label, not args.no_replay)
    if not args.quiet:
        print(_report(output.target, summary) + _replay_note(size))
    return _exit_code(rec.interrupted, _failed(output.target, summary))


def _replay_note(size: int) -> str:
    return f"; replay.html {size / 1e6:.1f} MB" if size else ""


def _labels(paths: list[str]) -> list[str]:
    """The configs' file names, each once: a name that recurs gets -2, -3, ..."""
    labels: list[str] = []
    for path in paths:
        stem, label, n = Path(path).stem, Path(path).stem, 1
        while label in labels:
            n += 1
            label = f"{stem}-{n}"
        labels.append(label)
    return labels


def cmd_compare(args: argparse.Namespace) -> int:
    # every file and the output folder checked before any run
    prepared = [prepare(path, not args.no_replay)[:2] for path in args.configs]
    joints = {tuple(exp.robot.joint_names) for exp, _ in prepared}
    if len(joints) > 1:
        raise ConfigError("compare: the configs use robots with different joints")
    output = OutputFolder(Path(args.out))
    output.check()
    runs, summaries, interrupted, failed = [], [], False, 0
    with staged(output) as folder:
        for label, (exp, text) in zip(_labels(args.configs), prepared, strict=True):
            rec, wall = _execute(exp, label, args.quiet)
            summary = summarize(exp, rec, wall)
            size = write_results(folder / label, exp, rec, summary, text, label,
                                 not args.no_replay)
            if not args.quiet:
                print(_report(output.target / label, summary) + _replay_note(size))
            failed += _failed(output.target / label, summary)
            runs.append(replay_run(label, exp, rec))
            summaries.append((label, summary))
            interrupted |= rec.interrupted
            if interrupted:
                break
        labelled = [(run.label, run.recording) for run in runs]
        plots.save_all(
            labelled, summary["joint_names"], summary["task_axes"], exp.robot.effort_limit,
            folder / "plots", exp.robot.positions,
        )
        write_metrics_table(folder, summaries)
        if not args.no_replay:
            write_html(folder / "replay.html", runs,
                       "compare: " + ", ".join(r.label for r in runs))
    if not args.quiet:
        print(f"{output.target}: {len(runs)} runs compared (plots/, metrics.md, metrics.csv"
              f"{'' if args.no_replay else ', replay.html'})")
    return _exit_code(interrupted, failed)


def _recorded(run_dir: str) -> ReplayRun:
    rec, summary = read_run(run_dir)
    source = str(Path(run_dir) / "summary.json")
    exp = build(parse_config(summary.get("config"), source), source)
    return replay_run(Path(run_dir).resolve().name, exp, rec)


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def cmd_replay(args: argparse.Namespace) -> int:
    runs = [_recorded(run_dir) for run_dir in args.run_dirs]
    # SIGTERM and SIGHUP (a closed terminal; POSIX only) stop the server as Ctrl-C does
    for stop in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if stop is not None:
            signal.signal(stop, _interrupt)
    with MeshcatServer(args.port) as server:
        show(server.zmq_url, runs, args.loop)
        print(f"replay at {server.web_url} (Ctrl-C stops the server)", flush=True)
        try:
            while server.alive():
                time.sleep(0.2)
        except KeyboardInterrupt:
            print("replay stopped", file=sys.stderr)
            return 0
    raise ServerError("the meshcat server stopped on its own")


def cmd_validate(args: argparse.Namespace) -> int:
    exp = prepare(args.config, replay=False)[0]
    c = exp.config
    tasks = ", ".join(task.what for task in exp.tasks)
    print(f"{args.config}: ok ({c.ik.method}, {exp.robot.nv}-DoF {exp.robot.source}, tasks on "
          f"{tasks}, {c.trajectory.type}, {c.trajectory.n_steps} steps)")
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    report = inspect(args.robot)
    print("\n".join(report.lines))
    for warning in report.warnings:
        print(f"warning: {warning}")
    return 0
