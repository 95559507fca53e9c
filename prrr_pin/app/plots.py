"""Figures of recorded runs: joint angles, joint velocities with their bounds, each point
task's path, each task's tracking error, energy and power, joint torques with their effort
limits, and the collision limit's least distance. Every figure takes a
list of labelled runs, so one run and a comparison of several are drawn by the same code."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatter

from ..schema import AXES
from ..step.loop import CHUNK, chunks
from ..step.paths import PosesAlong, TaskPath, task_paths
from ..step.recording import Recording
from .results import write_whole
from .shown import BUCKETS, envelope, evenly

Run = tuple[str, Recording]  # (label, recording)


Positions = Callable[[np.ndarray], np.ndarray]  # configurations (N, nq) -> positions (N, nv)

#: [in] the margins around the panels (left: the tick and axis labels; bottom: the time axis)
#: and the gap between stacked panels: fixed, where a tight layout would draw each figure once
#: more to measure its labels
LEFT, RIGHT, BOTTOM, TOP, GAP = 1.0, 0.25, 0.5, 0.3, 0.3


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_TIMES = "\N{MULTIPLICATION SIGN}"


class PowerLabels(LogFormatter):
    """A log axis's tick labels as powers of ten in plain text, 10⁻⁵ and 3×10⁻⁵, on the ticks
    matplotlib's own label (in mathtext, whose parser costs a command's first log axis about
    0.1 s)."""

    def _num_to_string(self, x: float, vmin: float, vmax: float) -> str:
        exponent = math.floor(math.log10(x) + 1e-9)
        coefficient = round(x / 10.0**exponent)
        if coefficient == 10:
            coefficient, exponent = 1, exponent + 1
        power = "10" + str(exponent).translate(_SUPERSCRIPT)
        return power if coefficient == 1 else f"{coefficient}{_TIMES}{power}"


def _log_scale(ax: Axes) -> None:
    """``ax``'s y axis logarithmic, labelled by :class:`PowerLabels`."""
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(PowerLabels())
    ax.yaxis.set_minor_formatter(PowerLabels())


def _placed(fig: Figure) -> Figure:
    """``fig`` with its panels, a column of them, placed within the fixed margins."""
    width, height = fig.get_size_inches()
    rows = fig.axes[0].get_gridspec().nrows
    panel = (height - BOTTOM - TOP - GAP * (rows - 1)) / rows
    fig.subplots_adjust(left=LEFT / width, right=1 - RIGHT / width, bottom=BOTTOM / height,
                        top=1 - TOP / height, hspace=GAP / panel)
    return fig


def _per_joint(
    runs: Sequence[Run], names: Sequence[str], what: str, ylabel: str,
    limit: np.ndarray | None = None, positions: Positions | None = None,
):
    """One panel per column of ``rec.q`` (through ``positions``: a continuous joint's angle,
    not its cos and sin), ``rec.qdot`` or ``rec.energy.torque``; qdot panels draw each run's
    velocity box, torque panels the effort limits ``limit`` where finite."""

    def plotted(rec: Recording) -> np.ndarray:
        if what == "torque":
            return rec.energy.torque
        return positions(rec.q) if what == "q" and positions is not None else getattr(rec, what)

    series = [(label, rec, plotted(rec)) for label, rec in runs]
    n = series[0][2].shape[1]
    names = list(names) if len(names) == n else [f"{what}[{j}]" for j in range(n)]
    fig = Figure(figsize=(8, 1.7 * n + 0.6))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    for j, ax in enumerate(axes[:, 0]):
        for i, (label, rec, values) in enumerate(series):
            t = rec.t if what == "q" else rec.t[:-1]
            line, = ax.plot(*envelope(t, values[:, j]), label=label, lw=1.3)
            if what == "qdot" and np.isfinite(rec.qdot_max[:, j]).any():
                style = {"color": line.get_color(), "lw": 0.8, "ls": "--"}
                ax.plot(*envelope(t, rec.qdot_max[:, j]), **style,
                        label="bounds" if i == 0 else None)
                ax.plot(*envelope(t, rec.qdot_min[:, j]), **style)
        bound = limit[j] if limit is not None and np.isfinite(limit[j]) else 0.0
        if bound:
            for side in (bound, -bound):
                ax.axhline(side, color="k", lw=0.8, ls="--",
                           label="effort limit" if side > 0 else None)
        if what == "torque":
            _clip_spikes(ax, [(label, rec.t[:-1], v[:, j]) for label, rec, v in series], bound)
        ax.set_ylabel(f"{names[j]} [{ylabel}]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    return _placed(fig)


def _clip_spikes(ax, curves: Sequence[tuple[str, np.ndarray, np.ndarray]],
                 limit: float = 0.0) -> None:
    """A spike (the jump from rest at t = 0 asks for a large acceleration) would flatten the
    rest of the curves (label, t, values): where the largest ``|value|`` exceeds 20 times the 99th
    percentile, the axis spans the values below that (and +-``limit``) and names the largest
    value it leaves off."""
    values = np.concatenate([v for _, _, v in curves])
    if values.size == 0:
        return
    size = np.abs(values)
    cut = 20.0 * np.percentile(size, 99)
    if not size.max() > cut:
        return
    kept = values[size <= cut]
    low, high = min(kept.min(), -limit), max(kept.max(), limit)
    margin = 0.1 * (high - low) or 1.0
    ax.set_ylim(low - margin, high + margin)
    label, t, v = max(curves, key=lambda c: np.abs(c[2]).max() if c[2].size else 0.0)
    k = int(np.argmax(np.abs(v)))
    ax.text(0.01, 0.96, f"off scale: {v[k]:.3g} at t = {t[k]:.3g} s ({label})",
            transform=ax.transAxes, va="top", fontsize=8,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})


