"""What a figure or a trace can show of a long run: no more points than it has room for.

A figure 880 pixels wide shows at most two values per pixel column (the lowest and the
highest), so a time series of a million samples is drawn from the samples that are the
extremes of its ``buckets`` equal slices of time (:func:`envelope`): the picture is the same,
a spike included. A path line in space keeps evenly spaced samples (:func:`evenly`).
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

#: slices of a time series in a figure: two samples each, about two a pixel column at 110 dpi
BUCKETS = 1000


def evenly(n: int, limit: int) -> np.ndarray:
    """Indices of at most ``limit`` samples of ``n``, evenly spaced, the first and the last
    included."""
    return np.unique(np.linspace(0, n - 1, min(n, limit)).round().astype(int))


def envelope(t: np.ndarray, y: np.ndarray, buckets: int = BUCKETS) -> tuple[np.ndarray, np.ndarray]:
    """(t, y) drawn from the lowest and the highest sample of each of ``buckets`` slices, in
    time order, the first and last samples kept; the series itself when it is not longer
    than two samples a slice."""
    n = len(y)
    if n <= 2 * buckets:
        return t, y
    edges = np.linspace(0, n, buckets + 1).astype(int).tolist()
    keep = np.zeros(n, dtype=bool)
    for start, end in pairwise(edges):  # each slice's first lowest and highest
        part = y[start:end]
        keep[start + part.argmin()] = keep[start + part.argmax()] = True
    keep[[0, n - 1]] = True
    return t[keep], y[keep]
