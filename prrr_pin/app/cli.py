"""The ``prrr-pin`` command line: run, compare and validate experiment files; replay recorded
runs; inspect a robot; benchmark. What each command does is in :mod:`prrr_pin.app.commands`."""

from __future__ import annotations

import argparse
import contextlib
import gc
import importlib.util
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import NoReturn

from .. import __version__, interrupts
from ..errors import EXIT_BAD_INPUT, PrrrPinError


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (no usage block), exit 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _path(text: str) -> str:
    """A path argument, ``~`` expanded (also where the shell did not)."""
    return os.path.expanduser(text)


def _count(text: str) -> int:
    if not (text.isdigit() and int(text) >= 1):
        raise argparse.ArgumentTypeError(f"{text!r} is not a count (1, 2, ...)")
    return int(text)


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not 0.0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number > 0")
    return value


def _seconds(text: str) -> float:
    try:
        seconds = float(text)
    except ValueError:
        seconds = 0.0
    if not 0.0 < seconds < 1e6:
        raise argparse.ArgumentTypeError(f"{text!r} is not a time in seconds (> 0)")
    return seconds


def _port(text: str) -> int:
    port = int(text) if text.isdigit() else 0
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (1 to 65535)")
    return port


def _config_help(what: str) -> str:
    return f"{what} (a YAML file, or prrr:NAME for a shipped one: prrr-pin examples)"


def _settings(command: argparse.ArgumentParser) -> None:
    command.add_argument("--set", action="append", metavar="KEY=VALUE",
                         help="set a key of the experiment file (a dotted path: --set ik.wt=1000"
                         " --set trajectory.dt=0.002; the value read as YAML), checked as the "
                         "file is; repeatable")


def _run_flags(command: argparse.ArgumentParser) -> None:
    """The flags of what a run writes besides its arrays (run, compare), and --set."""
    _settings(command)
    command.add_argument("--quiet", action="store_true", help="no progress bar, no report")
    command.add_argument("--no-plots", action="store_true",
                         help="do not write the figures (plots/; they need the [viz] extra)")
    command.add_argument("--no-replay", action="store_true",
                         help="do not write replay.html (it needs the [viz] extra)")


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="prrr-pin", description="Energy-optimal inverse kinematics experiments.")
    p.add_argument("--version", action="version", version=f"prrr-pin {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="run one experiment file",
                         description="Run one experiment and write its results folder.")
    run.add_argument("config", type=_path, help=_config_help("experiment"))
    run.add_argument("--out", type=_path, metavar="DIR",
                     help="output folder (default: results/<config name>)")
    _run_flags(run)
    compare = sub.add_parser("compare", help="run several files and overlay their plots",
                             description="Run several experiments on one robot into DIR/<name>"
                             " each, and overlay their figures, metrics and replay in DIR.")
    compare.add_argument("configs", nargs="+", type=_path, metavar="CONFIG",
                         help=_config_help("experiments") + ", or run folders already "
                         "written (prrr-pin run or optimal: copied as they are, --set aside)")
    compare.add_argument("--out", required=True, type=_path, metavar="DIR",
                         help="output folder")
    _run_flags(compare)
    optimal = sub.add_parser("optimal", help="the least-energy motion of a file's path",
                             description="Solve the whole path of an experiment as one optimal "
                             "control problem (crocoddyl: torques as controls, the tasks held "
                             "by tracking costs, the URDF's limits), the reference every method "
                             "is measured against, and write its results folder as run does. "
                             "Needs the [optimal] extra.")
    optimal.add_argument("config", type=_path, help=_config_help("experiment"))
    optimal.add_argument("--out", type=_path, metavar="DIR",
                         help="output folder (default: results/<config name>_optimal)")
    optimal.add_argument("--energy", metavar="NAME",
                         help="the energy minimised: joule (the default), sum (tau_i / "
                         "effort_i)^2 dt, the losses of motors sized to their efforts; or "
                         "torque, sum tau^T tau dt")
    optimal.add_argument("--tracking-weight", type=_positive, metavar="W",
                         help="weight of each task's squared error per second (the default "
                         "holds the paper's circle within 1 cm)")
    optimal.add_argument("--max-iterations", type=_count, metavar="N",
                         help="solver iterations at most")
    _run_flags(optimal)
    validate = sub.add_parser("validate", help="check a file without running it",
                              description="Check an experiment against its robot; run nothing.")
    validate.add_argument("config", type=_path, help=_config_help("experiment"))
    _settings(validate)
    replay = sub.add_parser("replay", help="serve recorded runs to the browser, live",
                            description="Serve recorded runs to the browser with meshcat.")
    replay.add_argument("run_dirs", nargs="+", metavar="DIR", type=_path,
                        help="run folders (overlaid)")
    replay.add_argument("--port", type=_port,
                        help="HTTP port on 127.0.0.1 (default: a free one)")
    replay.add_argument("--loop", action="store_true", help="play the motion over and over")
    inspect_ = sub.add_parser("inspect", help="joints, frames and mass of a robot, with warnings",
                              description="Read a robot with Pinocchio and yourdfpy and compare.")
    inspect_.add_argument("robot", type=_path,
                          help="a URDF file or an example-robot-data name (ur5, ...)")
    sweep = sub.add_parser("sweep", help="run a sweep file's points on Dask, tabulate them",
                           description="Run every point of a sweep file as an experiment "
                           "on a Dask cluster, keep what --keep asks of each (DIR/runs/<point>), "
                           "and write DIR/sweep.parquet, sweep.csv, pareto.png and sweep.md. A "
                           "rerun into the same DIR runs only the points not done.")
    sweep.add_argument("sweep", type=_path, help="sweep YAML file")
    sweep.add_argument("--out", required=True, type=_path, metavar="DIR",
                       help="the sweep's folder, or a storage URL (s3://bucket/sweep, ...: "
                       "fsspec and the protocol's package)")
    sweep.add_argument("--keep", default="arrays", metavar="table|arrays|all",
                       help="what is kept of each point besides its row in the table: nothing "
                       "(table), its arrays, summary and config (arrays, the default), or "
                       "those and its figures and replay (all)")
    sweep.add_argument("--workers", type=_count, metavar="N",
                       help="worker processes of the local cluster (default: one per core)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler (tcp://host:8786) instead of a local "
                       "cluster; its workers need none of this machine's files")
    sweep.add_argument("--timeout", type=_seconds, metavar="SECONDS",
                       help="how long to wait for --scheduler to answer (default: "
                       "prrr_pin.app.sweep.CONNECT_TIMEOUT, 10 s)")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar, no report")
    sub.add_parser("examples", help="list the shipped experiment files (prrr:NAME)",
                   description="List the experiment files that ship with prrr_pin.")
    init = sub.add_parser("init", help="copy the shipped experiment files into a folder",
                          description="Copy the shipped experiment files (DIR/configs) and the "
                          "PRRR URDF (DIR/urdf) into DIR, to edit; nothing is overwritten.")
    init.add_argument("dir", type=_path, metavar="DIR", help="a new or empty folder")
    sub.add_parser("schema", help="print the experiment files' JSON Schema",
                   description="Print the JSON Schema of an experiment file, for editors.")
    # listed for --help; main hands its options to benchmarks/bench.py unparsed
    sub.add_parser("bench", help="per-step cost against pink and the floor (see bench --help)")
    return p


