"""A sweep's table and its trade-off: ``sweep.parquet`` and ``sweep.csv`` (a row per point),
``pareto.png`` (energy against tracking error, the Pareto-optimal points marked and labelled
by their settings) and ``sweep.md`` (those points as tables). Each file is written whole."""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .store import Store

TRACKING = ("tracking_error_rms", "tracking error RMS [m]")
#: the energies traded against tracking: (column, axis label)
ENERGIES = (
    ("energy.positive_work", "positive work [J]"),
    ("energy.kinetic_integral", "kinetic-energy integral [J s]"),
)
FIRST = ("point", "base")  #: the columns before the settings
AFTER = ("status", "error", "worker")  #: the columns after them, before the metrics


def columns(rows: Sequence[dict[str, Any]], settings: Sequence[str]) -> list[str]:
    """The table's columns: the point, its settings, its status, then every metric."""
    head = [*FIRST, *settings, *AFTER]
    return head + [key for key in dict.fromkeys(k for row in rows for k in row) if key not in head]


def pareto_mask(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The points no other point beats in both x and y (lower is better); equal points are
    optimal together."""
    optimal = np.zeros(x.size, dtype=bool)
    best_y, best_x = math.inf, math.nan
    for i in np.lexsort((y, x)):
        if y[i] < best_y or (y[i] == best_y and x[i] == best_x):
            optimal[i] = True
            best_y, best_x = y[i], x[i]
    return optimal


def labels(frame: Any, settings: Sequence[str]) -> list[str]:
    """A point's settings in a few words: ``wp=0.25, wt=300`` (the last part of each key,
    unless two keys share it), with the base's name when the sweep has several."""
    short = [key.rsplit(".", 1)[-1] for key in settings]
    names = [s if short.count(s) == 1 else key for s, key in zip(short, settings, strict=True)]
    several = frame["base"].nunique() > 1
    out = []
    for _, row in frame.iterrows():
        cells = [(name, _number(row[key])) for name, key in zip(names, settings, strict=True)]
        parts = [f"{name}={cell}" for name, cell in cells if cell != "-"]
        if several:
            parts.insert(0, Path(str(row["base"])).stem)
        out.append(", ".join(parts) or str(row["point"]))
    return out


def _scale(values: np.ndarray) -> str:
    """Logarithmic for positive values spanning more than a decade."""
    positive = values[np.isfinite(values)]
    return "log" if positive.size and positive.min() > 0 and (
        positive.max() > 10 * positive.min()) else "linear"


def _number(value: Any) -> str:
    """A cell: a float to 3 digits; a setting the point does not give (NaN in its column) as
    ``-``, the base's value."""
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.3g}"
    return str(value)


def with_failed_steps(frame: Any) -> Any:
    """The points done whose run had FAILED steps (no solution on some step): they are
    marked in the table and kept off the Pareto front."""
    done = frame["status"] == "done"
    if "status_counts.FAILED" not in frame:  # rows without the metrics: none counted
        return done & False
    return done & (frame["status_counts.FAILED"].fillna(0) > 0)


def write_table(out: Store, rows: Sequence[dict[str, Any]], settings: Sequence[str]) -> Any:
    """``sweep.parquet`` and ``sweep.csv`` of the rows; returns the table (pandas)."""
    import pandas as pd

    frame = pd.DataFrame(list(rows), columns=columns(rows, settings))
    frame = frame.sort_values("point", kind="stable").reset_index(drop=True)
    out.write("sweep.parquet", lambda f: frame.to_parquet(f, index=False))
    out.put("sweep.csv", frame.to_csv(index=False, lineterminator="\n").encode())
    return frame


def write_pareto(out: Store, frame: Any, settings: Sequence[str]) -> int:
    """``pareto.png`` and ``sweep.md`` from the done points; returns how many there are."""
    fig, lines, done = pareto(frame, settings)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    out.put("pareto.png", buffer.getvalue())
    out.put("sweep.md", ("\n".join(lines) + "\n").encode())
    return done


def pareto(frame: Any, settings: Sequence[str]) -> tuple[Any, list[str], int]:
    """(the figure, the lines of ``sweep.md``, how many points are done) of a sweep's table:
    the fronts of the points done without FAILED steps."""
    from matplotlib.figure import Figure

    marked = with_failed_steps(frame)
    done = frame[(frame["status"] == "done") & ~marked].reset_index(drop=True)
    fig = Figure(figsize=(12, 5), layout="constrained")
    lines = [f"# Sweep: {len(done) + int(marked.sum())} of {len(frame)} points done", ""]
    if marked.any():
        lines += [f"{int(marked.sum())} of them had FAILED steps (no solution within the "
                  "bounds) and are on no front: " + ", ".join(frame["point"][marked]), ""]
    for ax, (column, label) in zip(fig.subplots(1, len(ENERGIES)), ENERGIES, strict=True):
        ax.set_xlabel(TRACKING[1])
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if done.empty or column not in done:
            continue
        x, y = done[TRACKING[0]].to_numpy(float), done[column].to_numpy(float)
        ax.set_xscale(_scale(x))
        ax.set_yscale(_scale(y))
        best = pareto_mask(x, y)
        ax.scatter(x[~best], y[~best], s=14, color="0.65", label="dominated")
        order = np.argsort(x[best])
        ax.plot(x[best][order], y[best][order], "o-", color="C3", ms=5, label="Pareto-optimal")
        front = done[best].iloc[order]
        ax.margins(0.08)
        texts = labels(front, settings)
        for k, (text, xi, yi) in enumerate(zip(texts, x[best][order], y[best][order],
                                               strict=True)):
            # alternately above and below the front, so that neighbours do not overlap; on
            # the side of the axes' middle, so that the label stays inside; outside the
            # layout, so that a long label does not squeeze the axes
            right = k >= len(texts) / 2
            ax.annotate(text, (xi, yi), textcoords="offset points", fontsize=7,
                        ha="right" if right else "left",
                        xytext=(-5 if right else 5, 6 if k % 2 == 0 else -11)
                        ).set_in_layout(False)
        ax.legend(fontsize=8)
        ax.set_title(f"{best.sum()} Pareto-optimal of {len(done)}", fontsize=10)
        lines += _markdown(front, settings, column, label)
    return fig, lines, len(done)


def _markdown(front: Any, settings: Sequence[str], column: str, label: str) -> list[str]:
    head = [*settings, TRACKING[1], label, "tracking final [m]", "point"]
    lines = [f"## Pareto-optimal: {label.split(' [')[0]} against tracking", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, row in front.iterrows():
        cells = [_number(row[key]) for key in settings]
        cells += [_number(row[TRACKING[0]]), _number(row[column]),
                  _number(row["tracking_error_final"]), str(row["point"])]
        lines.append("| " + " | ".join(cells) + " |")
    return [*lines, ""]
