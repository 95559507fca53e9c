"""A recorded run on disk: ``trajectory.npz`` (arrays, the energy account's, the clearance's and
the contact forces among them, and the names of the joints and of the step statuses),
``summary.json`` (config, versions and metrics), ``config.yaml`` (the file as given),
``robot.urdf`` (the URDF the run used); and the table of several runs' metrics that
``compare`` writes (``metrics.csv``, ``metrics.md``). Each file is written whole: to a
temporary name, then renamed, so a reader never sees half a file."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import signal
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from ..config import respelled
from ..errors import PrrrPinError
from ..interrupts import STOPS
from ..native import core
from ..schema import AXES
from ..step.problem import Status
from ..step.recording import (
    PHASES,
    ClearanceRecord,
    ContactRecord,
    EnergyRecord,
    Recording,
    TaskBlock,
    TaskView,
)

ARRAYS = Recording.PER_SAMPLE + Recording.PER_STEP
ENERGY_ARRAYS = EnergyRecord.PER_SAMPLE + EnergyRecord.PER_STEP
CLEARANCE_ARRAYS = ClearanceRecord.PER_SAMPLE + ClearanceRecord.PER_STEP + ClearanceRecord.CONSTANT
CONTACT_ARRAYS = ContactRecord.PER_SAMPLE + ContactRecord.PER_STEP + ContactRecord.CONSTANT


class ResultsError(PrrrPinError, ValueError):
    """A folder that holds no readable run."""


def metrics(rec: Recording, wall_time: float) -> dict[str, Any]:
    """Tracking error [m] (and [rad] for pose tasks), bound violation, status counts, the
    smallest share of the command applied (alpha) and the most QP iterations of a step, step
    times [us] of a run (whole steps, and the median of each phase)."""
    # each array read once, in the core (cpp/src/figures.cpp)
    run = core.run_figures(rec.x, rec.x_des, rec.qdot, rec.qdot_min, rec.qdot_max, rec.status,
                           rec.alpha, rec.iterations, rec.step_time, len(Status))
    summary = {
        "steps": rec.n_steps,
        "tracking_error_max": run.tracking_max,
        "tracking_error_rms": run.tracking_rms,
        "tracking_error_final": run.tracking_final,
        "bound_violation_max": run.bound_violation_max,
        "status_counts": dict(zip([s.name for s in Status], run.status_counts, strict=True)),
        "alpha_min": run.alpha_min,
        "iterations_max": run.iterations_max,
        "step_time_median_us": run.step_median * 1e6,
        "step_time_p95_us": run.step_p95 * 1e6,
        "phase_median_us": dict(zip(PHASES, (run.phase_median * 1e6).tolist(), strict=True)),
        "wall_time_s": wall_time,
    }
    if rec.clearance is not None:
        summary["collision"] = clearance_metrics(rec.clearance, rec.t)
    if rec.contacts is not None:
        summary["contacts"] = contact_metrics(rec.contacts, rec.t)
    if rec.orientation_error.shape[1]:  # a pose task
        angle = np.linalg.norm(rec.orientation_error, axis=1)
        summary["orientation_error_max"] = float(angle.max())
        summary["orientation_error_final"] = float(angle[-1])
    return summary


def clearance_metrics(near: ClearanceRecord, t: np.ndarray) -> dict[str, Any]:
    """How near a run's collision limit let its pairs come: the least distance [m] over the
    run, its pair and when [s]; the distance at the start; the steps that ended within the
    safety distance and in penetration (distance below zero); the most rows with a bound in
    a step; the pairs, d_s and d_i [m]."""
    k = int(np.argmin(near.least_distance))
    after = near.least_distance[1:]
    return {
        "least_distance": float(near.least_distance[k]),
        "closest_pair": str(near.pair_names[near.closest_pair[k]]),
        "least_distance_time": float(t[k]),
        "start_distance": float(near.least_distance[0]),
        "steps_within_safety": int((after < near.safety_distance).sum()),
        "steps_in_penetration": int((after < 0.0).sum()),
        "active_rows_max": int(near.active_rows.max(initial=0)),
        "pairs": len(near.pair_names),
        "safety": near.safety_distance,
        "influence": near.influence_distance,
    }


def contact_metrics(held: ContactRecord, t: np.ndarray) -> dict[str, Any]:
    """What the contacts supply and how well they held: the held frames; the least total
    normal force [N] and when [s], and the steps where it is below zero (the ground would
    have to pull: no split of it over the frames helps); each frame's least normal force under
    the least-norm split and the steps where a frame's is below zero; the most a frame drifted
    [m] and turned [rad] (null for point contacts) from where it is held."""
    normal = held.normal_force()
    total = normal.sum(axis=1)
    k = int(np.argmin(total)) if total.size else 0
    return {
        "frames": held.contact_frames.tolist(),
        "normal_force_total_min": float(total[k]) if total.size else 0.0,
        "normal_force_total_min_time": float(t[k]),
        "ground_pull_steps": int((total < 0.0).sum()),
        "normal_force_min": dict(zip(held.contact_frames.tolist(),
                                     normal.min(axis=0, initial=np.inf).tolist(), strict=True)),
        "frame_pull_steps": int((normal < 0.0).any(axis=1).sum()),
        "drift_max": float(held.contact_drift.max(initial=0.0)),
        "turn_max": float(held.contact_turn.max()) if held.contact_turn.shape[1] else None,
    }


def write_whole(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """Write a file through ``write(f)`` to a temporary name, then rename it into place. A
    write that fails (a full disk: ResultsError naming the file) or is interrupted removes
    the temporary file."""
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        with open(tmp, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise ResultsError(f"{path}: cannot write ({exc.strerror or exc})") from None
        raise


#: the run's copy of its robot's URDF: the folder replays after it is moved
URDF_COPY = "robot.urdf"


def run_arrays(rec: Recording, summary: dict[str, Any]) -> dict[str, np.ndarray]:
    """The arrays of a run's trajectory.npz. Its ``joint_names`` name the columns of qdot (and
    of q but a free-flyer base's seven: its position and quaternion); ``status_names[k]`` is
    the name of status code k."""
    arrays = {name: getattr(rec, name) for name in ARRAYS}
    if rec.energy is not None:
        arrays |= {name: getattr(rec.energy, name) for name in ENERGY_ARRAYS}
    if rec.clearance is not None:
        arrays |= {name: getattr(rec.clearance, name) for name in CLEARANCE_ARRAYS}
    if rec.contacts is not None:
        arrays |= {name: getattr(rec.contacts, name) for name in CONTACT_ARRAYS}
    arrays["joint_names"] = np.array(summary["joint_names"], dtype=str)
    arrays["status_names"] = np.array([s.name for s in sorted(Status)], dtype=str)
    return arrays


def write_arrays(out_dir: Path, rec: Recording, summary: dict[str, Any]) -> None:
    """A run's trajectory.npz into ``out_dir`` (:func:`save_npz`: its arrays go to the disk
    from where they lie)."""
    arrays = run_arrays(rec, summary)
    write_whole(out_dir / "trajectory.npz", lambda f: save_npz(f, arrays))


def write_files(out_dir: Path, summary: dict[str, Any], config_text: str,
                urdf: Path | None = None) -> None:
    """The files of a run but its trajectory.npz into ``out_dir``, with a copy of ``urdf``,
    the summary last (:func:`run_files`)."""
    for name, data in run_files(None, summary, config_text, urdf).items():
        write_whole(out_dir / name, lambda f, data=data: f.write(data))


def run_files(rec: Recording | None, summary: dict[str, Any], config_text: str,
              urdf: Path | None = None) -> dict[str, bytes]:
    """A run's files by name, as :func:`write_arrays` and :func:`write_files` write them
    (without trajectory.npz where ``rec`` is None), the summary last: a folder with a summary
    has all its files."""
    files = {}
    if rec is not None:
        buffer = io.BytesIO()
        save_npz(buffer, run_arrays(rec, summary))
        files["trajectory.npz"] = buffer.getvalue()
    files["config.yaml"] = config_text.encode()
    if urdf is not None:
        files[URDF_COPY] = urdf.read_bytes()
    files["summary.json"] = summary_text(summary).encode()
    return files


def save_npz(f: BinaryIO, arrays: dict[str, Any]) -> None:
    """``arrays`` as ``np.savez(f, **arrays)`` writes them, byte for byte, each C-ordered
    array's bytes handed to the zip file from where they lie (np.savez copies them 16 MiB at
    a time, a copy the figures drawn meanwhile would have beside them)."""
    with zipfile.ZipFile(f, mode="w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name, value in arrays.items():
            array = np.asanyarray(value)
            with zf.open(f"{name}.npy", "w", force_zip64=True) as entry:
                if not array.flags.c_contiguous or array.dtype.hasobject:
                    np.lib.format.write_array(entry, array)
                    continue
                np.lib.format.write_array_header_1_0(
                    entry, np.lib.format.header_data_from_array_1_0(array))
                if array.size:
                    entry.write(array.reshape(-1).view(np.uint8))


def summary_text(summary: dict[str, Any]) -> str:
    """summary.json's text."""
    return json.dumps(summary, indent=2, default=str) + "\n"


