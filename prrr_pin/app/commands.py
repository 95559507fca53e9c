"""What each ``prrr-pin`` command does: run, compare and validate experiment files; replay
recorded runs; inspect a robot; list, copy and describe the experiment files.
:mod:`prrr_pin.app.cli` parses the command line and calls these. The optional parts (figures,
replay, inspection) are imported where a command needs them."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

from tqdm import tqdm

from .. import interrupts
from ..config import ConfigError, experiment_model, parse_setting
from ..errors import EXIT_FAILED_STEPS, ModelError
from ..experiment import Experiment
from ..extras import require
from ..schema import json_schema
from ..step.recording import Recording
from . import shipped
from .outputs import (
    Products,
    prepare,
    recorded,
    recorded_run,
    replay_run,
    run_optimum,
    save_plots,
    staged,
    summarize,
    write_results,
)
from .results import OutputFolder, write_metrics_table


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
    stopped = f" of {summary['steps_planned']}, interrupted" if summary["interrupted"] else ""
    return (
        f"{out_dir}: {m['steps']} steps{stopped} ({counts}); tracking error"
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
        return interrupts.exit_code()
    return EXIT_FAILED_STEPS if failed else 0


def _products(args: argparse.Namespace) -> Products:
    return Products(plots=not args.no_plots, replay=not args.no_replay)


def load(args: argparse.Namespace) -> None:
    """Import what the command will use beyond this module: the modules of the figures and
    the replay where it makes them. Raises PrrrPinError where their extra is missing."""
    if hasattr(args, "no_plots") and hasattr(args, "no_replay"):
        _products(args).load()


def _settings(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--set KEY=VALUE`` options, in order (a key given twice: the last value)."""
    return dict(parse_setting(text) for text in args.set or [])


def _checked(output: OutputFolder, quiet: bool) -> OutputFolder:
    """``output``, checked before the run, its way of writing said where it is not the swap
    of a whole folder."""
    output.check()
    if output.in_place and not quiet:
        print(f"prrr-pin: {output.target} cannot be swapped whole (a mount point, or its "
              "parent read-only): the results replace its files one by one", file=sys.stderr)
    return output


@contextmanager
def _kept(output: OutputFolder) -> Iterator[Path]:
    """:func:`staged` ``output``, saying where an interrupted run went: kept apart from the
    complete one the folder holds, or wherever Ctrl-C while writing left it."""
    try:
        with staged(output) as folder:
            yield folder
    except KeyboardInterrupt:
        if output.committed is not None and output.committed != output.apart:
            print(f"prrr-pin: the finished steps are kept in {output.committed}, marked "
                  "interrupted", file=sys.stderr)
        raise
    finally:
        if output.committed == output.apart:
            print(f"prrr-pin: {output.target} holds a complete run, kept; the interrupted one "
                  f"is in {output.apart}", file=sys.stderr)


def cmd_run(args: argparse.Namespace) -> int:
    settings = _settings(args)
    exp, text, label = prepare(args.config, _products(args), settings)
    if not args.quiet:
        _notes(exp)
    output = _checked(OutputFolder(Path(args.out) if args.out else Path("results") / label),
                      args.quiet)
    rec, wall = _execute(exp, label, args.quiet)
    summary = summarize(exp, rec, wall, settings)
    with _kept(output) as folder:
        size = write_results(folder, exp, rec, summary, text, label, _products(args))
    where = output.committed or output.target
    if not args.quiet:
        print(_report(where, summary) + _replay_note(size))
    return _exit_code(rec.interrupted, _failed(where, summary))


