"""Figures of recorded runs: joint angles, joint velocities with their bounds, the path in the
task plane, tracking error (position, and orientation for pose tasks). Every figure takes a
list of labelled runs, so one run and a comparison of several are drawn by the same code."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from .loop import Recording

Run = tuple[str, Recording]  # (label, recording)


def _per_joint(runs: Sequence[Run], names: Sequence[str], what: str, ylabel: str):
    """One panel per column of ``rec.q`` or ``rec.qdot``; qdot panels draw the box too."""
    n = getattr(runs[0][1], what).shape[1]
    names = list(names) if len(names) == n else [f"{what}[{j}]" for j in range(n)]
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.7 * n + 0.6), sharex=True, squeeze=False)
    for j, ax in enumerate(axes[:, 0]):
        for i, (label, rec) in enumerate(runs):
            t = rec.t if what == "q" else rec.t[:-1]
            line, = ax.plot(t, getattr(rec, what)[:, j], label=label, lw=1.3)
            if what == "qdot" and np.isfinite(rec.qdot_max[:, j]).any():
                style = {"color": line.get_color(), "lw": 0.8, "ls": "--"}
                ax.plot(t, rec.qdot_max[:, j], **style, label="bounds" if i == 0 else None)
                ax.plot(t, rec.qdot_min[:, j], **style)
        ax.set_ylabel(f"{names[j]} [{ylabel}]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def joint_angles(runs: Sequence[Run], joint_names: Sequence[str]):
    return _per_joint(runs, joint_names, "q", "m or rad")


def joint_velocities(runs: Sequence[Run], joint_names: Sequence[str]):
    return _per_joint(runs, joint_names, "qdot", "m/s or rad/s")


def path(runs: Sequence[Run], task_axes: Sequence[str]):
    """The frame's path against the desired one, in the plane of the two task axes along which
    the desired path moves most."""
    fig, ax = plt.subplots(figsize=(6, 6))
    first = runs[0][1]
    a, b = (0, 0) if len(task_axes) == 1 else sorted(np.argsort(-np.ptp(first.x_des, axis=0))[:2])
    ax.plot(first.x_des[:, a], first.x_des[:, b], "k--", lw=1.0, label="desired")
    for label, rec in runs:
        ax.plot(rec.x[:, a], rec.x[:, b], lw=1.4, label=label)
    ax.plot(first.x[0, a], first.x[0, b], "ko", ms=4, label="start")
    ax.set_xlabel(f"{task_axes[a]} [m]")
    ax.set_ylabel(f"{task_axes[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def tracking_error(runs: Sequence[Run]):
    """Position error [m]; and, for pose tasks, the orientation error angle |e| [rad]."""
    pose = any(rec.orientation_error.shape[1] for _, rec in runs)
    fig, axes = plt.subplots(2 if pose else 1, 1, figsize=(8, 5.5 if pose else 3.5), sharex=True,
                             squeeze=False)
    for label, rec in runs:
        error = np.linalg.norm(rec.x - rec.x_des, axis=1)
        axes[0, 0].semilogy(rec.t, np.maximum(error, 1e-12), lw=1.3, label=label)
        if pose and rec.orientation_error.shape[1]:
            angle = np.linalg.norm(rec.orientation_error, axis=1)
            axes[1, 0].semilogy(rec.t, np.maximum(angle, 1e-12), lw=1.3, label=label)
    axes[0, 0].set_ylabel("|x_d - x| [m]")
    if pose:
        axes[1, 0].set_ylabel("|log3(R_d^T R)| [rad]")
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def save_all(
    runs: Sequence[Run], joint_names: Sequence[str], task_axes: Sequence[str], out_dir: Path
) -> list[Path]:
    """Write the four figures as PNG into ``out_dir``; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = {
        "joint_angles": joint_angles(runs, joint_names),
        "joint_velocities": joint_velocities(runs, joint_names),
        "path": path(runs, task_axes),
        "tracking_error": tracking_error(runs),
    }
    written = []
    for name, fig in figures.items():
        target = out_dir / f"{name}.png"
        tmp = out_dir / f".{name}.tmp.png"
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        tmp.replace(target)
        written.append(target)
    return written