class OutputFolder:
    """The folder a run or a comparison is written to, as one unit: :meth:`check` before the
    run; then every file goes into a fresh staging folder (:attr:`staging`), which
    :meth:`commit` swaps in for the old content, so a folder never mixes two runs;
    :meth:`discard` removes it and leaves the old content as it was.

    The staging folder lies beside ``target``, and the swap is two renames. Where ``target``
    cannot be renamed (a mount point: a volume, a tmpfs) or its parent is not writable, the
    staging folder lies inside it and the commit replaces the old files one by one
    (:attr:`in_place`, said by the commands). An interrupted run never replaces a complete
    one: it is committed to :attr:`apart` (``NAME-interrupted`` beside it) instead.

    Only a folder that is new, empty or holds nothing but what prrr_pin writes (a run's files,
    or a comparison's and its runs' folders) may be replaced: a run never deletes anything
    else."""

    def __init__(self, target: Path):
        self.target = target
        self.in_place = False  #: decided by :meth:`check`
        #: where an interrupted run goes when ``target`` holds a complete one
        self.apart = target.with_name(f"{target.name}-interrupted")
        self.committed: Path | None = None  #: where :meth:`commit` put the results

    @property
    def staging(self) -> Path:
        name = f".partial-{os.getpid()}"
        return self.target / name if self.in_place else self.target.with_name(
            f".{self.target.name}{name}")

    def check(self) -> None:
        """Refuse a target that is a file or holds other files (and, where it holds a complete
        run, an :attr:`apart` folder that could not take an interrupted one); create the
        parent folder and write a probe into the staging folder. Raises ResultsError."""
        target = self.target
        _check_replaceable(target)
        self.in_place = target.is_dir() and (_is_mount_point(target) or not _writable(
            target.parent))
        self._probe(self.staging, target, "results")
        if complete(target):
            _check_replaceable(self.apart)
            self._probe(self.apart.with_name(f".{self.apart.name}.probe-{os.getpid()}"),
                        self.apart, "an interrupted run, beside the complete one")

    def _probe(self, folder: Path, shown: Path, what: str) -> None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            (folder / ".probe").write_bytes(b"prrr_pin")
        except OSError as exc:
            raise ResultsError(f"{shown}: cannot write {what} here ({exc.strerror or exc})"
                               ) from None
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    def open(self) -> Path:
        """Create the (empty) staging folder, and the target's parents, and return it."""
        self.discard()
        self.staging.mkdir(parents=True)
        return self.staging

    def commit(self) -> None:
        """Swap the staging folder in (Ctrl-C held off meanwhile); an interrupted run goes to
        :attr:`apart` where the target holds a complete one (where it went:
        :attr:`committed`)."""
        where, old = self.target, None
        if complete(self.target) and not complete(self.staging):
            where = self.apart
        hold = getattr(signal, "pthread_sigmask", None)  # POSIX only
        if hold is not None:
            hold(signal.SIG_BLOCK, set(STOPS))
        try:
            if self.in_place and where == self.target:
                for old in self.target.iterdir():
                    if old != self.staging:
                        _remove(old)
                for new in self.staging.iterdir():
                    os.replace(new, self.target / new.name)
                self.staging.rmdir()
            else:
                if where.exists():
                    old = where.with_name(f".{where.name}.old-{os.getpid()}")
                    os.replace(where, old)
                shutil.move(self.staging, where)  # a rename, or a copy off a mount point
        finally:
            if hold is not None:
                hold(signal.SIG_UNBLOCK, set(STOPS))
        self.committed = where
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def discard(self) -> None:
        shutil.rmtree(self.staging, ignore_errors=True)

    def salvage(self) -> None:
        """After an interruption while writing: commit the runs whose arrays and summary were
        written (``summary.json`` comes last), drop the rest; discard if none was."""
        runs = [self.staging, *(d for d in self.staging.iterdir() if d.is_dir())]
        for run in runs[1:]:
            if not (run / "summary.json").is_file() and run.name != "plots":
                shutil.rmtree(run, ignore_errors=True)
        if _is_output(self.staging):
            self.commit()
        else:
            self.discard()

    def shown(self, message: str) -> str:
        """A message about files in the staging folder, naming them where they will be."""
        return message.replace(str(self.staging), str(self.target))