def cmd_optimal(args: argparse.Namespace) -> int:
    from ..optimum import DEFAULTS

    given = {"energy": args.energy, "tracking_weight": args.tracking_weight,
             "max_iterations": args.max_iterations}
    options = replace(DEFAULTS, **{k: v for k, v in given.items() if v is not None})
    label = shipped.config_path(args.config).stem
    out = Path(args.out) if args.out else Path("results") / f"{label}_optimal"
    visible = not args.quiet and sys.stderr.isatty()
    with tqdm(total=options.max_iterations, desc=f"{label}: optimum", unit="iteration",
              delay=1.0, disable=not visible, leave=False) as bar:

        def notes(lines: list[str]) -> None:
            for line in [] if args.quiet else lines:
                bar.write(f"prrr-pin: note: {line}", file=sys.stderr)

        try:
            optimum, summary = run_optimum(
                args.config, out, options, not args.no_plots, not args.no_replay,
                _settings(args), on_iteration=lambda i: bar.update(i - bar.n), on_notes=notes)
        except KeyboardInterrupt:
            print(f"prrr-pin: {out}: not written (a motion optimised over the whole path is "
                  "whole or not at all)", file=sys.stderr)
            raise
    convergence = optimum.convergence
    if not args.quiet:
        print(f"{out}: {convergence.line()}")
        print(_report(out, summary))
    if convergence.converged:
        return 0
    print(f"prrr-pin: {out}: the optimum did not converge in {convergence.iterations} "
          "iterations (--max-iterations): its motion is the last iterate", file=sys.stderr)
    return EXIT_FAILED_STEPS


def _replay_note(size: int) -> str:
    return f"; replay.html {size / 1e6:.1f} MB" if size else ""


def _labels(paths: list[str]) -> list[str]:
    """The configs' file names, each once: a name that recurs gets -2, -3, ..."""
    labels: list[str] = []
    for path in paths:
        stem = label = shipped.config_path(path).stem
        n = 1
        while label in labels:
            n += 1
            label = f"{stem}-{n}"
        labels.append(label)
    return labels


def _compared(path: str, products: Products, settings: dict[str, Any]
              ) -> tuple[Experiment, str | None, Recording | None, dict[str, Any] | None]:
    """What compare puts side by side: an experiment to run (its config's text), or a run
    folder already written (``prrr-pin run`` or ``optimal``: its recording and summary)."""
    if Path(path).is_dir():
        run, exp, summary = recorded_run(path)
        return exp, None, run.recording, summary
    exp, text, _ = prepare(path, products, settings)
    return exp, text, None, None


def cmd_compare(args: argparse.Namespace) -> int:
    # every file and the output folder checked before any run
    products, settings = _products(args), _settings(args)
    prepared = [_compared(path, products, settings) for path in args.configs]
    joints = {tuple(exp.robot.joint_names) for exp, *_ in prepared}
    if len(joints) > 1:
        raise ConfigError("compare: the configs use robots with different joints")
    output = _checked(OutputFolder(Path(args.out)), args.quiet)
    runs, summaries, interrupted, failed = [], [], False, 0
    with _kept(output) as folder:
        for label, path, (exp, text, rec, summary) in zip(
                _labels(args.configs), args.configs, prepared, strict=True):
            if rec is None or summary is None:
                rec, wall = _execute(exp, label, args.quiet)
                summary = summarize(exp, rec, wall, settings)
                assert text is not None
                size = write_results(folder / label, exp, rec, summary, text, label, products)
            else:  # a run folder: copied as it is
                shutil.copytree(path, folder / label)
                size = 0
            if not args.quiet:
                print(_report(output.target / label, summary) + _replay_note(size))
            failed += _failed(output.target / label, summary)
            runs.append(replay_run(label, exp, rec))
            summaries.append((label, summary))
            interrupted |= rec.interrupted and text is not None  # this run, stopped
            if interrupted:
                break
        if products.plots:
            save_plots(folder / "plots", exp, [(run.label, run.recording) for run in runs])
        write_metrics_table(folder, summaries)
        if products.replay:
            from .replay import write_html

            write_html(folder / "replay.html", runs,
                       "compare: " + ", ".join(r.label for r in runs))
    if not args.quiet:
        written = ["plots/"] * products.plots + ["metrics.md", "metrics.csv"]
        written += ["replay.html"] * products.replay
        print(f"{output.target}: {len(runs)} runs compared ({', '.join(written)})")
    return _exit_code(interrupted, failed)