#: the benchmark lives in the checkout, beside the package, not in the installed library
BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench.py"


def _bench(argv: list[str]) -> int:
    """``prrr-pin bench``: the checkout's benchmarks/bench.py, given the remaining options."""
    if not BENCH.is_file():
        raise PrrrPinError(f"bench runs from a prrr_pin checkout: no {BENCH}")
    spec = importlib.util.spec_from_file_location("prrr_pin_bench", BENCH)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench.main(argv)


@contextlib.contextmanager
def settled() -> Iterator[None]:
    """No cyclic garbage collection while the block loads modules (what they make lives as
    long as the process), then all of it moved out of the collector's way (gc.freeze): a
    full collection would scan it again each time, and once more at exit, 0.6 s of a
    one-step run's 2.4 (docs/benchmarks.md)."""
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


def main(argv: list[str] | None = None) -> int:
    """The command line; the commands' modules are imported inside, so that Ctrl-C (or
    SIGTERM, SIGHUP) at any moment, imports included, ends without a traceback. Without
    ``argv``, the process's own arguments: the command owns the process, and its garbage
    collector is settled once the command's modules are loaded (:func:`settled`)."""
    own = argv is None
    argv = sys.argv[1:] if argv is None else argv
    try:
        with interrupts.stopping():
            if argv[:1] == ["bench"]:
                return _bench(argv[1:])
            args = parser().parse_args(argv)
            with settled() if own else contextlib.nullcontext():
                from . import commands

                commands.load(args)
            return getattr(commands, f"cmd_{args.command}")(args)
    except PrrrPinError as exc:
        print(f"prrr-pin: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("prrr-pin: interrupted", file=sys.stderr)
        return interrupts.exit_code()


if __name__ == "__main__":
    sys.exit(main())