def _check_replaceable(target: Path) -> None:
    if target.exists() and not target.is_dir():
        raise ResultsError(f"{target}: is a file, not a folder for results")
    foreign = _foreign(target) if target.is_dir() else []
    if foreign:
        raise ResultsError(f"{target}: holds {foreign[0]}, which prrr_pin did not write "
                           "(pick a new or empty folder)")


def _is_mount_point(folder: Path) -> bool:
    """Whether ``folder`` is a mount point (a bind mount of the same file system included,
    which :func:`os.path.ismount` misses): it cannot be renamed."""
    if os.path.ismount(folder):
        return True
    try:
        table = Path("/proc/self/mountinfo").read_text()
    except OSError:
        return False  # not Linux
    where = str(folder.resolve())
    # the fifth field, with space, tab, newline and backslash escaped as octal
    return any(line.split()[4].encode().decode("unicode_escape") == where
               for line in table.splitlines() if len(line.split()) > 4)


def _writable(folder: Path) -> bool:
    return os.access(folder, os.W_OK | os.X_OK)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


def complete(folder: Path) -> bool:
    """Whether ``folder`` holds a complete run, or a comparison all of whose runs are
    complete: their summaries written, none interrupted."""
    if not folder.is_dir():
        return False
    summaries = [folder / "summary.json"]
    if not summaries[0].is_file():
        summaries = [run / "summary.json" for run in folder.iterdir()
                     if (run / "summary.json").is_file()]
    try:
        return bool(summaries) and not any(
            json.loads(path.read_text()).get("interrupted", True) for path in summaries)
    except (OSError, ValueError):
        return False