def joint_angles(runs: Sequence[Run], joint_names: Sequence[str],
                 positions: Positions | None = None):
    return _per_joint(runs, joint_names, "q", "m or rad", positions=positions)


def joint_velocities(runs: Sequence[Run], joint_names: Sequence[str]):
    return _per_joint(runs, joint_names, "qdot", "m/s or rad/s")


def torques(runs: Sequence[Run], joint_names: Sequence[str], effort_limit: np.ndarray):
    """Joint torques (forces for prismatic joints) of the energy account, with the URDF's
    effort limits where declared."""
    return _per_joint(runs, joint_names, "torque", "N m or N", effort_limit)


def energy(runs: Sequence[Run]):
    """Kinetic energy T, potential energy U relative to the start, and mechanical power P of
    the energy account, against time."""
    fig = Figure(figsize=(8, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for label, rec in runs:
        U = rec.energy.potential_energy
        axes[0].plot(*envelope(rec.t[:-1], rec.energy.kinetic_energy), lw=1.3, label=label)
        axes[1].plot(*envelope(rec.t, U - U[0]), lw=1.3, label=label)
        axes[2].plot(*envelope(rec.t[:-1], rec.energy.power), lw=1.3, label=label)
    _clip_spikes(axes[2], [(label, rec.t[:-1], rec.energy.power) for label, rec in runs])
    for ax, ylabel in zip(axes, ("T [J]", "U - U(0) [J]", "P [W]"), strict=True):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return _placed(fig)


def path(runs: Sequence[tuple[str, list[TaskPath]]]):
    """Each point task's actual path, a line per run, against its desired one, dashed (the
    first run's), in the plane of the two world axes along which the desired paths move most
    (:mod:`prrr_pin.step.paths`); a task after the first named in its lines."""
    fig = Figure(figsize=(6, 6))
    ax = fig.subplots()
    first = runs[0][1]
    spread = np.ptp(np.vstack([p.desired for p in first]), axis=0)
    a, b = sorted(np.argsort(-spread, kind="stable")[:2])
    for n, task in enumerate(first):
        named = "" if len(first) == 1 else f": {task.view.name}"
        ax.plot(task.desired[:, a], task.desired[:, b], "k--" if n == 0 else "k:", lw=1.0,
                label=f"desired{named}")
    for label, paths in runs:
        for task in paths:
            named = "" if len(paths) == 1 else f": {task.view.name}"
            ax.plot(task.actual[:, a], task.actual[:, b], lw=1.4, label=f"{label}{named}")
    ax.plot(first[0].actual[0, a], first[0].actual[0, b], "ko", ms=4, label="start")
    ax.set_xlabel(f"{AXES[a]} [m]")
    ax.set_ylabel(f"{AXES[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _placed(fig)


def tracking_error(runs: Sequence[Run]):
    """Each task's error ``|e|``, a panel per unit of error ([m] for positions, [rad] for
    orientations), a line per run and task (:class:`~prrr_pin.step.recording.TaskView`)."""
    units = list(dict.fromkeys(view.unit for _, rec in runs for view, _ in rec.tasks))
    fig = Figure(figsize=(8, 2.0 + 1.5 * len(units)))
    axes = fig.subplots(len(units), 1, sharex=True, squeeze=False)[:, 0]
    for label, rec in runs:
        for view, rows in rec.tasks:
            ax = axes[units.index(view.unit)]
            alone = sum(other.unit == view.unit for other, _ in rec.tasks) == 1
            error = np.empty(len(rec.t))  # CHUNK samples at a time: a long run's temporaries
            for samples in chunks(len(error), CHUNK):
                error[samples] = np.linalg.norm(rec.task_error[samples, rows], axis=1)
            ax.plot(*envelope(rec.t, np.maximum(error, 1e-12, out=error)), lw=1.3,
                    label=label if alone else f"{label}: {view.name}")
    for ax, unit in zip(axes, units, strict=True):
        _log_scale(ax)
        ax.set_ylabel(f"|e| [{unit}]" if unit else "|e|")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return _placed(fig)


def clearance(runs: Sequence[Run]):
    """The least distance over the collision limit's pairs against time, a line per run, with
    the first run's safety distance d_s and influence distance d_i, and contact (0)."""
    fig = Figure(figsize=(8, 3.6))
    ax = fig.subplots()
    for label, rec in runs:
        ax.plot(*envelope(rec.t, rec.clearance.least_distance), lw=1.3, label=label)
    near = runs[0][1].clearance
    ax.axhline(near.influence_distance, color="0.5", lw=0.8, ls=":",
               label=f"influence d_i = {near.influence_distance:g} m")
    ax.axhline(near.safety_distance, color="k", lw=0.8, ls="--",
               label=f"safety d_s = {near.safety_distance:g} m")
    ax.axhline(0.0, color="r", lw=0.8, label="contact")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("least distance [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return _placed(fig)


def contact_forces(runs: Sequence[Run]):
    """What the held frames' contacts supply and how well they held, against time: the
    normal force (world z) of each under the least-norm split, the first run's; the total of
    each run, with zero, below which the ground would have to pull; each run's largest drift
    of a held frame from where it is held (log)."""
    fig = Figure(figsize=(8, 7.5))
    axes = fig.subplots(3, 1, sharex=True)
    first = runs[0][1]
    for name, force in zip(first.contacts.contact_frames, first.contacts.normal_force().T,
                           strict=True):
        axes[0].plot(*envelope(first.t[:-1], force), lw=1.2, label=str(name))
    for label, rec in runs:
        axes[1].plot(*envelope(rec.t[:-1], rec.contacts.normal_force().sum(axis=1)), lw=1.3,
                     label=label)
        drift = np.maximum(rec.contacts.contact_drift.max(axis=1), 1e-12)
        axes[2].plot(*envelope(rec.t, drift), lw=1.3, label=label)
    _log_scale(axes[2])
    for ax, ylabel in zip(axes[:2], ("each frame's [N]", "total normal force [N]"),
                          strict=True):
        ax.axhline(0.0, color="r", lw=0.8)
        ax.set_ylabel(ylabel)
    axes[2].set_ylabel("largest drift [m]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    return _placed(fig)


def save_all(
    runs: Sequence[Run], joint_names: Sequence[str], effort_limit: np.ndarray, out_dir: Path,
    positions: Positions | None = None, along: PosesAlong | None = None,
) -> list[Path]:
    """Write the figures as PNG into ``out_dir``; returns their paths. The energy and torque
    figures need every run's energy account; ``positions`` turns configurations into joint
    positions (:meth:`prrr_pin.robot.Robot.positions`; default: q as recorded), ``along``
    places the frames of the path figure (:func:`prrr_pin.step.paths.poses_along`; without it, or
    without a point task, no path figure); the clearance figure needs every run's clearance,
    the contact-force figure every run's contacts."""
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = {
        "joint_angles": lambda: joint_angles(runs, joint_names, positions),
        "joint_velocities": lambda: joint_velocities(runs, joint_names),
        "tracking_error": lambda: tracking_error(runs),
    }
    if along is not None:
        paths = [(label, task_paths(rec, along, evenly(len(rec.t), 4 * BUCKETS)))
                 for label, rec in runs]
        if paths[0][1]:
            figures["path"] = lambda: path(paths)
    if all(rec.clearance is not None for _, rec in runs):
        figures["clearance"] = lambda: clearance(runs)
    if all(rec.energy is not None for _, rec in runs):
        figures["energy"] = lambda: energy(runs)
        figures["torques"] = lambda: torques(runs, joint_names, effort_limit)
    if all(rec.contacts is not None for _, rec in runs):
        figures["contact_forces"] = lambda: contact_forces(runs)
    written = []
    for name, draw in figures.items():
        fig = draw()
        target = out_dir / f"{name}.png"
        write_whole(target, lambda f, fig=fig: fig.savefig(f, format="png", dpi=110))
        written.append(target)
    return written
