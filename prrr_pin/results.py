"""A recorded run on disk: ``trajectory.npz`` (arrays), ``summary.json`` (config and metrics),
``config.yaml`` (the file as given). Each file is written whole: to a temporary name, then
renamed, so a reader never sees half a file."""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from .loop import PHASES, Recording
from .methods import Status

ARRAYS = (
    "t", "q", "qdot", "qdot_min", "qdot_max", "x", "x_des", "xdot_des", "status", "step_time",
    "orientation_error",
)


class ResultsError(ValueError):
    """A folder that holds no readable run."""


def metrics(rec: Recording, wall_time: float) -> dict[str, Any]:
    """Tracking error [m] (and [rad] for pose tasks), bound violation, status counts, step
    times [us] of a run (whole steps, and the median of each phase)."""
    error = np.linalg.norm(rec.x - rec.x_des, axis=1)
    over = np.maximum(rec.qdot - rec.qdot_max, rec.qdot_min - rec.qdot)
    step_us = rec.step_time * 1e6
    total_us = step_us.sum(axis=1)
    summary = {
        "steps": rec.n_steps,
        "tracking_error_max": float(error.max()),
        "tracking_error_rms": float(np.sqrt(np.mean(error**2))),
        "tracking_error_final": float(error[-1]),
        "bound_violation_max": float(max(over.max(), 0.0)) if over.size else 0.0,
        "status_counts": {s.name: int(np.sum(rec.status == s)) for s in Status},
        "step_time_median_us": float(np.median(total_us)) if total_us.size else 0.0,
        "step_time_p95_us": float(np.percentile(total_us, 95)) if total_us.size else 0.0,
        "phase_median_us": {
            phase: float(np.median(step_us[:, i])) if total_us.size else 0.0
            for i, phase in enumerate(PHASES)
        },
        "wall_time_s": wall_time,
    }
    if rec.orientation_error.shape[1]:  # a pose task
        angle = np.linalg.norm(rec.orientation_error, axis=1)
        summary["orientation_error_max"] = float(angle.max())
        summary["orientation_error_final"] = float(angle[-1])
    return summary


def write_whole(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """Write a file through ``write(f)`` to a temporary name, then rename it into place."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        write(f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def write_run(
    out_dir: Path, rec: Recording, summary: dict[str, Any], config_text: str
) -> None:
    """Write the three files of a run into ``out_dir`` (created if needed)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    arrays = {name: getattr(rec, name) for name in ARRAYS}
    write_whole(out_dir / "trajectory.npz", lambda f: np.savez(f, **arrays))
    text = json.dumps(summary, indent=2, default=str) + "\n"
    write_whole(out_dir / "summary.json", lambda f: f.write(text.encode()))
    write_whole(out_dir / "config.yaml", lambda f: f.write(config_text.encode()))


def read_run(run_dir: str | Path) -> tuple[Recording, dict[str, Any]]:
    """(recording, summary) of a run folder. Raises ResultsError."""
    run_dir = Path(run_dir)
    npz, summary_file = run_dir / "trajectory.npz", run_dir / "summary.json"
    if not npz.is_file() or not summary_file.is_file():
        raise ResultsError(f"{run_dir}: no run here (trajectory.npz and summary.json missing)")
    try:
        with np.load(npz) as data:
            arrays = {name: data[name] for name in ARRAYS}
    except KeyError as exc:
        raise ResultsError(f"{npz}: no array {exc} (not a run prrr_pin wrote)") from None
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ResultsError(f"{npz}: not a readable numpy archive ({type(exc).__name__})") from None
    try:
        summary = json.loads(summary_file.read_text())
    except (OSError, ValueError) as exc:
        raise ResultsError(f"{summary_file}: not readable JSON ({type(exc).__name__})") from None
    n = arrays["qdot"].shape[0] if arrays["qdot"].ndim == 2 else -1
    per_step = ("qdot_min", "qdot_max", "status", "step_time")
    per_sample = ("t", "q", "x", "x_des", "xdot_des", "orientation_error")
    if (
        n < 0
        or any(arrays[name].shape[:1] != (n,) for name in per_step)
        or any(arrays[name].shape[:1] != (n + 1,) for name in per_sample)
        or not isinstance(summary, dict)
    ):
        raise ResultsError(f"{npz}: arrays of inconsistent lengths (not a run prrr_pin wrote)")
    return Recording(**arrays, interrupted=bool(summary.get("interrupted", False))), summary