#: what a run's or a comparison's folder holds; plus, for a comparison, its runs' folders
WRITTEN = frozenset({
    "trajectory.npz", "summary.json", "config.yaml", URDF_COPY, "plots", "replay.html",
    "metrics.csv", "metrics.md",
})


def _is_output(folder: Path) -> bool:
    return (folder / "summary.json").is_file() or any(
        (child / "summary.json").is_file() for child in folder.iterdir() if child.is_dir()
    )


def _foreign(folder: Path, depth: int = 0) -> list[Path]:
    """What ``folder`` holds that prrr_pin does not write: any entry but a run's files, a
    run's folder inside a comparison, or a file left half-written (``.name.tmp``)."""
    found = []
    for entry in folder.iterdir():
        # besides a run's files: a file left half-written, a staging folder left by a kill
        ours = entry.name in WRITTEN or entry.name.startswith(".partial-") or (
            entry.name.startswith(".") and entry.name.endswith(".tmp"))
        if not ours and depth == 0 and entry.is_dir() and (entry / "summary.json").is_file():
            found += _foreign(entry, depth + 1)  # a comparison's run
        elif not ours:
            found.append(entry)
    return found


def read_run(run_dir: str | Path) -> tuple[Recording, dict[str, Any]]:
    """(recording, summary) of a run folder. Raises ResultsError."""
    run_dir = Path(run_dir)
    npz, summary_file = run_dir / "trajectory.npz", run_dir / "summary.json"
    if not npz.is_file() or not summary_file.is_file():
        raise ResultsError(f"{run_dir}: no run here (trajectory.npz and summary.json missing)")
    try:
        with np.load(npz) as data:
            arrays = {name: data[name] for name in ARRAYS}
            # a run without its energy account (one interrupted during it) still reads
            accounted = all(name in data for name in ENERGY_ARRAYS)
            record = EnergyRecord(**{n: data[n] for n in ENERGY_ARRAYS}) if accounted else None
            cleared = all(name in data for name in CLEARANCE_ARRAYS)
            near = ClearanceRecord(**{n: data[n] if data[n].ndim else float(data[n])
                                      for n in CLEARANCE_ARRAYS}) if cleared else None
            held = (ContactRecord(**{n: data[n] for n in CONTACT_ARRAYS})
                    if all(name in data for name in CONTACT_ARRAYS) else None)
    except KeyError as exc:
        raise ResultsError(f"{npz}: no array {exc} (not a run prrr_pin wrote)") from None
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ResultsError(f"{npz}: not a readable numpy archive ({type(exc).__name__})") from None
    try:
        summary = json.loads(summary_file.read_text())
    except (OSError, ValueError) as exc:
        raise ResultsError(f"{summary_file}: not readable JSON ({type(exc).__name__})") from None
    n = arrays["qdot"].shape[0] if arrays["qdot"].ndim == 2 else -1
    per_step = [arrays[name] for name in Recording.PER_STEP]
    per_sample = [arrays[name] for name in Recording.PER_SAMPLE]
    for kind, found in ((EnergyRecord, record), (ClearanceRecord, near), (ContactRecord, held)):
        if found is not None:
            per_step += [getattr(found, name) for name in kind.PER_STEP]
            per_sample += [getattr(found, name) for name in kind.PER_SAMPLE]
    if (
        n < 0
        or any(a.shape[:1] != (n,) for a in per_step)
        or any(a.shape[:1] != (n + 1,) for a in per_sample)
        or not isinstance(summary, dict)
    ):
        raise ResultsError(f"{npz}: arrays of inconsistent lengths (not a run prrr_pin wrote)")
    interrupted = bool(summary.get("interrupted", False))
    if isinstance(summary.get("config"), dict):  # a folder of an earlier spelling reads as today's
        summary["config"] = respelled(summary["config"])
    try:
        tasks = tuple(task_block(entry) for entry in summary.get("tasks", []))
    except (KeyError, TypeError, ValueError):
        raise ResultsError(f"{summary_file}: its tasks are not prrr_pin's") from None
    return Recording(**arrays, interrupted=interrupted, energy=record, clearance=near,
                     contacts=held, tasks=tasks), summary