def cmd_replay(args: argparse.Namespace) -> int:
    require("viz", [("replay", "meshcat", "")])
    from .replay import show
    from .server import MeshcatServer, ServerError

    runs = [recorded(run_dir) for run_dir in args.run_dirs]
    # SIGTERM and SIGHUP stop the server as Ctrl-C does (prrr_pin.interrupts)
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


def _notes(exp: Experiment) -> None:
    for note in exp.notes:
        print(f"prrr-pin: note: {note}", file=sys.stderr)


def cmd_validate(args: argparse.Namespace) -> int:
    exp = prepare(args.config, Products(plots=False, replay=False), _settings(args))[0]
    c = exp.config
    tasks = ", ".join(task.what for task in exp.tasks)
    base = ", on a free-flyer base" if exp.robot.floating_base else ""
    print(f"{args.config}: ok ({c.ik.method}, {exp.robot.nv}-DoF {exp.robot.source}{base}, "
          f"tasks on {tasks}, {c.trajectory.type}, {c.trajectory.n_steps} steps)")
    _notes(exp)
    try:  # what run would need for its replay, read without the [viz] extra
        exp.robot.visual_model()
    except ModelError as exc:
        print(f"prrr-pin: note: replay: {exc}: run with --no-replay", file=sys.stderr)
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    require("inspect", [("inspect", "yourdfpy", "")])
    from .inspection import inspect

    report = inspect(args.robot)
    print("\n".join(report.lines))
    for warning in report.warnings:
        print(f"warning: {warning}")
    return 0


def cmd_examples(args: argparse.Namespace) -> int:
    width = max(map(len, shipped.names()))
    for name in shipped.names():
        print(f"{shipped.PREFIX}{name:<{width}}  {shipped.title(name)}")
    return 0


def cmd_init(args: argparse.Namespace) -> int:
    written = shipped.init(Path(args.dir))
    configs = [path for path in written if path.suffix == ".yaml" and path.parent.name ==
               "configs"]
    sweeps = [path for path in written if path.parent.name == "sweeps"]
    print(f"{args.dir}: {len(configs)} experiment files in configs/, {len(sweeps)} sweep in "
          f"configs/sweeps/, the PRRR URDF in urdf/; run one with: prrr-pin run {configs[0]}")
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    print(json.dumps(json_schema(experiment_model()), indent=2))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from .store import Store
    from .sweep import load_sweep, run_sweep
    from .sweep_table import with_failed_steps, write_pareto, write_table

    points = load_sweep(Path(args.sweep))
    settings = list(dict.fromkeys(key for point in points for key in point.settings))
    out = Store(args.out)
    visible = not args.quiet and sys.stderr.isatty()
    with tqdm(desc="sweep", unit="point", disable=not visible, leave=False) as bar:

        def on_done(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        def say(text: str) -> None:
            if text.startswith("point ") or not args.quiet:  # an invalid point, always
                bar.write(text, file=sys.stderr)

        result = run_sweep(points, args.out, args.keep, args.workers, args.scheduler, say,
                           on_done, args.timeout)
    frame = write_table(out, result.rows, settings)
    write_pareto(out, frame, settings)
    done = int((frame["status"] == "done").sum())
    failed = int((frame["status"] == "failed").sum())
    stepped = int(with_failed_steps(frame).sum())
    if not args.quiet or failed or stepped or result.interrupted:
        skipped = f", {result.skipped} of them from an earlier run" if result.skipped else ""
        marked = f" ({stepped} with FAILED steps, on no front)" if stepped else ""
        left = len(points) - done - failed
        stop = f"; interrupted, {left} not run (run the same sweep again)" if left else ""
        print(f"{out}: {len(points)} points, {done} done{skipped}{marked}, {failed} failed"
              f"{stop}; sweep.parquet, sweep.csv, pareto.png, sweep.md",
              file=sys.stderr if failed or stepped or result.interrupted else sys.stdout)
    return _exit_code(result.interrupted, failed + stepped)