def task_entry(block: TaskBlock) -> dict[str, Any]:
    """A task's block as summary.json's ``tasks`` lists it: its name, the unit of its error,
    the axes of the point it is (if any), the frame it marks (or null), whether its point is
    the centre of mass, and its columns of task_error [first, end)."""
    view, rows = block
    return {"name": view.name, "unit": view.unit, "axes": [AXES[i] for i in view.axes],
            "frame_id": view.frame_id, "com": view.com, "columns": [rows.start, rows.stop]}


def task_block(entry: dict[str, Any]) -> TaskBlock:
    """The block of a summary's ``tasks`` entry (:func:`task_entry`)."""
    first, end = map(int, entry["columns"])
    frame = entry["frame_id"]
    view = TaskView(str(entry["name"]), str(entry["unit"]),
                    tuple(AXES.index(a) for a in entry["axes"]),
                    None if frame is None else int(frame), bool(entry.get("com", False)))
    return view, slice(first, end)


def flat_metrics(metrics: dict[str, Any]) -> dict[str, Any]:
    """A summary's ``metrics`` as one level: nested keys joined by dots
    (``energy.torque_peak.q1``), values as they are."""
    flat: dict[str, Any] = {}

    def walk(prefix: str, node: Any) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                walk(f"{prefix}.{key}" if prefix else key, value)
        else:
            flat[prefix] = node

    walk("", metrics)
    return flat


#: the columns of ``metrics.md``: (heading, key of :func:`flat_metrics`)
TABLE = (
    ("failed / scaled / limited steps", None),
    ("tracking max [m]", "tracking_error_max"),
    ("tracking final [m]", "tracking_error_final"),
    ("kinetic integral [J s]", "energy.kinetic_integral"),
    ("kinetic peak [J]", "energy.kinetic_peak"),
    ("work [J]", "energy.work"),
    ("positive work [J]", "energy.positive_work"),
    ("Joule losses [s]", "energy.joule_losses"),
    ("U change [J]", "energy.potential_change"),
    ("peak torque / effort limit", "energy.effort_ratio_peak"),
    ("start jump [rad/s or m/s]", "energy.start_velocity_jump"),
    ("least distance [m]", "collision.least_distance"),
    ("Joule losses / optimum's", "joule_losses_over_optimum"),
    ("tracking max / optimum's", "tracking_max_over_optimum"),
)


def write_metrics_table(out_dir: Path, runs: Sequence[tuple[str, dict[str, Any]]]) -> None:
    """``metrics.csv`` (every metric of every run, a row per run, full precision) and
    ``metrics.md`` (the tracking and energy figures side by side, 3 significant digits) for
    labelled summaries."""
    rows = [{"run": label, **_objective_columns(s)} | flat_metrics(s["metrics"])
            for label, s in runs]
    _over_optimum(rows, [s for _, s in runs])
    columns = list(dict.fromkeys(key for row in rows for key in row))
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)  # a float as its shortest exact repr, None as an empty field
    write_whole(out_dir / "metrics.csv", lambda f: f.write(text.getvalue().encode()))
    # a column no run has (the collision limit's, in runs without one) is left out
    shown = [(h, key) for h, key in TABLE if key is None or any(key in row for row in rows)]
    headings = ["run", "method", "metric", "wp", *(h for h, _ in shown)]
    lines = ["| " + " | ".join(headings) + " |", "|" + "---|" * len(headings)]
    for row in rows:
        cells = [row["run"], row["method"], row["metric"], _cell(row["wp"])]
        for _, key in shown:
            if key is None:
                counts = [row.get(f"status_counts.{name}", 0) for name in ("FAILED", "SCALED",
                                                                            "LIMITED")]
                cells.append(" / ".join(map(str, counts)))
            else:
                cells.append(_cell(row.get(key)))
        lines.append("| " + " | ".join(cells) + " |")
    table = "\n".join(lines) + "\n"
    write_whole(out_dir / "metrics.md", lambda f: f.write(table.encode()))


def _objective_columns(summary: dict[str, Any]) -> dict[str, Any]:
    """A run's method, its kinetic term's metric and its potential term's weight (0 without
    one), from its summary's config; the optimum's is "optimum", with its energy measure."""
    if "optimal" in summary:
        return {"method": "optimum", "metric": summary["optimal"]["options"]["energy"],
                "wp": None}
    config = summary["config"]
    terms = {term["type"]: term for term in reversed(config["objective"])}  # the first of each
    return {"method": config["ik"]["method"], "metric": terms.get("kinetic", {}).get("metric"),
            "wp": terms.get("potential", {}).get("wp", 0.0)}


def _over_optimum(rows: list[dict[str, Any]], summaries: list[dict[str, Any]]) -> None:
    """Each row's Joule losses and largest tracking error over the optimum's, where one of
    the runs is an optimum (the first, if several)."""
    optimum = next((row for row, s in zip(rows, summaries, strict=True) if "optimal" in s),
                   None)
    if optimum is None:
        return
    for row in rows:
        for key, ratio in (("energy.joule_losses", "joule_losses_over_optimum"),
                           ("tracking_error_max", "tracking_max_over_optimum")):
            value, reference = row.get(key), optimum.get(key)
            row[ratio] = value / reference if value is not None and reference else None


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:.3g}"
    return str(value)
